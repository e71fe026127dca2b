#!/usr/bin/env python3
"""The four-wheel car's cost (issue 13's goal: car-split-mu from 100 km/h at 1 ms in <= 1 s of wall time per
simulated second on this machine), side by side in one run (run on demand).

Two cars on the same scenario, interleaved (A, B, A, B, ...), each run ``--repeat`` times over the same
horizon with the stop condition off, the fastest run of each reported (a busy moment of a shared machine
only adds time):

* ``TwoAxleCar``: quasi-static load transfer, an algebraic loop of the four loads with the eight tire forces,
  solved at every communication point;
* ``TwoAxleCarLagged``: the loads through a first-order lag (0.05 s), no loop.

For each: wall seconds per simulated second, loop evaluations per step, FMU calls per step, and where one
step's time goes by instance and FMI call (every call timed, in a run of its own: ``fmi.CallTimer``).

    python benchmarks/car.py [--scenario car-split-mu] [--horizon 2.0] [--repeat 3] [--docs DIR]
"""

from __future__ import annotations

import sys
from pathlib import Path

from machine import interleaved_walls, measured, scenario_arguments, timed_run, write_page

from abs_cosim.engines.master import CoSimulation
from abs_cosim.engines.simulation import prepare
from abs_cosim.measure import metrics
from abs_cosim.system.assembly import build_system

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
SECTION = "car"
GOAL_S_PER_S = 1.0  # issue 13: wall seconds per simulated second on car-split-mu at 1 ms
CARS = ("TwoAxleCar", "TwoAxleCarLagged")


def _system(scenario: str, car: str, horizon: float):
    sc = prepare(scenario, stop_time=horizon)
    sc.stop_when = None
    sc.no_stop_condition = True
    sc.components["car"].fmu = car
    return build_system(sc)


def measure(scenario: str, horizon: float, repeat: int) -> dict:
    systems = {car: _system(scenario, car, horizon) for car in CARS}
    masters = {car: CoSimulation(s, metrics.signals_needed(s)) for car, s in systems.items()}
    out = {car: {} for car in CARS}
    try:
        for car, m in masters.items():  # instantiate once: the timed runs reset
            r = m.run()
            out[car]["steps"] = len(r.time) - 1
            out[car]["loop_evaluations"] = m.loop_evaluations
            out[car]["distance"] = float(r["car.distance"][-1])
        for car, walls in interleaved_walls(masters, repeat).items():
            out[car]["walls"] = walls
        for car, system in systems.items():
            timer, wall = timed_run(system, metrics.signals_needed(system))
            steps = out[car]["steps"]
            out[car]["timed"] = {"wall_s": wall, "inside_s": timer.seconds, "calls_per_step": timer.calls / steps,
                                 "by_call": {f"{i} {f}": (s / steps * 1e6, c / steps)
                                             for (i, f), (s, c) in timer.by_call.items() if c}}
    finally:
        for m in masters.values():
            m.close()
        for s in systems.values():
            s.close()
    for v in out.values():
        v["wall_s"] = min(v["walls"])
    return out


def _by_instance(timed: dict) -> dict:
    """instance -> µs a step inside all its calls (steps, gets, sets, derivatives)."""
    rows: dict[str, float] = {}
    for key, (us, calls) in timed["by_call"].items():
        if calls >= 0.05:  # not the set-up's calls
            instance = key.split(" ", 1)[0]
            rows[instance] = rows.get(instance, 0.0) + us
    return rows


def report(scenario: str, horizon: float, m: dict) -> str:
    lines = [f"{measured()}; `python benchmarks/car.py --scenario {scenario} --horizon {horizon:g}`.", "",
             f"{scenario} at 1 ms over {horizon:g} s of simulated time, the stop condition off, the fastest of "
             f"{len(m[CARS[0]]['walls'])} interleaved runs of each car (issue 13's goal: ≤ {GOAL_S_PER_S:g} s of "
             "wall time per simulated second):", "",
             "| car | wall s per simulated s | goal met | loop evaluations a step | FMU calls a step | µs a step inside FMU calls | the master's own µs a step |",
             "|---|---|---|---|---|---|---|"]
    for car in CARS:
        v = m[car]
        steps = v["steps"]
        per_s = v["wall_s"] / horizon
        t = v["timed"]
        own = (t["wall_s"] - t["inside_s"]) / steps * 1e6
        lines.append(f"| `{car}` | {per_s:.2f} | {'yes' if per_s <= GOAL_S_PER_S else 'no'} | "
                     f"{v['loop_evaluations'] / steps:.1f} | {t['calls_per_step']:.0f} | "
                     f"{t['inside_s'] / steps * 1e6:.0f} | {own:.0f} |")
    lines += ["", f"Side by side: the lagged car takes {m[CARS[1]]['wall_s'] / m[CARS[0]]['wall_s']:.2f}× the "
              "quasi-static car's time.", "",
              "Each instance's µs a step inside its FMI calls (one timed run of each car; a timed run is slower "
              "than an untimed one by the timer's own cost):", "",
              "| instance | " + " | ".join(f"`{c}`" for c in CARS) + " |", "|---|" + "---|" * len(CARS)]
    tables = {car: _by_instance(m[car]["timed"]) for car in CARS}
    instances = sorted(set().union(*tables.values()), key=lambda i: -tables[CARS[0]].get(i, 0.0))
    for instance in instances:
        lines.append(f"| {instance} | " + " | ".join(f"{tables[c].get(instance, 0.0):.0f}" for c in CARS) + " |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    args = scenario_arguments(__doc__.splitlines()[0], DOCS, "car-split-mu", argv)
    m = measure(args.scenario, args.horizon, args.repeat)
    write_page(args.docs, SECTION, "## The four-wheel car\n\n" + report(args.scenario, args.horizon, m))
    return 0


if __name__ == "__main__":
    sys.exit(main())
