#!/usr/bin/env python3
"""Cost of one FMI call of every FMU, as a bare ctypes host sees it (run on demand; issue 12 item 7).

For every FMU in dist/ (and two trivial pythonfmu FMUs, the floors: one port each way, and four inputs
and five outputs, the widest of ours): its binary loaded with ctypes, one
instance made through fmi2Instantiate with C callbacks, set up and initialised, then ``--calls`` (default
20 000) rounds of, interleaved,

* fmi2SetReal of all its Real inputs (their start values),
* fmi2GetReal of all its Real outputs,
* fmi2DoStep of 1 ms,

each call timed alone with ``time.perf_counter_ns``; the table gives the medians. Every ``--reset`` steps
(default 100: 0.1 s, the span of the default experiments) the instance is reset and initialised again,
untimed, so that no model runs far outside the states its inputs make. The empty timer (two
perf_counter_ns calls with nothing between) is measured in the same loop and given in the page, not
subtracted.

The floor: a pythonfmu slave with one Real input, one Real output (the input) and a doStep that returns
True, built in a temporary folder with pythonfmu's own builder and binary (no shim): what any pythonfmu
FMU costs per call before its model does anything; the wide floor the same with four Real inputs and
five outputs (pythonfmu's cost grows with the values a call carries). Issue 12's targets (≤ 2.5 µs a get
or set, ≤ 3 µs a step) were set where the floor took 1.6, 1.4 and 1.0 µs; the last column reads them as
those multiples of the floor measured in the same run.

Each FMU is measured in a process of its own (``--child``). With ``--compare DIR`` the same FMUs built from
other sources (``DIR/<model>.fmu``, e.g. an earlier commit) are measured too, each right after its
counterpart, in the "before" columns: on a shared machine only numbers of one run compare. Each FMU
(and its counterpart) runs ``--repeat`` times, alternately, and the table keeps the smallest of each median.

    python benchmarks/fmu_calls.py [--calls N] [--fmus QuarterCar,PIController] [--no-floor]
                                   [--compare DIR --compare-label "commit d5846ea"]
"""

from __future__ import annotations

import argparse
import ctypes
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

from machine import measured, write_page

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
STEP = 1e-3
#: the issue's targets [µs]: a get or set of all ports; a doStep of every FMU but the distributed tire
TARGET_PORTS, TARGET_STEP, STEP_EXEMPT = 2.5, 3.0, ("LuGreDistributedTire",)
#: the floor issue 12 measured its targets against (its table: 1.6 µs a set, 1.4 a get, 1.0 a step), so
#: the targets as multiples of a floor, for a machine whose floor is another
ISSUE_FLOOR = {"set": 1.6, "get": 1.4, "step": 1.0}
RELATIVE_TARGET = {"set": TARGET_PORTS / ISSUE_FLOOR["set"], "get": TARGET_PORTS / ISSUE_FLOOR["get"],
                   "step": TARGET_STEP / ISSUE_FLOOR["step"]}

fmi2Component = ctypes.c_void_p
LOGGER = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p)
ALLOCATE = ctypes.CFUNCTYPE(ctypes.c_void_p, ctypes.c_size_t, ctypes.c_size_t)
FREE = ctypes.CFUNCTYPE(None, ctypes.c_void_p)
STEP_FINISHED = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int)


class Callbacks(ctypes.Structure):
    _fields_ = [("logger", LOGGER), ("allocateMemory", ALLOCATE), ("freeMemory", FREE),
                ("stepFinished", STEP_FINISHED), ("componentEnvironment", ctypes.c_void_p)]


_libc = ctypes.CDLL(None)
_libc.calloc.restype, _libc.calloc.argtypes = ctypes.c_void_p, [ctypes.c_size_t, ctypes.c_size_t]
_libc.free.argtypes = [ctypes.c_void_p]


def _log(env, instance, status, category, message):
    if status >= 3:  # fmi2Error and worse: a benchmark of failing calls measures nothing
        print(f"  [{instance.decode()}] {category.decode()}: {message.decode(errors='replace')}", file=sys.stderr)


CALLBACKS = Callbacks(LOGGER(_log), ALLOCATE(lambda n, size: _libc.calloc(n, size)),
                      FREE(lambda p: _libc.free(p)), STEP_FINISHED(0), None)


