"""The fuzz suite's call language and its judge: what a call script says, and what a fixed FMU must answer.

A *call script* is text, one call per line, that both fuzz drivers run (``fuzz_driver.py`` in FMPy,
``fmi2_fuzz.c`` in a C process with no Python): the same bytes reach the FMU in both hosts. Tokens:
a number as Python writes it (``nan``, ``-inf``, ``1e+300``, ``5e-324``: C's ``strtod`` reads them too),
a byte string as ``x:`` + hex (any bytes, also non-UTF-8), ``NULL`` for a NULL pointer, ``-`` for "the
default" (the FMU's own GUID, the driver's resource URI). The calls:

    instantiate NAME GUID URI TYPE      free
    setupExperiment TOLDEF TOL START STOPDEF STOP
    enterInit   exitInit   terminate   reset
    doStep T H
    setDebugLogging ON CATEGORY...
    getReal VR...       setReal VR VALUE [VR VALUE ...]      (the same for Integer, Boolean, String)
    getState SLOT       setState SLOT       freeState SLOT
    serialize SLOT      (size and bytes of the state in SLOT, into the driver's buffer)
    deserialize SLOT SRC   (SRC: buffer, truncated (the buffer less its last byte), or x:HEX)
    otherState SLOT     (a state of the *other* FMU of the script, into SLOT)
    otherBytes          (the other FMU's serialized state, into the buffer)

The drivers answer ``L STATUS TEXT`` for every log message and ``R INDEX STATUS VALUE...`` for every
call, as it finishes; instantiate's STATUS is 0 for a component and -1 for NULL; a call made without a
component is not made (``R INDEX skip``).

The judge (:func:`judge`) replays a script's results on a model of the FMI 2.0 co-simulation state
machine (the masks of Reference-FMUs, findings section 3.1.3) and of our error policy: a refused call
changes nothing. It knows, per call, whether a fixed FMU must refuse it (status 3 with a message),
must do it (status 0), or may do either; it never fails a call the specification leaves open.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

OK, WARNING, DISCARD, ERROR, FATAL = 0, 1, 2, 3, 4
NULL_COMPONENT = -1

INSTANTIATED, INIT, STEP_COMPLETE, STEP_FAILED, TERMINATED = (
    "Instantiated", "InitializationMode", "StepComplete", "StepFailed", "Terminated")
ALIVE = frozenset((INSTANTIATED, INIT, STEP_COMPLETE, STEP_FAILED, TERMINATED))

#: where each call is legal (Reference-FMUs fmi2Functions.c, co-simulation; StepCanceled never happens)
MASKS = {
    "setDebugLogging": ALIVE,
    "setupExperiment": {INSTANTIATED},
    "enterInit": {INSTANTIATED},
    "exitInit": {INIT},
    "terminate": {STEP_COMPLETE, STEP_FAILED},
    "reset": ALIVE, "getState": ALIVE, "setState": ALIVE, "freeState": ALIVE, "serialize": ALIVE,
    "deserialize": ALIVE,
    "getReal": {INIT, STEP_COMPLETE, STEP_FAILED, TERMINATED},
    "setReal": {INSTANTIATED, INIT, STEP_COMPLETE},
    "doStep": {STEP_COMPLETE},
    "free": ALIVE,
}
for _t in ("Integer", "Boolean", "String"):
    MASKS["get" + _t], MASKS["set" + _t] = MASKS["getReal"], MASKS["setReal"]
#: the FMI function each call makes (its name must be in a state refusal's message)
FUNCTION = {"instantiate": "fmi2Instantiate", "free": "fmi2FreeInstance", "setupExperiment": "fmi2SetupExperiment",
            "enterInit": "fmi2EnterInitializationMode", "exitInit": "fmi2ExitInitializationMode",
            "terminate": "fmi2Terminate", "reset": "fmi2Reset", "doStep": "fmi2DoStep",
            "setDebugLogging": "fmi2SetDebugLogging", "getState": "fmi2GetFMUstate", "setState": "fmi2SetFMUstate",
            "freeState": "fmi2FreeFMUstate", "serialize": "fmi2SerializeFMUstate",
            "deserialize": "fmi2DeSerializeFMUstate", **{f"{a}{t}": f"fmi2{a.title()}{t}" for a in ("get", "set")
                                                         for t in ("Real", "Integer", "Boolean", "String")}}
#: calls of the driver itself (on the other FMU): no expectation
DRIVER_ONLY = {"otherState", "otherBytes"}

#: a doStep's t must be where the last step ended within this (relative, at least absolute 1e-9)
TIME_TOLERANCE = 1e-9

MUST_REFUSE, MUST_DO, MAY = "must refuse", "must do", "may"


def real(x: float) -> str:
    return repr(float(x))


def text(data: bytes | str | None) -> str:
    """A byte-string token (str is UTF-8 encoded); None is NULL."""
    if data is None:
        return "NULL"
    return "x:" + (data.encode() if isinstance(data, str) else data).hex()


def untext(token: str) -> bytes | None:
    return None if token == "NULL" else bytes.fromhex(token[2:])


@dataclass(frozen=True)
class Call:
    """One line of a script; ``expect`` overrides the judge's own expectation (instantiate's URIs)."""

    name: str
    args: tuple = ()
    expect: str | None = None

    def line(self) -> str:
        return " ".join((self.name, *map(str, self.args)))


@dataclass(frozen=True)
class Var:
    vr: int
    name: str
    type: str         # Real, Integer, Boolean, String
    causality: str    # input, output, parameter, local
    variability: str
    start: str | None  # the start value as a token, None if it has none


@dataclass
class Result:
    """What a driver answered for one call: status (None: not made), values, log messages."""

    status: int | None
    values: tuple = ()
    messages: list = field(default_factory=list)

    @property
    def first_message(self) -> str:
        return self.messages[0][1] if self.messages else ""


@dataclass(frozen=True)
class Violation:
    index: int
    call: str
    kind: str     # crash, hang, fatal, accepted, refused, no message, message, non-finite, not refused
    detail: str

    def __str__(self):
        return f"call {self.index} `{self.call}`: {self.kind}: {self.detail}"


@dataclass
class _Snapshot:
    states: frozenset
    t_next: float
    tainted: frozenset


FOREIGN = "foreign"


def _loose(s: str) -> str:
    return re.sub(r"[^a-z]", "", s.lower()).replace("initialisation", "initialization")


def names_call_and_state(message: str, call: str, states) -> bool:
    """A state refusal's message names the FMI function (with or without "fmi2") and the state."""
    m = _loose(message)
    return _loose(FUNCTION[call][4:]) in m and any(_loose(s) in m for s in states)


