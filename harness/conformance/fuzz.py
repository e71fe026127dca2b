"""The fuzz suite (issue 11): the issue's rows and seeded random call sequences, run on an FMU in a child
process (FMPy or a C host with no Python), judged against the fixed behaviour (``fuzz_calls.judge``).

* :func:`rows` - every row of issue 11's table as a short script: the hostile call, then legal calls that
  must work (the instance stays usable); a row that does not apply to a model (no String variable, no
  ``Ts``) is left out.
* :func:`random_units` - seeded random sequences of legal and illegal calls with hostile arguments.
* :func:`run_units` - runs units (scripts that each start with an instantiation) in one child, one
  result line per call, and starts a new child only after a crash or a hang, from the next unit.
* :func:`minimize` - the shortest prefix-and-deletion of a failing unit that still fails the same way.
* :func:`report_table` - what each FMU returns for each row's hostile call (docs/importers.md).

Children are costly (about 0.5 s each), so all units of one FMU share one child while it lives.
"""

from __future__ import annotations

import math
import os
import queue
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
from dataclasses import dataclass, field
from pathlib import Path

from fmpy import extract, read_model_description

from .fuzz_calls import (INIT, INSTANTIATED, MASKS, MAY, MUST_DO, MUST_REFUSE, STEP_COMPLETE, Call, Judge, Result,
                         Var, Violation, judge, real, text)

HOSTS = ("fmpy", "c")
#: seconds one call may take before it counts as a hang (the first call also waits for the child to start)
CALL_TIMEOUT = float(os.environ.get("ABS_FUZZ_TIMEOUT", 10))
STARTUP_TIMEOUT = 60.0
#: random sequences per FMU and host, and calls per sequence (CI: a few hundred calls per FMU)
SEQUENCES = int(os.environ.get("ABS_FUZZ_SEQUENCES", 8))
SEQUENCE_CALLS = int(os.environ.get("ABS_FUZZ_CALLS", 40))
SEED = int(os.environ.get("ABS_FUZZ_SEED", 11))
#: the models whose work per doStep grows with h (1 ms sub-steps, or samples): h = 1e6 s must be refused
SUBSTEPPING = ("QuarterCar", "PIController", "SlidingModeController", "RuleBasedABS", "BangBangABS")
#: a folder name FMPy turns into %2B, %28, %20 and %C3%A9 in its resource URI
AWKWARD_FOLDER = "a+b (c) é"
WRONG_GUID = "{00000000-0000-0000-0000-000000000000}"


@dataclass
class Target:
    """One FMU, extracted twice (a plain folder and an awkward one), with its variables."""

    fmu: Path
    model: str
    guid: str
    folder: Path
    awkward: Path
    variables: dict[int, Var]
    other: "Target | None" = None   # an FMU whose states are foreign to this one

    @property
    def substepping(self) -> bool:
        return self.model in SUBSTEPPING

    def of(self, kind: str, causality: str | None = None) -> list[Var]:
        return [v for v in self.variables.values() if v.type == kind and causality in (None, v.causality)]

    def header(self) -> str:
        lines = [f"fmu {text(str(self.folder))} {self.model} {self.guid}"]
        if self.other:
            lines.append(f"other {text(str(self.other.folder))} {self.other.model} {self.other.guid}")
        return "\n".join(lines) + "\n"


def _start_token(v) -> str | None:
    if v.start is None:
        return None
    if v.type == "Real":
        return real(float(v.start))
    if v.type == "Integer":
        return str(int(v.start))
    if v.type == "Boolean":
        return "1" if str(v.start).lower() in ("true", "1") else "0"
    return text(str(v.start))