class Instance:
    """One FMU unpacked into ``folder``, its binary loaded with ctypes and one instance of it, initialised."""

    def __init__(self, fmu: Path, folder: Path):
        with zipfile.ZipFile(fmu) as z:
            z.extractall(folder)
        md = ET.parse(folder / "modelDescription.xml").getroot()
        self.name = md.find("CoSimulation").get("modelIdentifier")
        reals = [(int(v.get("valueReference")), v.get("causality"), v.find("Real"))
                 for v in md.iter("ScalarVariable") if v.find("Real") is not None]
        inputs = [(vr, float(r.get("start"))) for vr, causality, r in reals if causality == "input"]
        outputs = [vr for vr, causality, _ in reals if causality == "output"]
        self.n_in, self.n_out = len(inputs), len(outputs)
        self.in_vr = (ctypes.c_uint * len(inputs))(*(vr for vr, _ in inputs))
        self.in_val = (ctypes.c_double * len(inputs))(*(x for _, x in inputs))
        self.out_vr = (ctypes.c_uint * len(outputs))(*outputs)
        self.out_val = (ctypes.c_double * len(outputs))()
        lib = ctypes.CDLL(str(folder / "binaries" / "linux64" / f"{self.name}.so"))
        self.lib = lib
        lib.fmi2Instantiate.restype = fmi2Component
        lib.fmi2Instantiate.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p,
                                        ctypes.POINTER(Callbacks), ctypes.c_int, ctypes.c_int]
        for f in ("fmi2SetupExperiment", "fmi2EnterInitializationMode", "fmi2ExitInitializationMode",
                  "fmi2Reset", "fmi2Terminate", "fmi2FreeInstance", "fmi2SetReal", "fmi2GetReal", "fmi2DoStep"):
            getattr(lib, f).restype = ctypes.c_int
        lib.fmi2SetupExperiment.argtypes = [fmi2Component, ctypes.c_int, ctypes.c_double, ctypes.c_double,
                                            ctypes.c_int, ctypes.c_double]
        for f in ("fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Reset", "fmi2Terminate"):
            getattr(lib, f).argtypes = [fmi2Component]
        lib.fmi2FreeInstance.argtypes = [fmi2Component]
        lib.fmi2FreeInstance.restype = None
        lib.fmi2SetReal.argtypes = [fmi2Component, ctypes.POINTER(ctypes.c_uint), ctypes.c_size_t,
                                    ctypes.POINTER(ctypes.c_double)]
        lib.fmi2GetReal.argtypes = lib.fmi2SetReal.argtypes
        lib.fmi2DoStep.argtypes = [fmi2Component, ctypes.c_double, ctypes.c_double, ctypes.c_int]
        self.c = lib.fmi2Instantiate(self.name.encode(), 1, md.get("guid").encode(),
                                     (folder / "resources").as_uri().encode(), ctypes.byref(CALLBACKS), 0, 0)
        if not self.c:
            raise RuntimeError(f"{self.name}: fmi2Instantiate failed")
        self.initialise()

    def _ok(self, status: int, what: str) -> None:
        if status > 1:
            raise RuntimeError(f"{self.name}: {what} returned status {status}")

    def initialise(self) -> None:
        lib, c = self.lib, self.c
        self._ok(lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment")
        self._ok(lib.fmi2EnterInitializationMode(c), "fmi2EnterInitializationMode")
        self._ok(lib.fmi2ExitInitializationMode(c), "fmi2ExitInitializationMode")

    def reset(self) -> None:
        self._ok(self.lib.fmi2Reset(self.c), "fmi2Reset")
        self.initialise()

    def free(self) -> None:
        self.lib.fmi2Terminate(self.c)
        self.lib.fmi2FreeInstance(self.c)


def time_calls(inst: Instance, calls: int, reset_every: int) -> dict:
    """Median [µs] of each call over ``calls`` interleaved rounds (and of the empty timer)."""
    ns = time.perf_counter_ns
    set_real, get_real, do_step = inst.lib.fmi2SetReal, inst.lib.fmi2GetReal, inst.lib.fmi2DoStep
    c, in_vr, in_val, n_in = inst.c, inst.in_vr, inst.in_val, inst.n_in
    out_vr, out_val, n_out = inst.out_vr, inst.out_val, inst.n_out
    empty, sets, gets, steps = [], [], [], []
    failures = 0
    k = 0
    for _ in range(calls):
        if k == reset_every:
            inst.reset()
            k = 0
        t0 = ns()
        t1 = ns()
        s = set_real(c, in_vr, n_in, in_val)
        t2 = ns()
        g = get_real(c, out_vr, n_out, out_val)
        t3 = ns()
        d = do_step(c, k * STEP, STEP, 1)
        t4 = ns()
        k += 1
        failures += (s > 1) + (g > 1) + (d > 1)
        empty.append(t1 - t0)
        sets.append(t2 - t1)
        gets.append(t3 - t2)
        steps.append(t4 - t3)
    if failures:
        raise RuntimeError(f"{inst.name}: {failures} calls failed")
    med = lambda xs: statistics.median(xs) / 1000.0  # noqa: E731
    return {"name": inst.name, "inputs": n_in, "outputs_n": n_out, "set": med(sets), "get": med(gets),
            "step": med(steps), "timer": med(empty)}


def model_costs(name: str, calls: int, reset_every: int) -> dict:
    """Median [µs] of what the model's own code takes inside a get and a step, in this process: the
    adapter's ``output_values`` (the physics' outputs, and a controller's pending sample) and ``advance``
    (the physics' step, a controller's samples, the state kept), called directly on the slave class.
    What a call costs beyond these is the glue's: ctypes, pythonfmu, the shim and abs_fmu."""
    from abs_cosim.build.builder import FMU_SRC, load_slave_class

    if str(FMU_SRC) not in sys.path:
        sys.path.insert(0, str(FMU_SRC))
    slave = load_slave_class(name)(instance_name="costs")

    def initialise():
        slave.setup_experiment(0.0, None, None)
        slave.enter_initialization_mode()
        slave.exit_initialization_mode()

    initialise()
    model = slave._built_model()
    ns = time.perf_counter_ns
    outputs, steps, k = [], [], 0
    for _ in range(calls):
        if k == reset_every:
            initialise()
            k = 0
        t0 = ns()
        slave.output_values(model)
        t1 = ns()
        slave.advance(model, k * STEP, STEP)
        t2 = ns()
        k += 1
        outputs.append(t1 - t0)
        steps.append(t2 - t1)
    return {"outputs": statistics.median(outputs) / 1000.0, "advance": statistics.median(steps) / 1000.0}


_FLOOR_HEAD = '''
from pythonfmu import Fmi2Causality, Fmi2Slave, Real
'''

FLOOR_SLAVES = {  # pythonfmu builds the one Fmi2Slave subclass of a file: one file each
    "TrivialFloor": _FLOOR_HEAD + '''

class TrivialFloor(Fmi2Slave):
    """One input, one output (the input), a doStep that does nothing: pythonfmu's own cost per call."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.u = 0.0
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(Real("y", causality=Fmi2Causality.output, getter=lambda: self.u))

    def do_step(self, current_time, step_size):
        return True
''',
    "TrivialFloorWide": _FLOOR_HEAD + '''

class TrivialFloorWide(Fmi2Slave):
    """Four inputs, five outputs (the inputs, and their sum): the widest of our FMUs' ports, as cheap."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.u = [0.0] * 4
        for i in range(4):
            self.register_variable(Real(f"u{i}", causality=Fmi2Causality.input,
                                        getter=lambda i=i: self.u[i], setter=lambda v, i=i: self.u.__setitem__(i, v)))
            self.register_variable(Real(f"y{i}", causality=Fmi2Causality.output, getter=lambda i=i: self.u[i]))
        self.register_variable(Real("y4", causality=Fmi2Causality.output, getter=lambda: sum(self.u)))

    def do_step(self, current_time, step_size):
        return True
''',
}
FLOORS = tuple(FLOOR_SLAVES)


def build_floor(folder: Path) -> list[Path]:
    """The trivial pythonfmu FMUs, built with pythonfmu's builder into ``folder``."""
    paths = []
    for name, text in FLOOR_SLAVES.items():
        source = folder / f"{name.lower()}.py"
        source.write_text(text)
        subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f", str(source), "-d", str(folder)],
                       check=True, capture_output=True)
        paths.append(folder / f"{name}.fmu")
    return paths


