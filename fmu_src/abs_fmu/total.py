"""Every method pythonfmu calls on one of our slaves, made total: it never raises.

pythonfmu 0.7 turns any Python exception that leaves a method it calls into fmi2Fatal *and* DECREFs the
instance, the class and the log queue while keeping the pointers (PySlaveInstance.cpp handle_py_exception
-> cleanPyObject): the host's next call is a use after free (docs/dev/issue-11-findings.md, section 2.1).
``make_total`` wraps each method of ``TOTAL`` a slave class defines; the getters' values are made the exact
Python type pythonfmu converts to C without checking (``as_c_value``).
"""

from __future__ import annotations

import functools
import math
import numbers

from abs_physics.errors import ParameterError

#: the key of an FMU state that could not be made or read; fmi2SetFMUstate refuses it with the reason
INVALID_STATE = "__invalid__"
#: fmi2Integer is a C int: pythonfmu truncates whatever Python int it gets to 32 bits
INT32_MIN, INT32_MAX = -2 ** 31, 2 ** 31 - 1


def _nothing(self, *args, **kwargs):
    return None


def _step_failed(self, *args, **kwargs):
    return False


def _filled(fill):
    """The fallback of a getter: exactly one ``fill`` per value reference (pythonfmu indexes blindly)."""
    def fallback(self, vrs=(), *args, **kwargs):
        try:
            return [fill] * len(vrs)
        except BaseException:
            return []
    return fallback


#: what a getter gives for a value it cannot give, by FMI type (with an error logged)
FILL = {"Real": math.nan, "Integer": 0, "Boolean": False, "String": ""}


def _invalid_state(self, *args, **kwargs):
    return {INVALID_STATE: "fmi2GetFMUstate failed (its error is logged): this is no state"}


def _own_log_queue(self, *args, **kwargs):
    return self.__dict__.setdefault("log_queue", [])


#: method pythonfmu calls -> (FMI function it serves, what it returns when the method fails)
TOTAL = {
    "__init__": ("fmi2Instantiate", _nothing),
    "setup_experiment": ("fmi2SetupExperiment", _nothing),
    "enter_initialization_mode": ("fmi2EnterInitializationMode", _nothing),
    "exit_initialization_mode": ("fmi2ExitInitializationMode", _nothing),
    "do_step": ("fmi2DoStep", _step_failed),
    "terminate": ("fmi2Terminate", _nothing),
    "get_real": ("fmi2GetReal", _filled(FILL["Real"])),
    "get_integer": ("fmi2GetInteger", _filled(FILL["Integer"])),
    "get_boolean": ("fmi2GetBoolean", _filled(FILL["Boolean"])),
    "get_string": ("fmi2GetString", _filled(FILL["String"])),
    "set_real": ("fmi2SetReal", _nothing),
    "set_integer": ("fmi2SetInteger", _nothing),
    "set_boolean": ("fmi2SetBoolean", _nothing),
    "set_string": ("fmi2SetString", _nothing),
    "_get_fmu_state": ("fmi2GetFMUstate", _invalid_state),
    "_set_fmu_state": ("fmi2SetFMUstate", _nothing),
    "_get_log_queue": ("the log queue", _own_log_queue),
    # the full ways of the methods above that have a fast path (slave.py): what they fall back on
    "_full_get_real": ("fmi2GetReal", _filled(FILL["Real"])),
    "_full_get_integer": ("fmi2GetInteger", _filled(FILL["Integer"])),
    "_full_get_boolean": ("fmi2GetBoolean", _filled(FILL["Boolean"])),
    "_full_set_real": ("fmi2SetReal", _nothing),
    "_full_do_step": ("fmi2DoStep", _step_failed),
}


def _total(name: str, method):
    """``method`` made total: it never raises; a failure is logged as an error and gives the fallback."""
    function, fallback = TOTAL[name]

    @functools.wraps(method)
    def total(self, *args, **kwargs):
        try:
            broken = self.__dict__.get("_broken")
            if broken and name not in ("__init__", "_get_log_queue"):
                self._error(f"{function} refused: {broken}")
                return fallback(self, *args, **kwargs)
            return method(self, *args, **kwargs)
        except BaseException as err:
            report_safely(self, function, err, broken=name == "__init__")
            return fallback(self, *args, **kwargs)

    total.__total__ = True
    return total


def report_safely(slave, function: str, err: BaseException, broken: bool = False) -> None:
    """Log ``err`` as ``function``'s error; if the instance could not be made (``broken``), every later
    call is refused with the reason instead of running on a half-made instance."""
    try:
        slave.__dict__.setdefault("log_queue", [])
        if broken:
            slave._broken = f"the instance could not be made ({describe(err)})"
        slave._report(err, function)
    except BaseException:  # reporting must not fail either; the status is lost, the instance is not
        pass


def describe(err: BaseException) -> str:
    return str(err) if isinstance(err, ParameterError) else f"internal error {type(err).__name__}: {err}"


def make_total(cls) -> None:
    """Wrap every method of ``TOTAL`` that ``cls`` itself defines (a model may override one)."""
    for name in TOTAL:
        method = cls.__dict__.get(name)
        if method is not None and not getattr(method, "__total__", False):
            setattr(cls, name, _total(name, method))


def as_type(type_name: str, value):
    """``value`` as the Python type of an FMI ``type_name``, or ParameterError: the setters' argument
    types (pythonfmu passes the right ones; a Python caller may not)."""
    if type_name == "Real" and isinstance(value, numbers.Real) and not isinstance(value, bool):
        return float(value)
    if type_name == "Integer" and isinstance(value, numbers.Integral) and not isinstance(value, bool):
        return int(value)
    if type_name == "Boolean" and isinstance(value, numbers.Integral) and value in (0, 1):
        return bool(value)
    if type_name == "String" and isinstance(value, str):
        return value
    raise ParameterError("value", value, an(type_name), problem=f"is {an(type(value).__name__)}")


def an(noun: str) -> str:
    return ("an " if noun[:1] in "AEIOUaeiou" else "a ") + noun


def as_c_value(var, type_name: str, value):
    """A getter's value as what pythonfmu converts to the C type without checking: float, an int of
    32 bits, bool, or a str that encodes as UTF-8; ParameterError (and the value it can still give) if
    the value is not one, e.g. an output that came out NaN."""
    if type_name == "Real":
        x = float(value)
        if not math.isfinite(x):
            raise NotRepresentable(x, ParameterError(var.name, x, "finite values",
                                                      problem="is not finite"))
        return x
    if type_name == "Integer":
        n = int(value)
        if not INT32_MIN <= n <= INT32_MAX:
            raise NotRepresentable(min(max(n, INT32_MIN), INT32_MAX),
                                    ParameterError(var.name, n, f"[{INT32_MIN}, {INT32_MAX}] (fmi2Integer)"))
        return n
    if type_name == "Boolean":
        return bool(value)
    return str(value).encode("utf-8", "replace").decode("utf-8")


class NotRepresentable(Exception):
    """A getter's value that is reported as an error but still returned (NaN, a clamped integer)."""

    def __init__(self, value, error: ParameterError):
        super().__init__(str(error))
        self.value, self.error = value, error