def open_target(fmu: Path, work: Path) -> Target:
    """Extract ``fmu`` under ``work`` (plainly and under AWKWARD_FOLDER) and read its variables."""
    md = read_model_description(str(fmu))
    model = md.coSimulation.modelIdentifier
    folder, awkward = work / "plain" / model, work / AWKWARD_FOLDER / model
    for d in (folder, awkward):  # always this FMU's files: a folder left from another build would lie
        shutil.rmtree(d, ignore_errors=True)
        extract(str(fmu), str(d))
    variables = {v.valueReference: Var(v.valueReference, v.name, v.type, v.causality, v.variability or "",
                                       _start_token(v)) for v in md.modelVariables}
    return Target(Path(fmu), model, md.guid, folder, awkward, variables)


def open_targets(fmus, work: Path) -> list[Target]:
    """Targets for ``fmus``, each with another one's states as foreign states (QuarterCar's, or PI's)."""
    targets = [open_target(Path(f), work) for f in fmus]
    by_model = {t.model: t for t in targets}
    for t in targets:
        t.other = next((by_model[m] for m in ("QuarterCar", "PIController") if m in by_model and m != t.model),
                       next((o for o in targets if o is not t), None))
    return targets


# ------------------------------------------------------------------ units: scripts that start with instantiate
@dataclass
class Unit:
    """A script; ``key`` is the index of its hostile call (the report shows what that call returned);
    one of ``refused_one_of`` must be refused (a value refused when set or at the next exitInit)."""

    name: str
    calls: list[Call]
    key: int | None = None
    before: str = ""
    refused_one_of: tuple = ()


INSTANTIATE = Call("instantiate", ("-", "-", "-", 1))


def setup(t0: float = 0.0) -> Call:
    return Call("setupExperiment", (0, real(0.0), real(t0), 0, real(0.0)))


def initialized(t0: float = 0.0) -> list[Call]:
    return [INSTANTIATE, setup(t0), Call("enterInit"), Call("exitInit")]


def step(t: float, h: float = 1e-3) -> Call:
    return Call("doStep", (real(t), real(h)))


def usable(target: Target, t: float = 0.0) -> list[Call]:
    """Legal calls after a refused one: they must all work (status 0)."""
    reals = [str(v.vr) for v in target.of("Real")]
    return [Call("getReal", tuple(reals)), step(t), Call("getReal", tuple(reals)), Call("free")]


