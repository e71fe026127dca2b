"""Tables of breakpoints given as text, "x0 y0; x1 y1; ...", and their evaluation.

FMI 2.0 has no array parameters, so the road's position -> theta table and the
driver's time -> torque table are String parameters in this form. Every profile
of the driver (step, ramp, Fig. 4.2) is itself such a table, so one evaluation
serves them all. A repeated x makes a jump: the later value holds from that x
on (right-continuous).

Tables are tuples of floats and looked up with ``bisect``: a lookup is one value at a time (an FMU's
step, a controller's sample), where numpy would only add its cost of wrapping a single number.
"""

from __future__ import annotations

from bisect import bisect_right

from .errors import ParameterError, require_range

LINEAR, PREVIOUS = 1, 0


def parse_table(name: str, text: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Breakpoints of ``text``; ParameterError (naming ``name``) unless x is non-decreasing and finite."""
    rows = [r for r in str(text).replace("\n", ";").split(";") if r.strip()]
    if not rows:
        raise ParameterError(name, text, "a table 'x0 y0; x1 y1; ...' with at least one row")
    xs, ys = [], []
    for row in rows:
        parts = row.replace(",", " ").split()
        if len(parts) != 2:
            raise ParameterError(name, text, "rows of two numbers 'x y' separated by ';'",
                                 f"row {row.strip()!r}")
        try:
            x, y = float(parts[0]), float(parts[1])
        except ValueError:
            raise ParameterError(name, text, "rows of two numbers 'x y' separated by ';'",
                                 f"row {row.strip()!r}") from None
        require_range(f"{name} x", x)
        require_range(f"{name} y", y)
        xs.append(x)
        ys.append(y)
    if any(b < a for a, b in zip(xs, xs[1:])):
        raise ParameterError(name, text, "non-decreasing x from row to row")
    return tuple(xs), tuple(ys)


def format_table(xs, ys) -> str:
    return "; ".join(f"{x:g} {y:g}" for x, y in zip(xs, ys))


def evaluate(x: float, xs, ys, interpolation: int = LINEAR) -> float:
    """Table value at x: linear between breakpoints or the previous breakpoint's value; constant outside."""
    i = bisect_right(xs, x)  # xs[i-1] <= x < xs[i]
    if i == 0:
        return float(ys[0])
    if i == len(xs) or interpolation == PREVIOUS:
        return float(ys[i - 1])
    x0, x1 = xs[i - 1], xs[i]
    return float(ys[i - 1] + (ys[i] - ys[i - 1]) * (x - x0) / (x1 - x0))


def interpolate(x: float, xs, ys) -> float:
    """numpy's ``interp(x, xs, ys)`` at one x, to the last bit: linear between breakpoints (the last of
    equal xs wins), ys[0] below xs[0], ys[-1] from xs[-1] on. The slip table and the peak table use it;
    ``evaluate`` (the driver, the road) keeps its own rounding, (x - x0) / (x1 - x0) first."""
    if x != x:  # NaN in, NaN out (as numpy)
        return float(x)
    j = bisect_right(xs, x) - 1  # xs[j] <= x < xs[j + 1]
    if j < 0:
        return float(ys[0])
    if j >= len(xs) - 1:
        return float(ys[-1])
    if xs[j] == x:
        return float(ys[j])
    slope = (ys[j + 1] - ys[j]) / (xs[j + 1] - xs[j])
    return float(slope * (x - xs[j]) + ys[j])
