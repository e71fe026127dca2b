#!/usr/bin/env python3
"""Accuracy against the communication step, and wall time per simulated second (run on demand).

For each scenario the reference solver runs once (the ground truth); the co-simulation runs at steps
from 0.1 to 5 ms with Gauss-Seidel and with Jacobi, all in this one process, one after another. The
relative errors of distance and speed at the end, and the wall times, go into docs/benchmarks.md.

    python benchmarks/step_accuracy.py [--scenarios thesis-open-loop thesis-open-loop-ch5] [--steps ...]
    python benchmarks/step_accuracy.py --section closed-loop-accuracy --algorithms gauss-seidel \
        --scenarios thesis-pi panic-dry panic-dry+rule-based panic-dry+bang-bang --steps 2e-3 1e-3 5e-4 2.5e-4
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from abs_cosim.measure import metrics
from abs_cosim.analysis.controllers import with_controller
from abs_cosim.engines.master import CoSimulation
from abs_cosim.engines.reference import Reference
from abs_cosim.system.loading import load
from abs_cosim.system.assembly import build_system

from machine import measured, write_page

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"  # --docs: where the page goes
STEPS = (1e-4, 2e-4, 5e-4, 1e-3, 2e-3, 5e-3)


def _scenario(name: str):
    """A shipped scenario, or "scenario+controller" with a controller swapped in."""
    base, _, controller = name.partition("+")
    sc = load(base)
    return with_controller(sc, controller) if controller else sc


def measure(name: str, steps, algorithms=("gauss-seidel", "jacobi")) -> list[dict]:
    sc = _scenario(name)
    system = build_system(sc)
    needed = metrics.signals_needed(system)
    start = time.perf_counter()
    ref = Reference(system, needed).run()
    ref_wall = time.perf_counter() - start
    t_end = float(ref.time[-1])
    x_ref, v_ref = ref.at("car.x", t_end), ref.at("car.v", t_end)
    rows = [{"scenario": name, "engine": "reference (Radau, rtol 1e-9)", "step_ms": None, "err_x": 0.0,
             "err_v": 0.0, "wall_s": ref_wall, "wall_per_sim_s": ref_wall / (t_end - sc.start_time)}]
    system.close()
    for algorithm in algorithms:
        for h in steps:
            sc_h = _scenario(name)
            sc_h.step, sc_h.algorithm = h, algorithm
            system = build_system(sc_h)
            with CoSimulation(system, needed) as master:
                start = time.perf_counter()
                r = master.run()
                wall = time.perf_counter() - start
            system.close()
            rows.append({"scenario": name, "engine": f"co-simulation, {algorithm}", "step_ms": h * 1e3,
                         "err_x": abs(r.at("car.x", t_end) - x_ref) / abs(x_ref),
                         "err_v": abs(r.at("car.v", t_end) - v_ref) / abs(v_ref),
                         "wall_s": wall, "wall_per_sim_s": wall / (t_end - sc.start_time)})
            print(f"{name} {algorithm} h = {h * 1e3:g} ms: err x {rows[-1]['err_x']:.2e}, "
                  f"wall {wall:.2f} s", flush=True)
    return rows


def table(rows) -> str:
    lines = ["| scenario | engine | step [ms] | error in x(end) | error in v(end) | wall [s] | wall per simulated s |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        step = "—" if r["step_ms"] is None else f"{r['step_ms']:g}"
        lines.append(f"| {r['scenario']} | {r['engine']} | {step} | {r['err_x']:.2e} | {r['err_v']:.2e} | "
                     f"{r['wall_s']:.2f} | {r['wall_per_sim_s']:.2f} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    global DOCS
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenarios", nargs="+", default=["thesis-open-loop", "thesis-open-loop-ch5"])
    parser.add_argument("--steps", nargs="+", type=float, default=list(STEPS))
    parser.add_argument("--algorithms", nargs="+", default=["gauss-seidel", "jacobi"])
    parser.add_argument("--section", default="step-accuracy", help="the docs/benchmarks.md section to write")
    parser.add_argument("--docs", type=Path, default=DOCS, help="the docs folder to write into")
    args = parser.parse_args(argv)
    DOCS = args.docs
    rows = []
    for name in args.scenarios:
        rows += measure(name, args.steps, args.algorithms)
    body = (f"{measured()}; all runs in one process, one after "
            "another. Errors are relative to the reference solver at the end of the run (the stop, or "
            "t = 2.5 s for the open loop).\n\n" + table(rows) + "\n")
    write_page(DOCS, args.section, body)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