def rows(target: Target) -> list[Unit]:
    """Issue 11's table, one unit per row (and per illegal call of the state machine row)."""
    t, out = target, []
    real_vr = t.of("Real")[0]
    reals = [str(v.vr) for v in t.of("Real")]

    def add(name, calls, key, before, refused_one_of=()):
        out.append(Unit(name, calls, key, before, refused_one_of))

    for label, vr in (("999999", 999999), ("2^31+1", 2 ** 31 + 1)):
        add(f"fmi2GetReal of value reference {label}", initialized() + [Call("getReal", (vr,))] * 5 + usable(t),
            4, "status 4, then SIGSEGV")
    add("fmi2SetReal of value reference 999999",
        [INSTANTIATE] + [Call("setReal", (999999, real(1.0)))] * 5 + initialized()[1:] + usable(t),
        1, "status 4, then SIGSEGV")
    add("fmi2GetInteger of a Real variable", initialized() + [Call("getInteger", (real_vr.vr,))] * 5 + usable(t),
        4, "status 4, then SIGSEGV")
    add("fmi2SetBoolean of a Real variable",
        [INSTANTIATE] + [Call("setBoolean", (real_vr.vr, 1))] * 5 + initialized()[1:] + usable(t),
        1, "status 4, then SIGSEGV")
    strings = t.of("String")
    if strings:
        s = strings[0].vr
        add("fmi2SetString of a non-UTF-8 string (0xff 0xfe)",
            [INSTANTIATE] + [Call("setString", (s, text(b"\xff\xfe")))] * 5 + initialized()[1:] + usable(t),
            1, "status 4, then SIGSEGV")
        add("fmi2SetString of 0xff then '%s%n' x 4",
            [INSTANTIATE, Call("setString", (s, text(b"\xff" + b"%s%n" * 4)))] + initialized()[1:] + usable(t),
            1, "not tried")
    add("fmi2DeSerializeFMUstate of bytes that are not a state",
        initialized() + [Call("deserialize", (1, text(b"not a state")))] * 5
        + [Call("getState", (0,)), Call("setState", (0,))] + usable(t), 4, "status 4, then SIGSEGV")
    if t.other:
        add("fmi2SetFMUstate of a state of another FMU (QuarterCar's; PIController's in QuarterCar)",
            initialized() + [Call("otherState", (2,)), Call("setState", (2,))] + usable(t), 5,
            "status 3, the instance half overwritten (then status 4)")
        add("fmi2DeSerializeFMUstate of another FMU's serialized state (as above)",
            initialized() + [Call("otherBytes"), Call("deserialize", (1, "buffer"))] + usable(t), 5, "not tried")
    resources = t.folder / "resources"
    for label, uri, before in (("file:/PATH", "file:" + str(resources), "SIGSEGV"),
                               ("file://localhost/PATH", "file://localhost" + str(resources), "not tried"),
                               (f"FMPy's own URI of a folder '{AWKWARD_FOLDER}'", (t.awkward / "resources").as_uri(),
                                "SIGSEGV")):
        add(f"fmi2Instantiate with resource URI {label} (must work)",
            [Call("instantiate", ("-", "-", text(uri), 1), MUST_DO)] + initialized()[1:] + usable(t), 0, before)
    hostile = (("a resource URI of a folder that does not exist", ("-", "-", text("file:///nonexistent/resources"), 1),
                "SIGSEGV"),
               ("instanceName NULL", ("NULL", "-", "-", 1), "SIGABRT"),
               ("fmuResourceLocation NULL", ("-", "-", "NULL", 1), "SIGABRT"),
               ("a wrong GUID", ("-", text(WRONG_GUID), "-", 1), "accepted"),
               ("fmuType fmi2ModelExchange", ("-", "-", "-", 0), "accepted"))
    for label, args, before in hostile:
        add(f"fmi2Instantiate with {label} (NULL)", [Call("instantiate", args, MUST_REFUSE)] + initialized() + usable(t),
            0, before)
    # (one "before" per row, whatever the model: the report puts the FMUs of a row side by side)
    h_before = "hang (QuarterCar and the sampled controllers), status 0 (the others)"
    t_before = "hang (PI, SMC, RuleBasedABS, BangBangABS), status 0 (the others)"
    for label, (t0, h), before in (("h = 1e300", (0.0, 1e300), h_before), ("h = 1e6", (0.0, 1e6), h_before),
                                   ("t = NaN", (math.nan, 1e-3), t_before), ("t = inf", (math.inf, 1e-3), t_before)):
        add(f"fmi2DoStep with {label}", initialized() + [step(t0, h)] + usable(t), 4, before)
    names = {v.name: v for v in t.variables.values()}
    bad_values = [("Ts", 1e-300, "hang")] if "Ts" in names else []
    bad_values += [(n, x, "accepted (status 0), then NaN inside or inf outputs") for n, x in (("A_plus", math.nan), ("v0", 1e300))
                   if n in names]
    if not bad_values:
        first = next((v for v in t.of("Real", "parameter")), None)
        bad_values = [(first.name, math.nan, "not tried")] if first else []
    for name, x, before in bad_values:
        v = names[name]
        add(f"parameter {name} = {x:g}, then fmi2ExitInitializationMode",
            [INSTANTIATE, setup(), Call("enterInit"), Call("setReal", (v.vr, real(x))), Call("exitInit"),
             Call("setReal", (v.vr, v.start)), Call("exitInit")] + usable(t), 3, before, refused_one_of=(3, 4))
    add("fmi2SetupExperiment with startTime = NaN",
        [INSTANTIATE, Call("setupExperiment", (0, real(0.0), real(math.nan), 0, real(0.0)))]
        + initialized()[1:] + usable(t), 1, "status 0; PI and SMC command 0 for ever")
    inputs = t.of("Real", "input")
    if inputs:
        add("fmi2SetDebugLogging(logAll), then fmi2SetReal(input = NaN)",
            [INSTANTIATE, Call("setDebugLogging", (1, text("logAll"))), Call("setReal", (inputs[0].vr, real(math.nan)))]
            + initialized()[1:] + usable(t), 2, "status 0: the error swallowed")
    # the state machine: each illegal call, then a legal one that must work
    sm = "status 0 (no state machine)"
    add("fmi2ExitInitializationMode without fmi2EnterInitializationMode",
        [INSTANTIATE, setup(), Call("exitInit"), Call("enterInit"), Call("exitInit")] + usable(t), 2, sm)
    add("fmi2EnterInitializationMode twice",
        [INSTANTIATE, setup(), Call("enterInit"), Call("enterInit"), Call("exitInit")] + usable(t), 3, sm)
    add("fmi2DoStep before initialization (Instantiated)",
        [INSTANTIATE, setup(), step(0.0)] + initialized()[2:] + usable(t), 2, sm)
    add("fmi2DoStep in InitializationMode",
        [INSTANTIATE, setup(), Call("enterInit"), step(0.0), Call("exitInit")] + usable(t), 3, sm)
    add("fmi2GetReal in Instantiated",
        [INSTANTIATE, Call("getReal", tuple(reals))] + initialized()[1:] + usable(t), 1, "not tried")
    add("fmi2SetupExperiment after initialization", initialized() + [setup()] + usable(t), 4, sm)
    add("fmi2DoStep after fmi2Terminate",
        initialized() + [step(0.0), Call("terminate"), step(1e-3), Call("getReal", tuple(reals)), Call("reset")]
        + initialized()[1:] + usable(t), 6, sm)
    add("fmi2Terminate twice", initialized() + [Call("terminate"), Call("terminate"), Call("reset")]
        + initialized()[1:] + usable(t), 5, sm)
    add("fmi2DoStep with t going back", initialized() + [step(0.0), step(0.0)] + usable(t, 1e-3), 5, sm)
    add("fmi2DoStep with t skipping ahead", initialized() + [step(0.0), step(0.5)] + usable(t, 1e-3), 5, sm)
    fixed = [v for v in t.variables.values() if v.causality == "parameter" and v.variability == "fixed" and v.start]
    if fixed:
        v = fixed[0]
        add(f"fmi2Set{v.type} of the fixed parameter {v.name} after initialization",
            initialized() + [Call(f"set{v.type}", (v.vr, v.start))] + usable(t), 4, "not tried")
    outputs = [v for v in t.variables.values() if v.causality == "output"]
    if outputs:
        v = outputs[0]
        value = {"Real": real(1.0), "Integer": "1", "Boolean": "1", "String": text("x")}[v.type]
        add(f"fmi2Set{v.type} of the output {v.name}", initialized() + [Call(f"set{v.type}", (v.vr, value))]
            + usable(t), 4, "not tried")
    return out


