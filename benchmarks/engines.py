#!/usr/bin/env python3
"""One closed-loop stop in every engine, side by side in one run (run on demand).

panic-dry (driver, PI ABS, actuator, quarter car, distributed LuGre tire, road; 30 m/s, 1 ms) over a
fixed horizon (no stop condition: FMPy's simulate_ssp has none), in

* our master (Gauss-Seidel and Jacobi), warm (instances made once and reset, as sweeps run it) and
  cold (FMUs opened and instantiated for the run);
* the monolithic reference (scipy Radau on the same physics, no FMUs);
* ``fmpy.ssp.simulate_ssp`` on the SSP we export (cold by nature: it extracts and instantiates);
* libcosim on the same SSP, in its child process (stepping timed inside the child).

Each engine's stepping cost is separated from its fixed cost by also running it for a single
step. Repetitions are interleaved (engine A, B, C, A, B, C, ...) and the median is reported, so
a slow moment of the shared machine hits every engine alike. Then, in separate runs:

* our master's overhead: the FMI calls timed one by one (fmi.CallTimer); overhead = the
  untimed wall time minus the time inside FMU calls, each the fastest of at least five runs,
  timed and untimed interleaved; where a step's time goes, by instance and call;
* simulate_ssp's FMI calls counted and timed the same way (FMPy's call wrapper patched);
* each FMU's doStep alone and interleaved with the other FMUs' steps (what sharing the caches costs).

    python benchmarks/engines.py [--repeat 3] [--stop-time 3.5] [--step 1e-3]
"""

from __future__ import annotations

import argparse
import ctypes
import statistics
import tempfile
import time
from collections import Counter
from pathlib import Path

from abs_cosim.fmi import fmu as fmi
from abs_cosim.measure import metrics
from abs_cosim.engines.importers.fmpy_ssp import run_fmpy_ssp
from abs_cosim.engines.importers.libcosim import available as libcosim_available, run_libcosim
from abs_cosim.engines.master import CoSimulation
from abs_cosim.engines.reference import Reference
from abs_cosim.engines.simulation import prepare
from abs_cosim.engines.ssp_export import export_ssp
from abs_cosim.system.assembly import build_system

from machine import measured, write_page

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"  # --docs: where the page goes
SCENARIO = "panic-dry"


def _system(stop_time: float, step: float, algorithm: str = "gauss-seidel"):
    sc = prepare(SCENARIO, stop_time=stop_time, step_size=step, algorithm=algorithm)
    sc.stop_when = None
    return build_system(sc)


def _timed(fn):
    start = time.perf_counter()
    out = fn()
    return time.perf_counter() - start, out


class Engines:
    """Every engine, ready to run the horizon (``full``) or one step (``one``)."""

    def __init__(self, stop_time: float, step: float, tmp: Path):
        self.stop_time, self.step = stop_time, step
        self.n_steps = int(round(stop_time / step))
        self.systems = {alg: _system(stop_time, step, alg) for alg in ("gauss-seidel", "jacobi")}
        self.needed = metrics.signals_needed(self.systems["gauss-seidel"])
        self.masters = {alg: CoSimulation(s, self.needed) for alg, s in self.systems.items()}
        for m in self.masters.values():
            m.run()  # instantiate once: the warm runs reset
        self.ssp = export_ssp(self.systems["jacobi"], tmp / f"{SCENARIO}.ssp")

    def close(self):
        for m in self.masters.values():
            m.close()
        for s in self.systems.values():
            s.close()

    # each returns (wall seconds of the whole call, distance at the end); libcosim also its own timings
    def master(self, algorithm: str, steps: int | None = None):
        m = self.masters[algorithm]
        sc = m.system.scenario
        saved = sc.stop_time
        sc.stop_time = (steps or self.n_steps) * self.step
        try:
            wall, r = _timed(m.run)
        finally:
            sc.stop_time = saved
        return wall, float(r["car.x"][-1])

    def master_cold(self, algorithm: str):
        def run():
            system = _system(self.stop_time, self.step, algorithm)
            try:
                with CoSimulation(system, self.needed) as m:
                    return m.run()
            finally:
                system.close()
        wall, r = _timed(run)
        return wall, float(r["car.x"][-1])

    def reference(self):
        wall, r = _timed(lambda: Reference(self.systems["gauss-seidel"], self.needed).run())
        return wall, float(r["car.x"][-1])

    def fmpy_ssp(self, steps: int | None = None):
        wall, r = _timed(lambda: run_fmpy_ssp(self.systems["jacobi"], ssp=self.ssp,
                                              stop_time=(steps or self.n_steps) * self.step))
        return wall, float(r["car.x"][-1])

    def libcosim(self, steps: int | None = None):
        wall, r = _timed(lambda: run_libcosim(self.systems["jacobi"], ssp=self.ssp,
                                              stop_time=(steps or self.n_steps) * self.step))
        return wall, r.info["stepping_s"], r.info["setup_s"], float(r["car.x"][-1])


