#!/usr/bin/env python3
"""Algebraic-loop cost per communication step (run on demand): loop evaluations, FMI calls and wall time,
the master's Newton step with the FMUs' directional derivatives against the finite-difference path it
falls back to (the same CoSimulation with ``loop_jacobian.for_loop`` returning None), side by side.

A loop evaluation sets every loop input and reads every loop output (``CoSimulation.loop_evaluations``;
the differencing path's first read counts as one). Counts are exact; the time is the best of five interleaved runs
in this process.

    python benchmarks/loop_evaluations.py [SCENARIO ...] [--docs DIR]     (default: panic-dry thesis-smc)
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from abs_cosim.engines import loop_jacobian
from abs_cosim.engines.master import CoSimulation
from abs_cosim.fmi.fmu import CallTimer, time_calls
from abs_cosim.system.assembly import build_system
from abs_cosim.system.loading import load

from machine import measured, write_page

ROOT = Path(__file__).resolve().parents[1]
SECTION = "loop-evaluations"
NEWTON = loop_jacobian.for_loop


def differences_only(*args, **kwargs):
    return None


def measure(name: str, repeats: int = 5) -> dict:
    """Both ways on one scenario: each its own CoSimulation (and instances, and call timer), the runs
    interleaved, the best of ``repeats``."""
    masters = {}
    try:
        for mode, for_loop in (("differences", differences_only), ("directional derivatives", NEWTON)):
            loop_jacobian.for_loop = for_loop  # read when the master makes its loops (its first run)
            timer = CallTimer()
            time_calls(timer)
            system = build_system(load(name))
            co = CoSimulation(system)
            co.run()
            masters[mode] = (co, timer, system)
            time_calls(None)
    finally:
        loop_jacobian.for_loop = NEWTON
        time_calls(None)
    rows = {mode: {"best": None} for mode in masters}
    try:
        for _ in range(repeats):
            for mode, (co, timer, _) in masters.items():
                calls = timer.calls
                t0 = time.perf_counter()
                result = co.run()
                seconds = time.perf_counter() - t0
                steps = len(result.time) - 1
                row = rows[mode]
                row["best"] = min(row["best"] or seconds, seconds)
                row.update({"loop evaluations / step": co.loop_evaluations / steps,
                            "FMI calls / step": (timer.calls - calls) / steps,
                            "us / step": row["best"] / steps * 1e6})
    finally:
        for co, _, system in masters.values():
            co.close()
            system.close()
    return {mode: {k: v for k, v in row.items() if k != "best"} for mode, row in rows.items()}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="*", default=["panic-dry", "thesis-smc"])
    parser.add_argument("--docs", type=Path, default=ROOT / "docs", help="the docs folder to write into")
    args = parser.parse_args(argv)
    lines = ["| scenario | the loop's Jacobian | loop evaluations a step | FMI calls a step | µs a step (calls timed) |",
             "|---|---|---|---|---|"]
    for name in args.scenarios:
        for mode, row in measure(name).items():
            print(f"{name:12s} {mode:24s} " + "  ".join(f"{k} {v:.2f}" for k, v in row.items()))
            lines.append(f"| {name} | {mode} | {row['loop evaluations / step']:.2f} | {row['FMI calls / step']:.2f} | "
                         f"{row['us / step']:.0f} |")
    body = (f"{measured()}. Each scenario's stop, the master's Newton step with the FMUs' directional "
            "derivatives and with the finite differences it falls back to, each its own instances, runs "
            "interleaved, the best of five; every FMI call timed (CallTimer), so the µs include the timer's "
            "cost.\n\n"
            + "\n".join(lines) + "\n")
    write_page(args.docs, SECTION, body)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