# ------------------------------------------------------------------ random sequences
HOSTILE_REALS = (math.nan, math.inf, -math.inf, 1e300, -1e300, 5e-324, 2.2250738585072014e-308, -0.0, 1e6)
HOSTILE_INTEGERS = (2 ** 31 - 1, -2 ** 31, -1, 0, 7)
HOSTILE_STRINGS = (b"\xff\xfe", b"%s%n%s%n%s%n", b"", None, b"\xc0\xaf", b"\xed\xa0\x80", b"x" * 5000, "é".encode())
HOSTILE_VRS = (999999, 2 ** 31 + 1, 2 ** 32 - 1)


def random_unit(target: Target, rng: random.Random, n_calls: int, name: str) -> Unit:
    """One sequence: instantiate, ``n_calls`` calls, free. About a third of the calls are illegal in the
    state the generator expects, or carry a hostile argument; the rest keep the instance going."""
    j = Judge(target.variables, target.substepping)
    calls: list[Call] = []
    while len(calls) < n_calls:
        call = _random_call(target, j, rng) if j.states else _random_instantiate(target, rng)
        expected, _ = j.expectation(call)
        calls.append(call)
        j.update(call, expected, {MUST_REFUSE: 3}.get(expected, 0) if call.name != "instantiate" or
                 expected != MUST_REFUSE else -1)
    calls.append(Call("free"))
    return Unit(name, calls)