def measure(stop_time: float, step: float, repeat: int) -> dict:
    with tempfile.TemporaryDirectory(prefix="abs_cosim_bench_") as tmp:
        e = Engines(stop_time, step, Path(tmp))
        try:
            runs: dict[str, list] = {}
            for rep in range(repeat):
                print(f"repetition {rep + 1}/{repeat}", flush=True)
                for alg in ("gauss-seidel", "jacobi"):
                    runs.setdefault(f"master {alg} warm", []).append(e.master(alg))
                    runs.setdefault(f"master {alg} one step", []).append(e.master(alg, steps=1))
                    runs.setdefault(f"master {alg} cold", []).append(e.master_cold(alg))
                runs.setdefault("reference", []).append(e.reference())
                runs.setdefault("fmpy-ssp", []).append(e.fmpy_ssp())
                runs.setdefault("fmpy-ssp one step", []).append(e.fmpy_ssp(steps=1))
                if libcosim_available():
                    runs.setdefault("libcosim", []).append(e.libcosim())
            out = {"runs": runs, "n_steps": e.n_steps, "stop_time": stop_time, "step": step}
            out["master_overhead"] = _master_overhead(e, max(repeat, 5))
            out["ssp_calls"] = _ssp_calls(e)
            out["interleaving"] = _interleaving(e)
        finally:
            e.close()
    return out


def _master_overhead(e: Engines, repeat: int) -> dict:
    """Our master's time inside FMU calls (every call timed), for both algorithms: runs with the calls
    timed interleaved with untimed ones, the fastest of each; the calls of the fastest timed run by
    instance and function."""
    out = {}
    for alg, system in e.systems.items():
        timer = fmi.CallTimer()
        fmi.time_calls(timer)
        try:
            timed = CoSimulation(system, e.needed)
            timed.run()
        finally:
            fmi.time_calls(None)
        walls, insides = [], []
        try:
            for _ in range(repeat):
                walls.append(e.master(alg)[0])
                timer.reset()
                wall_timed, _ = _timed(timed.run)
                insides.append((timer.seconds, wall_timed, timer.calls,
                                {key: tuple(v) for key, v in timer.by_call.items() if v[1]}))
        finally:
            timed.close()
        # the least disturbed of each: a busy moment of a shared machine only adds time, and the overhead is
        # a difference of two of these, which a median of few runs leaves at the mercy of one slow spell
        inside, wall_timed, calls, by_call = min(insides, key=lambda r: r[0])
        out[alg] = {"inside_fmu_s": inside, "calls_per_step": calls / e.n_steps,
                    "wall_s": min(walls), "wall_timed_s": wall_timed,
                    "by_call": {f"{i} {f}": {"us_per_step": s / e.n_steps * 1e6, "calls_per_step": c / e.n_steps}
                                for (i, f), (s, c) in by_call.items()}}
    return out


