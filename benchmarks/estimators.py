#!/usr/bin/env python3
"""What a friction estimator per wheel costs (issue 15), side by side in one run (run on demand).

The four-wheel car with a PI controller at every wheel, three ways on the same scenario and horizon,
interleaved (A, B, C, A, B, C, ...), each run ``--repeat`` times with the stop condition off, the fastest run
of each reported (a busy moment of a shared machine only adds time):

* no estimator (18 FMUs: car, driver, four each of tire, road, actuator, controller);
* a SlipRLSEstimator at every wheel (22 FMUs);
* a LuGreObserverEstimator at every wheel (22 FMUs).

For each: wall seconds per simulated second (the mission's goal: a car of some twenty FMUs faster than real
time, <= 1), FMU calls a step, and the estimators' own µs a step inside their FMI calls (every call timed, in
a run of its own: ``fmi.CallTimer``).

    python benchmarks/estimators.py [--scenario car-split-mu-sides] [--horizon 2.0] [--repeat 3] [--docs DIR]
"""

from __future__ import annotations

import sys
from pathlib import Path

from machine import interleaved_walls, measured, scenario_arguments, timed_run, write_page

from abs_cosim.analysis.controllers import with_controller
from abs_cosim.analysis.estimators import LABELS, with_estimator
from abs_cosim.engines.master import CoSimulation
from abs_cosim.engines.simulation import prepare
from abs_cosim.measure import metrics
from abs_cosim.system.assembly import build_system

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
SECTION = "estimators"
GOAL_S_PER_S = 1.0
VARIANTS = ("none", "rls", "observer")


def _system(scenario: str, variant: str, horizon: float):
    sc = with_controller(prepare(scenario, stop_time=horizon), "pi")
    if variant != "none":
        sc = with_estimator(sc, variant)
    sc.stop_when = None
    sc.no_stop_condition = True
    return build_system(sc)


def measure(scenario: str, horizon: float, repeat: int) -> dict:
    systems = {v: _system(scenario, v, horizon) for v in VARIANTS}
    masters = {v: CoSimulation(s, metrics.signals_needed(s)) for v, s in systems.items()}
    out = {v: {"fmus": len(systems[v].components)} for v in VARIANTS}
    try:
        for v, m in masters.items():  # instantiate once: the timed runs reset
            out[v]["steps"] = len(m.run().time) - 1
        for v, walls in interleaved_walls(masters, repeat).items():
            out[v]["walls"] = walls
        for v, system in systems.items():
            timer, _ = timed_run(system, metrics.signals_needed(system))
            steps = out[v]["steps"]
            estimators = sum(s for (i, _), (s, c) in timer.by_call.items() if i.startswith("est_"))
            out[v]["calls_per_step"] = timer.calls / steps
            out[v]["estimators_us"] = estimators / steps * 1e6
    finally:
        for m in masters.values():
            m.close()
        for s in systems.values():
            s.close()
    for v in out.values():
        v["wall_s"] = min(v["walls"])
    return out


def report(scenario: str, horizon: float, m: dict) -> str:
    lines = [f"{measured()}; `python benchmarks/estimators.py --scenario {scenario} --horizon {horizon:g}`.", "",
             f"{scenario} with the PI at every wheel, at 1 ms over {horizon:g} s of simulated time, the stop "
             f"condition off, the fastest of {len(m[VARIANTS[0]]['walls'])} interleaved runs of each (the goal: "
             f"≤ {GOAL_S_PER_S:g} s of wall time per simulated second):", "",
             "| estimator | FMUs | wall s per simulated s | goal met | against none | FMU calls a step "
             "| µs a step in the four estimators (timed run) |", "|---|---|---|---|---|---|---|"]
    base = m["none"]["wall_s"]
    for v in VARIANTS:
        r = m[v]
        per_s = r["wall_s"] / horizon
        lines.append(f"| {LABELS[v] if v != 'none' else 'none (fixed belief)'} | {r['fmus']} | {per_s:.2f} | "
                     f"{'yes' if per_s <= GOAL_S_PER_S else 'no'} | {r['wall_s'] / base:.2f}× | "
                     f"{r['calls_per_step']:.0f} | {r['estimators_us']:.0f} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    args = scenario_arguments(__doc__.splitlines()[0], DOCS, "car-split-mu-sides", argv)
    m = measure(args.scenario, args.horizon, args.repeat)
    write_page(args.docs, SECTION, "## Friction estimators on the car\n\n" + report(args.scenario, args.horizon, m))
    return 0


if __name__ == "__main__":
    sys.exit(main())