def _random_instantiate(t: Target, rng) -> Call:
    if rng.random() < 0.85:
        return INSTANTIATE
    return rng.choice([Call("instantiate", ("-", text(WRONG_GUID), "-", 1), MUST_REFUSE),
                       Call("instantiate", ("-", "-", "-", 0), MUST_REFUSE),
                       Call("instantiate", ("NULL", "-", "-", 1), MUST_REFUSE),
                       Call("instantiate", ("-", "NULL", "-", 1), MUST_REFUSE),
                       Call("instantiate", ("-", "-", text("file:///nonexistent/resources"), 1), MUST_REFUSE),
                       Call("instantiate", ("-", "-", text((t.awkward / "resources").as_uri()), 1), MUST_DO)])


def _legal_state_call(j: Judge, rng) -> Call | None:
    """A call that moves the instance on through its life cycle from where the generator thinks it is."""
    s = next(iter(j.states)) if len(j.states) == 1 else None
    if s == INSTANTIATED:
        return rng.choice([setup(rng.choice([0.0, 0.0, 0.25])), Call("enterInit")])
    if s == INIT:
        return Call("exitInit")
    if s == STEP_COMPLETE:
        return step(j.t_next, rng.choice([1e-3, 1e-3, 5e-4, 2e-3])) if rng.random() < 0.9 else Call("terminate")
    return Call("reset")


def _random_call(t: Target, j: Judge, rng) -> Call:
    hostile = rng.random() < 0.35
    kind = rng.choices(["life", "get", "set", "state", "step", "misc"], [30, 20, 20, 12, 12, 6])[0]
    if kind == "life":
        if not hostile:
            return _legal_state_call(j, rng) or Call("reset")
        return rng.choice([Call(n) for n in ("enterInit", "exitInit", "terminate", "reset")]
                          + [setup(rng.choice([math.nan, math.inf, -1.0, 0.0])),
                             Call("setupExperiment", (0, real(0.0), real(1.0), 1, real(0.5))),
                             Call("setupExperiment", (1, real(rng.choice([0.0, -1.0, math.nan])), real(0.0), 0,
                                                      real(0.0)))])
    if kind in ("get", "set"):
        vtype = rng.choice(["Real", "Real", "Integer", "Boolean", "String"])
        pool = [v for v in t.variables.values() if v.type == vtype and (kind == "get" or v.start is not None)]
        chosen = rng.sample(pool, min(len(pool), rng.randint(1, 3))) if pool else []
        vrs = [v.vr for v in chosen]
        if hostile or not vrs:
            vrs = vrs + [rng.choice(HOSTILE_VRS + tuple(v.vr for v in t.variables.values() if v.type != vtype))]
            rng.shuffle(vrs)
        if kind == "get":
            return Call("get" + vtype, tuple(vrs) if rng.random() > 0.05 else ())
        args = []
        for vr in vrs:
            var = t.variables.get(vr)
            value = var.start if var is not None and var.type == vtype and var.start is not None else None
            if value is None or (hostile and rng.random() < 0.6):
                value = {"Real": lambda: real(rng.choice(HOSTILE_REALS)),
                         "Integer": lambda: str(rng.choice(HOSTILE_INTEGERS)),
                         "Boolean": lambda: str(rng.choice((0, 1, 2, -1))),
                         "String": lambda: text(rng.choice(HOSTILE_STRINGS))}[vtype]()
            args += [vr, value]
        return Call("set" + vtype, tuple(args))
    if kind == "state":
        slot = rng.choice([0, 1, 2])
        own = [k for k, s in j.slots.items() if s != "foreign"]
        choices = [Call("getState", (rng.choice([0, 1]),)), Call("setState", (rng.choice(own),)) if own else None,
                   Call("serialize", (rng.choice(own),)) if own else None,
                   Call("deserialize", (rng.choice([0, 1]), "buffer")) if j.buffer is not None else None]
        if hostile:
            choices += [Call("setState", (slot,)), Call("freeState", (slot,)), Call("otherState", (2,)),
                        Call("otherBytes"), Call("deserialize", (1, "truncated")),
                        Call("deserialize", (1, text(bytes(rng.getrandbits(8) for _ in range(rng.randint(0, 64))))))]
        return rng.choice([c for c in choices if c is not None])
    if kind == "step":
        if not hostile:
            return step(j.t_next, rng.choice([1e-3, 5e-4, 2e-3, 0.1]))
        return rng.choice([step(rng.choice([math.nan, math.inf, -math.inf, -1.0, j.t_next + 0.5, max(0.0, j.t_next - 1e-3)])),
                           step(j.t_next, rng.choice([math.nan, math.inf, 0.0, -1e-3, 1e300, 1e6, 5e-324]))])
    return rng.choice([Call("setDebugLogging", (1,)), Call("setDebugLogging", (0,)),
                       Call("setDebugLogging", (1, text("logAll"))), Call("free")])