def _interleaving(e: Engines, rounds: int = 1000, repeat: int = 3) -> dict:
    """What one fmi2DoStep of each FMU costs alone (``rounds`` steps of that FMU in a row) and interleaved
    with the other FMUs' steps (``rounds`` rounds of every FMU stepping once, in stepping order), on the
    warm Gauss-Seidel master's instances, inputs held: the smallest of ``repeat`` medians, in µs."""
    m = e.masters["gauss-seidel"]
    sc = m.system.scenario
    saved = sc.stop_time
    sc.stop_time = 0.05  # instances initialised and braking, then stepped on from there
    try:
        m.run()
    finally:
        sc.stop_time = saved
    order = list(m.system.stepping_order)
    calls = {name: (m.io[name]._do_step, m.io[name]._component) for name in order}
    clock = time.perf_counter_ns
    now = {name: m.io[name].instance.time for name in order}  # where each instance's last step ended

    def step(name):
        do_step, component = calls[name]
        start = clock()
        status = do_step(component, now[name], e.step, 1)
        spent = clock() - start
        if status > 1:
            raise RuntimeError(f"{name}: fmi2DoStep returned {status} at t = {now[name]:g}")
        now[name] += e.step
        return spent

    alone = {name: [] for name in order}
    together = {name: [] for name in order}
    for _ in range(repeat):  # alternately, the smallest median of each: the least disturbed
        for name in order:
            alone[name].append(statistics.median(step(name) for _ in range(rounds)) / 1000)
        spent = {name: [] for name in order}
        for _ in range(rounds):
            for name in order:
                spent[name].append(step(name))
        for name in order:
            together[name].append(statistics.median(spent[name]) / 1000)
    m.run()  # leave the instances as a run leaves them
    return {name: {"alone_us": min(alone[name]), "interleaved_us": min(together[name])} for name in order}


def _ssp_calls(e: Engines) -> dict:
    """simulate_ssp's FMI calls: how many per step, and the time inside them."""
    from fmpy.fmi1 import _FMU

    original = _FMU._call
    counts: Counter = Counter()
    inside = [0.0]

    def call(self, fname, *args):
        f = self._functions[fname]
        start = time.perf_counter()
        res = f(*args)
        inside[0] += time.perf_counter() - start
        counts[fname] += 1
        if f.restype is ctypes.c_int and res > 1:
            from fmpy.fmi1 import FMICallException
            raise FMICallException(function=fname, status=res)
        return res

    _FMU._call = call
    try:
        wall, _ = e.fmpy_ssp()
    finally:
        _FMU._call = original
    per_step = {k: v / e.n_steps for k, v in counts.items() if v >= e.n_steps}
    return {"inside_fmu_s": inside[0], "wall_timed_s": wall, "calls_per_step": sum(per_step.values()),
            "by_function": per_step}


def report(m: dict) -> str:
    runs, n = m["runs"], m["n_steps"]
    med = {k: statistics.median([r[0] for r in v]) for k, v in runs.items()}
    x = {k: v[0][-1] for k, v in runs.items()}
    rows = []  # engine, total wall, stepping wall, per step us, distance

    def add(label, key, one=None):
        rows.append((label, med[key], med[key] - med[one] if one else None, x[key]))

    add("our master, Gauss-Seidel (warm: reset, not re-instantiated)", "master gauss-seidel warm",
        "master gauss-seidel one step")
    add("our master, Jacobi (warm)", "master jacobi warm", "master jacobi one step")
    add("our master, Gauss-Seidel (cold: open FMUs, instantiate, run)", "master gauss-seidel cold")
    add("our master, Jacobi (cold)", "master jacobi cold")
    add("monolithic reference (Radau, rtol 1e-9; no FMUs)", "reference")
    add("fmpy.ssp.simulate_ssp (extract, instantiate, run)", "fmpy-ssp", "fmpy-ssp one step")
    if "libcosim" in runs:
        rows.append(("libcosim 0.11 (child process; stepping timed inside it)", med["libcosim"],
                     statistics.median([r[1] for r in runs["libcosim"]]), x["libcosim"]))
    ours = rows[0][2]
    lines = ["| engine | wall, whole call [s] | wall, stepping only [s] | per step [µs] | stepping vs our master (GS) | x(end) [m] |",
             "|---|---|---|---|---|---|"]
    for label, total, step_s, dist in rows:
        stepping = (f"{step_s:.3f} | {step_s / n * 1e6:.0f} | {step_s / ours:.2f}×" if step_s is not None
                    else "— | — | —")
        lines.append(f"| {label} | {total:.3f} | {stepping} | {dist:.4f} |")
    oh = m["master_overhead"]
    sspc = m["ssp_calls"]
    lines += ["", "| master | wall [s] | inside FMU calls [s] | overhead [s] | overhead / inside FMU | FMI calls per step |",
              "|---|---|---|---|---|---|"]
    for alg, o in oh.items():
        over = o["wall_s"] - o["inside_fmu_s"]
        lines.append(f"| ours, {alg} | {o['wall_s']:.3f} | {o['inside_fmu_s']:.3f} | {over:.3f} | "
                     f"{over / o['inside_fmu_s']:.0%} | {o['calls_per_step']:.1f} |")
    ssp_total = med["fmpy-ssp"]
    lines.append(f"| fmpy.ssp.simulate_ssp | {ssp_total:.3f} | {sspc['inside_fmu_s']:.3f} | "
                 f"{ssp_total - sspc['inside_fmu_s']:.3f} | {(ssp_total - sspc['inside_fmu_s']) / sspc['inside_fmu_s']:.0%} | "
                 f"{sspc['calls_per_step']:.1f} |")
    by = ", ".join(f"{k} {v:.0f}" for k, v in sorted(sspc["by_function"].items()))
    lines += ["", f"simulate_ssp's calls per step: {by}."]
    lines += ["", where_the_time_goes(oh["gauss-seidel"], n)]
    if "interleaving" in m:
        lines += ["", "One fmi2DoStep of each FMU alone (1000 steps of that FMU in a row) and interleaved with the "
                  "other FMUs' steps (1000 rounds of all six stepping once, in stepping order), on the warm "
                  "master's instances with their inputs held; the smallest of three medians, alternately:", "",
                  "| instance | doStep alone [µs] | interleaved [µs] | interleaved ÷ alone |", "|---|---|---|---|"]
        for name, r in m["interleaving"].items():
            lines.append(f"| {name} | {r['alone_us']:.1f} | {r['interleaved_us']:.1f} | "
                         f"{r['interleaved_us'] / r['alone_us']:.2f}× |")
    return "\n".join(lines) + "\n"


