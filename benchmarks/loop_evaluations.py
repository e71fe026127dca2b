#!/usr/bin/env python3
"""Algebraic-loop cost per communication step (run on demand): loop evaluations, FMI calls and wall time,
the master's Newton step with the FMUs' directional derivatives against the finite-difference path it
falls back to (the same CoSimulation with ``loop_jacobian.for_loop`` returning None), side by side.

A loop evaluation sets every loop input and reads every loop output (``CoSimulation.loop_evaluations``;
the differencing path's first read counts as one). Counts are exact; the time is the best of three runs
in this process.

    python benchmarks/loop_evaluations.py [SCENARIO ...]      (default: panic-dry thesis-smc)
"""

from __future__ import annotations

import sys
import time

from abs_cosim.engines import loop_jacobian
from abs_cosim.engines.master import CoSimulation
from abs_cosim.fmi.fmu import CallTimer, time_calls
from abs_cosim.system.assembly import build_system
from abs_cosim.system.loading import load

NEWTON = loop_jacobian.for_loop


def differences_only(*args, **kwargs):
    return None


def measure(name: str, repeats: int = 3) -> dict:
    rows = {}
    for mode, for_loop in (("differences", differences_only), ("directional derivatives", NEWTON)):
        loop_jacobian.for_loop = for_loop
        timer = CallTimer()
        time_calls(timer)
        system = build_system(load(name))
        with CoSimulation(system) as co:
            best = None
            for _ in range(repeats):
                calls = timer.calls
                t0 = time.perf_counter()
                result = co.run()
                seconds = time.perf_counter() - t0
                steps = len(result.time) - 1
                best = min(best or seconds, seconds)
            rows[mode] = {"loop evaluations / step": co.loop_evaluations / steps,
                          "FMI calls / step": (timer.calls - calls) / steps,
                          "us / step": best / steps * 1e6}
        time_calls(None)
    loop_jacobian.for_loop = NEWTON
    return rows


def main(argv=None) -> int:
    for name in (argv or sys.argv[1:]) or ["panic-dry", "thesis-smc"]:
        for mode, row in measure(name).items():
            print(f"{name:12s} {mode:24s} " + "  ".join(f"{k} {v:.2f}" for k, v in row.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