def random_units(target: Target, seed: int = SEED, sequences: int = SEQUENCES, n_calls: int = SEQUENCE_CALLS) -> list[Unit]:
    """The seeded random sequences of one FMU: the same seed gives the same calls, on any machine."""
    rng = random.Random(f"{seed}:{target.model}")
    return [random_unit(target, rng, n_calls, f"seed {seed}, sequence {k}") for k in range(sequences)]


# ------------------------------------------------------------------ running units in children
@dataclass
class UnitRun:
    unit: Unit
    results: list[Result]
    end: tuple[str, str] | None   # (crash or hang, detail) at call len(results)
    violations: list[Violation] = field(default_factory=list)

    @property
    def key_result(self) -> str:
        """What the unit's hostile call returned, for the report."""
        k = self.unit.key
        if k is None:
            return ""
        if k < len(self.results):
            r = self.results[k]
            status = {-1: "NULL", 0: "0 (OK)", 1: "1 (Warning)", 2: "2 (Discard)", 3: "3 (Error)",
                      4: "4 (Fatal)"}.get(r.status, str(r.status))
            return status
        if not self.end:
            return "not run"
        how = self.end[1].split(":")[0]   # "killed by SIGSEGV", without the child's last stderr lines
        return f"{self.end[0]} ({how})" if how else self.end[0]