def where_the_time_goes(o: dict, n_steps: int) -> str:
    """One Gauss-Seidel step's wall time by instance and FMI call, and the master's own."""
    fn_names = {"fmi2DoStep": "doStep", "fmi2GetReal": "getReal", "fmi2SetReal": "setReal",
                "fmi2GetBoolean": "getBoolean", "fmi2GetDirectionalDerivative": "directional derivative"}
    table: dict[str, dict[str, tuple]] = {}
    for key, v in o["by_call"].items():
        instance, function = key.split(" ", 1)
        if v["calls_per_step"] >= 0.05:  # not set-up and initialisation's calls
            table.setdefault(instance, {})[fn_names.get(function, function)] = (v["us_per_step"], v["calls_per_step"])
    functions = [f for f in fn_names.values() if any(f in row for row in table.values())]
    per_step = o["wall_s"] / n_steps * 1e6
    lines = [f"Where one Gauss-Seidel step's {per_step:.0f} µs go (the fastest timed run: µs a step inside each "
             "instance's calls, and calls a step):", "",
             "| instance | " + " | ".join(functions) + " | all its calls |", "|---|" + "---|" * (len(functions) + 1)]
    for instance in sorted(table, key=lambda i: -sum(t for t, _ in table[i].values())):
        row = table[instance]
        cells = [f"{row[f][0]:.1f} ({row[f][1]:.2g})" if f in row else "—" for f in functions]
        lines.append(f"| {instance} | " + " | ".join(cells) + f" | {sum(t for t, _ in row.values()):.1f} |")
    inside = o["inside_fmu_s"] / n_steps * 1e6
    lines.append(f"| **the master's own** (wall − inside calls) | " + " | ".join("" for _ in functions)
                 + f" | {per_step - inside:.1f} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    global DOCS
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--stop-time", type=float, default=3.5)
    parser.add_argument("--step", type=float, default=1e-3)
    parser.add_argument("--section", default="engines")
    parser.add_argument("--docs", type=Path, default=DOCS, help="the docs folder to write into")
    args = parser.parse_args(argv)
    DOCS = args.docs
    m = measure(args.stop_time, args.step, args.repeat)
    body = (f"{measured()}. {SCENARIO}, {m['n_steps']} steps of "
            f"{args.step * 1e3:g} ms ({args.stop_time:g} s, no stop condition), median of {args.repeat} interleaved "
            "repetitions; stepping = whole call minus the same call for one step (libcosim: timed in its "
            "process).\n\n" + report(m))
    write_page(DOCS, args.section, body)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