def table(rows) -> str:
    before = any("before" in r for r in rows)
    head = ["FMU", "Real inputs", "Real outputs", "fmi2SetReal, all inputs [µs]", "fmi2GetReal, all outputs [µs]",
            "fmi2DoStep, 1 ms [µs]", "of these: model outputs [µs]", "model advance [µs]",
            "glue: get − outputs [µs]", "glue: step − advance [µs]"]
    if before:
        head += ["before: set [µs]", "before: get [µs]", "before: step [µs]"]
    floor = next((r for r in rows if r["name"] == "TrivialFloor"), None)
    wide = next((r for r in rows if r["name"] == "TrivialFloorWide"), None)
    if floor is not None:
        head += ["÷ floor: set / get / step"]
    if wide is not None:
        head += ["÷ wide floor: set / get / step"]
    head.append("targets (≤ 2.5 set/get, ≤ 3 step)")
    if floor is not None:
        head.append("targets ÷ floor (set ≤ {set:.2f}×, get ≤ {get:.2f}×, step ≤ {step:.1f}×)".format(**RELATIVE_TARGET))
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        relative = None
        if r["name"] in FLOORS:
            verdict = "the floor"
        else:
            if floor is not None:
                over = [f"{k} {r[k] / floor[k]:.2f}×" for k in ("set", "get", "step") if r[k] / floor[k] > RELATIVE_TARGET[k]
                        and not (k == "step" and r["name"] in STEP_EXEMPT)]
                relative = "met" if not over else "**missed**: " + ", ".join(over)
            ports = r["set"] <= TARGET_PORTS and r["get"] <= TARGET_PORTS
            step = r["step"] <= TARGET_STEP or r["name"] in STEP_EXEMPT
            verdict = "met" if ports and step else "**missed**"
        cells = [r["name"], str(r["inputs"]), str(r["outputs_n"]), f"{r['set']:.2f}", f"{r['get']:.2f}",
                 f"{r['step']:.2f}"]
        if "outputs" in r:
            cells += [f"{r['outputs']:.2f}", f"{r['advance']:.2f}", f"{r['get'] - r['outputs']:.2f}",
                      f"{r['step'] - r['advance']:.2f}"]
        else:
            cells += ["–"] * 4
        if before:
            b = r.get("before")
            cells += [f"{b['set']:.2f}", f"{b['get']:.2f}", f"{b['step']:.2f}"] if b else ["–"] * 3
        if floor is not None:
            cells.append(" / ".join(f"{r[k] / floor[k]:.2f}" for k in ("set", "get", "step")))
        if wide is not None:
            cells.append(" / ".join(f"{r[k] / wide[k]:.2f}" for k in ("set", "get", "step")))
        cells.append(verdict)
        if floor is not None:
            cells.append(relative or "the floor")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def measure(path: Path, calls: int, reset_every: int, costs: bool) -> dict:
    """One FMU's row, in this process."""
    with tempfile.TemporaryDirectory(prefix="fmu-calls-") as tmp:
        inst = Instance(path, Path(tmp))
        time_calls(inst, min(2000, calls), reset_every)  # warm-up: caches, the allocator
        inst.reset()
        row = time_calls(inst, calls, reset_every)
        inst.free()
    if costs and row["name"] not in FLOORS:
        row.update(model_costs(row["name"], calls, reset_every))
    return row