def driver_command(host: str) -> tuple[list[str], dict | None]:
    """The child's command line and environment: FMPy (this Python), or the C driver with a bare environment."""
    if host == "fmpy":
        return [sys.executable, "-m", "abs_cosim.conformance.fuzz_driver"], None
    if host == "c":
        from .c_host import c_executable

        env = {"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "HOME": os.environ.get("HOME", "/"), "LANG": "C.UTF-8"}
        return [str(c_executable(Path(__file__).with_name("fmi2_fuzz.c")))], env
    raise ValueError(f"host = {host!r}: allowed {', '.join(HOSTS)}")


class _Child:
    """A driver process fed a whole script; ``next()`` gives one call's (status, values, messages)."""

    def __init__(self, host: str, script: str):
        cmd, env = driver_command(host)
        self.err = tempfile.TemporaryFile()
        self.p = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self.err, env=env)
        self.lines: queue.Queue = queue.Queue()
        threading.Thread(target=self._write, args=(script.encode(),), daemon=True).start()
        threading.Thread(target=self._read, daemon=True).start()
        self.first = True

    def _write(self, data):
        try:
            self.p.stdin.write(data)
            self.p.stdin.close()
        except OSError:   # the child died: the reader sees it
            pass

    def _read(self):
        for line in self.p.stdout:
            self.lines.put(line.decode("utf-8", "replace").rstrip("\n"))
        self.lines.put(None)

    def next(self, timeout: float):
        """(Result, None) or (None, (kind, detail)) when the child died or hung."""
        messages = []
        wait = timeout + (STARTUP_TIMEOUT if self.first else 0.0)
        while True:
            try:
                line = self.lines.get(timeout=wait)
            except queue.Empty:
                self.kill()
                return None, ("hang", f"no answer within {timeout:g} s")
            if line is None:
                return None, ("crash", self._death())
            if line.startswith("L "):
                status, _, msg = line[2:].partition(" ")
                messages.append((int(status), msg))
            elif line.startswith("R "):
                self.first = False
                parts = line.split()
                if parts[2] == "skip":
                    return Result(None, (), messages), None
                return Result(int(parts[2]), tuple(parts[3:]), messages), None

    def _death(self) -> str:
        try:
            rc = self.p.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.kill()
            rc = self.p.returncode
        if rc is not None and rc < 0:
            how = f"killed by {signal.Signals(-rc).name}"
        else:
            how = f"exit status {rc} before the call returned"
        self.err.seek(0)
        tail = self.err.read().decode("utf-8", "replace").strip().splitlines()[-2:]
        return how + (": " + " | ".join(tail) if tail else "")

    def kill(self):
        if self.p.poll() is None:
            self.p.kill()
            self.p.wait()

    def close(self):
        self.kill()
        self.err.close()


def run_units(target: Target, units: list[Unit], host: str = "fmpy", timeout: float = CALL_TIMEOUT,
              progress=None) -> list[UnitRun]:
    """Run ``units`` in as few children as crashes allow; every unit judged."""
    runs: list[UnitRun] = []
    k = 0
    while k < len(units):
        child = _Child(host, target.header() + "".join(c.line() + "\n" for u in units[k:] for c in u.calls))
        try:
            while k < len(units):
                unit, results, end = units[k], [], None
                for _ in unit.calls:
                    r, end = child.next(timeout)
                    if end:
                        break
                    results.append(r)
                runs.append(_judged(target, unit, results, end))
                k += 1
                if progress:
                    progress(k, len(units))
                if end:
                    break
        finally:
            child.close()
    return runs


def _judged(target: Target, unit: Unit, results: list[Result], end) -> UnitRun:
    run = UnitRun(unit, results, end)
    run.violations = judge(unit.calls, results, target.variables, target.substepping, end)
    if unit.refused_one_of and not end and len(results) == len(unit.calls):
        if not any(results[i].status == 3 for i in unit.refused_one_of):
            i = unit.refused_one_of[0]
            run.violations.append(Violation(i, unit.calls[i].line(), "not refused",
                                            "neither the set nor the next fmi2ExitInitializationMode refused it"))
    return run


