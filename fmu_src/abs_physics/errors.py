"""Input and parameter checks shared by every physics function.

A user mistake (a parameter out of its range, a NaN input, an unknown preset)
raises :class:`ParameterError`. Its message names the variable, the value and
the allowed range in one line, so that the FMU adapters can hand it to the
importer as an fmi2Error log message and the command line can print it as is.
"""

from __future__ import annotations

import math


class ParameterError(ValueError):
    """A variable is outside the range the model is defined on."""

    def __init__(self, name: str, value: object, allowed: str, why: str = "", problem: str = "is out of range"):
        self.name = name
        self.value = value
        self.allowed = allowed
        text = f"{name} = {_show(value)} {problem}: allowed {allowed}"
        if why:
            text += f" ({why})"
        super().__init__(text)


def _show(value: object) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    return repr(value) if isinstance(value, str) else str(value)


def interval(lo: float | None, hi: float | None, lo_open: bool, hi_open: bool) -> str:
    left = "(" if (lo is None or lo_open) else "["
    right = ")" if (hi is None or hi_open) else "]"
    lo_txt = "-inf" if lo is None else f"{lo:g}"
    hi_txt = "inf" if hi is None else f"{hi:g}"
    return f"{left}{lo_txt}, {hi_txt}{right}"


def require_range(
    name: str,
    value: float,
    lo: float | None = None,
    hi: float | None = None,
    *,
    lo_open: bool = False,
    hi_open: bool = False,
    why: str = "",
) -> float:
    """Return ``value`` as float if it is finite and inside the interval, else raise.

    ``lo_open``/``hi_open`` make the bound exclusive. NaN and infinities are
    always rejected: no model here is defined on them.
    """
    allowed = interval(lo, hi, lo_open, hi_open)
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ParameterError(name, value, allowed, why) from None
    if not math.isfinite(x):
        raise ParameterError(name, x, allowed, why or "not a finite number")
    if lo is not None and (x < lo or (lo_open and x == lo)):
        raise ParameterError(name, x, allowed, why)
    if hi is not None and (x > hi or (hi_open and x == hi)):
        raise ParameterError(name, x, allowed, why)
    return x


def require_choice(name: str, value: object, choices) -> object:
    """Return ``value`` if it is one of ``choices``, else raise naming them all."""
    if value not in choices:
        listed = ", ".join(_show(c) for c in choices)
        raise ParameterError(name, value, f"one of {listed}", problem="is not a known value")
    return value