def measure_in_child(path: Path, calls: int, reset_every: int, costs: bool) -> dict:
    """One FMU's row, measured in a process of its own: the FMUs' Python packages (abs_fmu, abs_physics)
    are imported once per interpreter, so an FMU built from other sources needs an interpreter of its own."""
    command = [sys.executable, __file__, "--child", str(path), "--calls", str(calls), "--reset", str(reset_every)]
    if costs:
        command.append("--costs")
    done = subprocess.run(command, check=True, capture_output=True, text=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def least(runs: list[dict]) -> dict:
    """Each median's smallest over the repeated runs (the run least disturbed by other work)."""
    row = dict(runs[0])
    for key, value in row.items():
        if isinstance(value, float):
            row[key] = min(r[key] for r in runs)
    return row


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=20_000)
    ap.add_argument("--reset", type=int, default=100, help="steps between untimed resets")
    ap.add_argument("--fmus", default="", help="comma-separated model identifiers (default: every FMU in dist/)")
    ap.add_argument("--dist", type=Path, default=ROOT / "dist")
    ap.add_argument("--compare", type=Path, default=None,
                    help="a folder of the same FMUs built from other sources: measured side by side ('before')")
    ap.add_argument("--compare-label", default="other sources", help="what --compare's FMUs were built from")
    ap.add_argument("--repeat", type=int, default=3,
                    help="runs of each FMU (alternating with --compare's); the table keeps each median's smallest")
    ap.add_argument("--docs", type=Path, default=DOCS)
    ap.add_argument("--no-floor", action="store_true", help="skip the trivial pythonfmu FMU")
    ap.add_argument("--no-page", action="store_true", help="print the table, do not write docs/benchmarks.md")
    ap.add_argument("--child", type=Path, default=None, help=argparse.SUPPRESS)
    ap.add_argument("--costs", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child is not None:
        print(json.dumps(measure(args.child, args.calls, args.reset, args.costs)))
        return
    names = [n for n in args.fmus.split(",") if n]
    paths = sorted(args.dist.glob("*.fmu")) if not names else [args.dist / f"{n}.fmu" for n in names]
    rows, load = [], [os.getloadavg()[0]]
    with tempfile.TemporaryDirectory(prefix="fmu-calls-floor-") as tmp:
        if not args.no_floor:
            paths = build_floor(Path(tmp)) + paths
        for path in paths:
            other = args.compare / path.name if args.compare is not None else None
            runs, before = [], []
            for k in range(args.repeat):  # alternately: a busy spell of the machine meets both builds
                print(f"{path.stem}: {args.calls} rounds ({k + 1}/{args.repeat})", flush=True)
                runs.append(measure_in_child(path, args.calls, args.reset, costs=True))
                if other is not None and other.is_file():
                    before.append(measure_in_child(other, args.calls, args.reset, costs=False))
            row = least(runs)
            if before:
                row["before"] = least(before)
            rows.append(row)
            load.append(os.getloadavg()[0])
    timer = statistics.median(r["timer"] for r in rows)
    compared = (f" The \"before\" columns are the same FMUs built from {args.compare_label}, measured in the "
                f"same run, alternating with its counterpart." if args.compare is not None else "")
    body = (f"{measured()}.\n\nMedian of {args.calls} calls of each kind, interleaved (set, get, step), on one "
            f"instance of each FMU loaded with bare ctypes, each FMU in a process of its own, {args.repeat} "
            f"times (the smallest of the {args.repeat} medians: the run least disturbed); reset and "
            f"initialised again, untimed, every {args.reset} steps. Each time includes the timer's own cost, "
            f"{timer:.2f} µs (the median of an empty interval). TrivialFloor is a pythonfmu FMU with one input, "
            f"one output and an empty doStep (pythonfmu's binary, no shim): the floor of any pythonfmu call; "
            f"TrivialFloorWide the same with four inputs and five outputs, the widest of our FMUs' ports. Issue "
            f"12's targets were set where the floor took {ISSUE_FLOOR['set']:g}, {ISSUE_FLOOR['get']:g} and "
            f"{ISSUE_FLOOR['step']:g} µs; the last column reads them as those multiples of this run's floor. "
            f"\"Model outputs\" and \"model advance\" are the medians of the adapter's `output_values` and "
            f"`advance` called directly in the same process, as many times and reset the same way: the model's "
            f"own cost (physics, a controller's samples) inside a get and a step; the rest of a call is the "
            f"glue's (ctypes, pythonfmu, the shim, abs_fmu).{compared} The machine's load average (1 min) "
            f"over the run: {min(load):.1f} to {max(load):.1f} on {os.cpu_count()} cores.\n\n{table(rows)}")
    if args.no_page:
        print(body)
    else:
        write_page(args.docs, "fmu-calls", body)


if __name__ == "__main__":
    main()