def minimize(target: Target, unit: Unit, host: str, budget: int = 12, timeout: float = CALL_TIMEOUT) -> Unit:
    """A shorter unit that fails with the same kind of violation at its last call: the prefix up to the
    first violation, then chunks deleted while it still fails (at most ``budget`` children)."""
    first = run_units(target, [unit], host, timeout)[0].violations
    if not first:
        return unit
    kind = first[0].kind
    calls = unit.calls[:first[0].index + 1]

    def fails(candidate):
        v = run_units(target, [Unit(unit.name, candidate)], host, timeout)[0].violations
        return any(x.kind == kind and x.index == len(candidate) - 1 for x in v)

    chunk = max(1, len(calls) // 2)
    while chunk >= 1 and budget > 0:
        i, changed = 0, False
        while i < len(calls) - 1 and budget > 0:
            candidate = calls[:i] + calls[i + chunk:]
            if candidate and candidate[-1] is calls[-1] and i + chunk < len(calls):
                budget -= 1
                if fails(candidate):
                    calls, changed = candidate, True
                    continue
            i += chunk
        if not changed:
            chunk //= 2
    return Unit(unit.name + " (minimized)", calls)


def describe(run: UnitRun, limit: int = 6) -> str:
    """A failing unit's violations and its script, for a test's failure message."""
    lines = [f"{run.unit.name}:"] + [f"  {v}" for v in run.violations[:limit]]
    if len(run.violations) > limit:
        lines.append(f"  ... {len(run.violations) - limit} more")
    return "\n".join(lines)


# ------------------------------------------------------------------ the report
#: markers of the generated table in docs/importers.md
REPORT_BLOCK = "fuzz"


@dataclass
class RowOutcome:
    row: str
    before: str
    model: str
    host: str
    returned: str       # e.g. "3 (Error)", "NULL", "crash (killed by SIGSEGV)"
    message: str
    violations: list[str]


def outcomes(target: Target, host: str = "fmpy", timeout: float = CALL_TIMEOUT, progress=None) -> list[RowOutcome]:
    """Every row on one FMU: what the hostile call returned, its first message, the row's violations."""
    out = []
    for run in run_units(target, rows(target), host, timeout, progress):
        k = run.unit.key
        message = run.results[k].first_message if k is not None and k < len(run.results) else ""
        returned = run.key_result
        later = [i for i in run.unit.refused_one_of if i != k and i < len(run.results)]
        if later and returned == "0 (OK)" and run.results[later[0]].status is not None:
            # accepted when set: what the next exitInitializationMode returned, and its message
            r = run.results[later[0]]
            returned = f"set: 0, then {run.unit.calls[later[0]].name}: {r.status}"
            message = r.first_message
        out.append(RowOutcome(run.unit.name, run.unit.before, target.model, host, returned, message,
                              [str(v) for v in run.violations]))
    return out


def report_table(found: list[RowOutcome]) -> str:
    """Markdown: per row, what the FMUs return and before the fix. FMUs that return the same status with the
    same verdict share a line; its message is the first FMU's (the others differ only in names, if at all)."""
    models = sorted({o.model for o in found})
    lines = ["| hostile call | before (issue 11) | FMUs | returns | first message | verdict |",
             "|---|---|---|---|---|---|"]
    for row in dict.fromkeys(o.row for o in found):
        groups: dict[tuple, list] = {}
        for o in found:
            if o.row == row:
                groups.setdefault((o.returned, "ok" if not o.violations else "FAILS"), []).append(o)
        before = next(o.before for o in found if o.row == row)
        for (returned, verdict), group in groups.items():
            names = sorted(o.model for o in group)
            who = "all" if len(names) == len(models) and len(models) > 1 else ", ".join(names)
            first = group[0]
            alike = all(o.message.replace(o.model, "") == first.message.replace(first.model, "") for o in group)
            message = _cell(first.message) + ("" if alike or not first.message else f" ({first.model})")
            lines.append(f"| {row} | {before} | {who} | {returned.replace('|', '/')} | {message} | {verdict} |")
            row, before = "", ""   # the next groups of the same row
    return "\n".join(lines) + "\n"


def _cell(text_: str) -> str:
    text_ = text_[:160] + ("..." if len(text_) > 160 else "")
    return "`" + text_.replace("|", "\\|").replace("`", "'") + "`" if text_ else ""


def work_folder() -> Path:
    """A new folder for one run's extracted FMUs (the caller removes it: ``shutil.rmtree``)."""
    return Path(tempfile.mkdtemp(prefix="abs-cosim-fuzz-"))