class Judge:
    """The expected FMU state along a script, updated from the statuses the FMU really returned."""

    def __init__(self, variables: dict[int, Var], substepping: bool):
        self.vars, self.substepping = variables, substepping
        self.states: frozenset = frozenset()   # the states the instance can be in; empty: no instance
        self.t_next = 0.0
        self.tainted: frozenset = frozenset()  # VRs set to a value the model may refuse later (exitInit, doStep)
        self.slots: dict[str, object] = {}     # slot -> _Snapshot | FOREIGN
        self.buffer: object = None              # _Snapshot | FOREIGN | None

    # ---- what a fixed FMU must answer
    def expectation(self, call: Call) -> tuple[str, str]:
        """(MUST_REFUSE / MUST_DO / MAY, why), from the state before the call."""
        n, a = call.name, call.args
        if call.expect:
            return call.expect, "the call's own expectation"
        if n in DRIVER_ONLY:
            return MAY, "a call on the other FMU"
        if n == "instantiate":
            return MUST_DO, "a legal instantiation"
        mask = MASKS[n]
        bad = self._bad_arguments(call)
        if not self.states & mask:  # a message must name the call and the state, unless an argument is wrong too
            return MUST_REFUSE, f"{FUNCTION[n]} is illegal in {'/'.join(sorted(self.states))}" + (
                f"; also {bad}" if bad else "")
        if bad:
            return MUST_REFUSE, bad
        if not self.states <= mask:
            return MAY, "legal in some of the states the instance can be in"
        odd = self._odd_arguments(call)
        if odd:
            return MAY, odd
        if n in ("exitInit", "doStep") and self.tainted:
            return MAY, "a value set before may be refused here"
        return MUST_DO, "a legal call"

    def _bad_arguments(self, call: Call) -> str:
        n, a = call.name, call.args
        if n in ("getReal", "getInteger", "getBoolean", "getString"):
            return self._bad_vrs(n, a, n[3:], setter=False)
        if n.startswith("set") and n[3:] in ("Real", "Integer", "Boolean", "String"):
            bad = self._bad_vrs(n, a[0::2], n[3:], setter=True)
            if bad:
                return bad
            for vr, v in zip(a[0::2], a[1::2]):
                var = self.vars[int(vr)]
                if n == "setReal" and var.causality == "input" and not math.isfinite(float(v)):
                    return f"input {var.name} = {v}"
                if n == "setString" and (v == "NULL" or not _utf8(untext(v))):
                    return f"{var.name}: a NULL or non-UTF-8 string"
            return ""
        if n == "setupExperiment":
            tol_def, tol, start, stop_def, stop = int(a[0]), float(a[1]), float(a[2]), int(a[3]), float(a[4])
            if not (math.isfinite(start) and start >= 0):
                return f"startTime = {start}"
            if stop_def and not (math.isfinite(stop) and stop >= start):
                return f"stopTime = {stop}"
            if tol_def and not (math.isfinite(tol) and tol > 0):
                return f"tolerance = {tol}"
            return ""
        if n == "doStep":
            t, h = float(a[0]), float(a[1])
            if not math.isfinite(t) or t < 0:
                return f"currentCommunicationPoint = {t}"
            if not (math.isfinite(h) and h > 0):
                return f"communicationStepSize = {h}"
            if abs(t - self.t_next) > TIME_TOLERANCE * max(1.0, abs(t), abs(self.t_next)):
                return f"currentCommunicationPoint = {t}, the last step ended at {self.t_next}"
            if self.substepping and h >= 1e6:
                return f"communicationStepSize = {h}: beyond the sub-step budget"
            return ""
        if n == "setState":
            s = self.slots.get(a[0])
            return "" if isinstance(s, _Snapshot) else ("a state of another FMU" if s is FOREIGN else "a NULL state")
        if n == "serialize":
            return "" if isinstance(self.slots.get(a[0]), _Snapshot) else "not a state of this FMU"
        if n == "freeState":
            return "a state of another FMU" if self.slots.get(a[0]) is FOREIGN else ""
        if n == "deserialize":
            if a[1] == "buffer":
                return "" if isinstance(self.buffer, _Snapshot) else "bytes of another FMU's state"
            return "bytes that are not a state of this FMU"
        return ""

    def _bad_vrs(self, n, vrs, kind, setter) -> str:
        for token in vrs:
            vr = int(token)
            var = self.vars.get(vr)
            if var is None:
                return f"unknown value reference {vr}"
            if var.type != kind:
                return f"value reference {vr} ({var.name}) is a {var.type}, not {kind}"
            if setter and var.causality not in ("input", "parameter"):
                return f"{var.name} is an {var.causality}"
            if setter and var.causality == "parameter" and var.variability == "fixed" \
                    and not self.states & {INSTANTIATED, INIT}:
                return f"{var.name} is a fixed parameter, set after initialization"
        return ""

    def _odd_arguments(self, call: Call) -> str:
        """Legal arguments whose effect the specification leaves to the model (accepted or refused)."""
        n, a = call.name, call.args
        if n.startswith("set") and n[3:] in ("Real", "Integer", "Boolean", "String"):
            if any(self.vars[int(vr)].variability == "fixed" for vr in a[0::2]) \
                    and not self.states <= {INSTANTIATED, INIT}:
                return "a fixed parameter, maybe after initialization"
            if any(self.vars[int(vr)].start != v for vr, v in zip(a[0::2], a[1::2])):
                return "a value other than the start value"
            if any(self.vars[int(vr)].causality == "parameter" and self.vars[int(vr)].variability != "fixed"
                   for vr in a[0::2]):
                return "a tunable parameter"
        if n == "setupExperiment" and (int(a[3]) or int(a[0])):
            return "a stop time or tolerance"
        if n == "setDebugLogging" and len(a) > 1:
            return "categories the FMU does not declare"
        if n == "doStep" and float(a[1]) > 1.0:
            return "a long step"
        return ""

    # ---- the state after the call, from what the FMU answered
    def update(self, call: Call, expected: str, status: int | None) -> None:
        n, a = call.name, call.args
        if status is None:
            return
        if n == "instantiate":
            if status == OK:
                self._fresh(INSTANTIATED)
            return
        if n == "otherState":
            self.slots[a[0]] = FOREIGN
            return
        if n == "otherBytes":
            self.buffer = FOREIGN
            return
        if status > WARNING:
            if n == "doStep" and expected != MUST_REFUSE and status in (DISCARD, ERROR):
                # refused (nothing changed) or failed inside the model (StepFailed): either
                self.states = self.states | {STEP_FAILED} if status == ERROR else frozenset({STEP_FAILED})
            return
        if n == "free":
            self.states, self.slots, self.buffer = frozenset(), {}, None
        elif n == "setupExperiment":
            self.t_next = float(a[2])
        elif n == "enterInit":
            self.states = frozenset({INIT})
        elif n == "exitInit":
            self.states = frozenset({STEP_COMPLETE})
        elif n == "doStep":
            self.states, self.t_next = frozenset({STEP_COMPLETE}), float(a[0]) + float(a[1])
        elif n == "terminate":
            self.states = frozenset({TERMINATED})
        elif n == "reset":
            self._fresh(INSTANTIATED, keep_slots=True)
        elif n.startswith("set") and n[3:] in ("Real", "Integer", "Boolean", "String"):
            for vr, v in zip(a[0::2], a[1::2]):  # (an unknown VR the FMU wrongly accepted counts as odd)
                odd = getattr(self.vars.get(int(vr)), "start", None) != v
                self.tainted = self.tainted | {vr} if odd else self.tainted - {vr}
        elif n == "getState":
            self.slots[a[0]] = _Snapshot(self.states, self.t_next, self.tainted)
        elif n == "setState":
            s = self.slots[a[0]]
            self.states, self.t_next, self.tainted = s.states, s.t_next, s.tainted
        elif n == "freeState":
            self.slots.pop(a[0], None)
        elif n == "serialize":
            self.buffer = self.slots[a[0]]
        elif n == "deserialize":
            if isinstance(self.buffer, _Snapshot):
                self.slots[a[0]] = self.buffer

    def _fresh(self, state, keep_slots=False):
        self.states, self.t_next, self.tainted = frozenset({state}), 0.0, frozenset()
        if not keep_slots:
            self.slots, self.buffer = {}, None


def _utf8(data: bytes) -> bool:
    try:
        data.decode("utf-8", errors="strict")
        return True
    except UnicodeDecodeError:
        return False


def judge(calls: list[Call], results: list[Result], variables: dict[int, Var], substepping: bool,
          end: tuple[str, str] | None = None) -> list[Violation]:
    """Every violation of the fixed behaviour in ``results`` (one per call made); ``end`` = (kind, detail)
    when the child died or hung at call ``len(results)``."""
    j, out = Judge(variables, substepping), []
    for i, (call, r) in enumerate(zip(calls, results)):
        expected, why = j.expectation(call)
        out += _check(i, call, r, expected, why, j)
        j.update(call, expected, r.status)
    if end:
        i = len(results)
        out.append(Violation(i, calls[i].line() if i < len(calls) else "(end)", *end))
    return out


def _check(i, call, r, expected, why, j) -> list[Violation]:
    v, line = [], call.line()
    if r.status is None:
        return v
    if call.name in DRIVER_ONLY:
        return v
    if r.status == FATAL:
        v.append(Violation(i, line, "fatal", f"status 4 (Fatal); {why}; {r.first_message[:200]!r}"))
        return v
    refused = r.status == NULL_COMPONENT if call.name == "instantiate" else r.status == ERROR
    if expected == MUST_REFUSE and not refused:
        v.append(Violation(i, line, "accepted", f"status {r.status}, expected "
                                                f"{'NULL' if call.name == 'instantiate' else '3 (fmi2Error)'}: {why}"))
    elif expected == MUST_DO and (r.status not in (OK, WARNING)):
        v.append(Violation(i, line, "refused", f"status {r.status} for a legal call: {r.first_message[:200]!r}"))
    if refused or r.status == ERROR:
        errors = [m for s, m in r.messages if s >= ERROR]
        if not errors:
            v.append(Violation(i, line, "no message", "refused without an Error log message"))
        elif expected == MUST_REFUSE and "is illegal in" in why and "; also" not in why:
            if not any(names_call_and_state(m, call.name, j.states) for m in errors):
                v.append(Violation(i, line, "message", f"does not name {FUNCTION[call.name]} and the state "
                                                       f"{'/'.join(sorted(j.states))}: {errors[0][:200]!r}"))
    if call.name == "getReal" and r.status in (OK, WARNING):
        bad = [x for x in r.values if not math.isfinite(float(x))]
        if bad:
            v.append(Violation(i, line, "non-finite", f"status {r.status} with values {list(r.values)}"))
    return v
