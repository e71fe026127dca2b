#!/usr/bin/env python3
"""ABS on the four-wheel car, per wheel or per axle, judged as a type approval would (docs/full-vehicle.md).

    python studies/full_vehicle.py [--docs DIR] [--workers 2] [--runs DIR]

Runs the shipped grid ``car-catalogue`` on Dask (issue 14's twelve catalogue scenarios x PI, sliding
mode, rule-based, bang-bang x individual, select-low, individual front with select-low rear, one controller
per axle; resumable: ``--runs`` keeps the tables, default results/full-vehicle), each scenario without ABS,
the grid ``car-yaw-delay`` (the PI mix with the yaw-moment build-up delay off and at three rates, against
three drivers, on the mu-splits), and R13-H's k_M on the four uniform straight stops
(``analysis.adhesion``). Writes the tables of docs/full-vehicle.md between its markers.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from abs_cosim import simulate
from abs_cosim.analysis.adhesion import max_braking_rate
from abs_cosim.apps.pages import write_block
from abs_cosim.measure import approval
from abs_cosim.sweep.grid import load as load_grid
from abs_cosim.sweep.run import read_table, run_sweep
from abs_cosim.sweep.worker import OK
from abs_cosim.system.loading import load

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "full-vehicle.md"
UNIFORM = {"car-straight-dry": "dry", "car-straight-wet": "wet", "car-straight-snow": "snow",
           "car-straight-ice": "ice"}
SPLITS = ("car-split-mu", "car-split-mu-wet", "car-split-mu-sides")
STRATEGY_NAMES = {"individual": "individual", "select-low": "select-low", "per-axle": "per axle",
                  "individual-front-select-low-rear": "mix"}


def _fmt(value, digits=1, dash="–"):
    return dash if value is None or value != value else f"{value:.{digits}f}"


def _distance(row) -> str:
    text = _fmt(row["stopping_distance_m"])
    return text if row["stopped"] else f"> {text}"


def _card(row: dict, k_m) -> list:
    return approval.scorecard(row, k_m, split=row["scenario"] in SPLITS)


def _verdict(card) -> str:
    judged = [c for c in card if c.passed is not None]
    failed = [c.name for c in judged if not c.passed]
    return "pass" if not failed else "fail: " + ", ".join(_SHORT.get(n, n) for n in failed)


_SHORT = {"adhesion utilisation": "ε", "longest wheel lock above 15 km/h": "lock",
          "steering correction in the first 2 s": "steer 2 s", "steering correction overall": "steer",
          "body's largest distance from the lane centre": "lane"}


#: the drivers of the grid car-yaw-delay: (lag, gain, preview time) and what the table calls them
DRIVERS = (((0.15, 1.0, 1.0), "catalogue's"), ((0.3, 1.0, 1.0), "slower (lag 0.3 s)"),
           ((0.15, 2.0, 0.7), "tighter (gain 2, preview 0.7 s)"))


def _driver(row) -> tuple:
    return row["driver.tau_nm"], row["driver.preview_gain"], row["driver.preview_time"]


def _delay_table(rows: list, scenarios) -> str:
    """The yaw-moment delay's table: per split and driver, the delay off and at each rate."""
    names = dict(DRIVERS)
    lines = ["| scenario | driver | delay [N·m/s] | distance [m] | yaw peak [°/s] | steering 2 s / overall [°] | "
             "lane [m] | lock > 15 km/h [s] |", "|---|---|---|---|---|---|---|---|"]
    order = {d: i for i, (d, _) in enumerate(DRIVERS)}
    for r in sorted(rows, key=lambda r: (scenarios.index(r["scenario"]), order[_driver(r)], r["coord.ymb"],
                                          r["coord.ymb_rate"])):
        delay = f"{r['coord.ymb_rate']:.0f}" if r["coord.ymb"] else "off"
        lines.append(f"| `{r['scenario']}` | {names[_driver(r)]} | {delay} | {_distance(r)} | "
                     f"{_fmt(r['yaw_rate_peak_dps'])} | {_fmt(r['steering_correction_2s_deg'], 0)} / "
                     f"{_fmt(r['steering_wheel_peak_deg'], 0)} | {_fmt(r['lane_excursion_m'], 2)} | "
                     f"{_fmt(r['lock_above_15kmh_s'], 2)} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--docs", type=Path, default=DOC.parent, help="the docs folder to write into")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--runs", type=Path, default=ROOT / "results" / "full-vehicle")
    args = parser.parse_args(argv)
    doc = args.docs / DOC.name
    grid = load_grid("car-catalogue")
    print(f"car-catalogue: {grid.size()} cases on {args.workers} workers", file=sys.stderr)
    summary = run_sweep(grid, args.runs / "catalogue", workers=args.workers, figures=False)
    rows = [r for r in read_table(args.runs / "catalogue").to_pylist() if r["status"] == OK]
    failed = summary.failed
    scenarios = list(dict.fromkeys(c.values["scenario"] for c in grid.cases()))
    none = {}
    for name in scenarios:
        m = simulate(load(name)).metrics
        none[name] = {"scenario": name, "controller": "none", "strategy": "", **m}
        print(f"  {name} without ABS: {m['stopping_distance_m']:.1f} m", file=sys.stderr)
    delay_grid = load_grid("car-yaw-delay")
    print(f"car-yaw-delay: {delay_grid.size()} cases", file=sys.stderr)
    delay_summary = run_sweep(delay_grid, args.runs / "yaw-delay", workers=args.workers, figures=False)
    failed += delay_summary.failed
    delays = [r for r in read_table(args.runs / "yaw-delay").to_pylist() if r["status"] == OK]
    # the catalogue's driver with the delay at its defaults: a row of the scorecard
    ymb = {r["scenario"]: {**r, "strategy": "mix + delay"} for r in delays
           if r["coord.ymb"] and r["coord.ymb_rate"] == 2000.0 and _driver(r) == DRIVERS[0][0]}
    k_m = {}
    for name in UNIFORM:
        k_m[name] = max_braking_rate(name).k_m
        print(f"  k_M {name}: {k_m[name]:.3f}", file=sys.stderr)

    by = {(r["scenario"], r["controller"], r["strategy"]): r for r in rows}
    controllers = list(dict.fromkeys(c.values["controller"] for c in grid.cases()))
    strategies = list(dict.fromkeys(c.values["strategy"] for c in grid.cases()))

    # 1. per-axle control against individual control: distance, yaw, steering, per road
    lines = ["| scenario | controller | " + " | ".join(f"distance {STRATEGY_NAMES[s]} [m]" for s in strategies)
             + " | " + " | ".join(f"yaw peak {STRATEGY_NAMES[s]} [°/s]" for s in strategies) + " |",
             "|---|---|" + "---|" * (2 * len(strategies))]
    for name in scenarios:
        lines.append(f"| `{name}` | none | {_distance(none[name])} |" + " |" * (len(strategies) - 1)
                     + f" {_fmt(none[name]['yaw_rate_peak_dps'])} |" + " |" * (len(strategies) - 1))
        for c in controllers:
            cells = [by.get((name, c, s)) for s in strategies]
            lines.append(f"| `{name}` | {c} | " + " | ".join(_distance(r) if r else "–" for r in cells) + " | "
                         + " | ".join(_fmt(r["yaw_rate_peak_dps"]) if r else "–" for r in cells) + " |")
    write_block(doc, "strategy-table", "\n".join(lines) + "\n")

    # 2. the scorecard: epsilon on the uniform straight stops, the mu-split criteria on the splits
    lines = ["| scenario | controller | strategy | z_AL | k_M | ε | lock > 15 km/h [s] | steering 2 s / overall [°] "
             "| lane [m] | verdict |", "|---|---|---|---|---|---|---|---|---|---|"]
    for name in [*UNIFORM, *SPLITS]:
        for c in controllers:
            for s in strategies:
                r = by.get((name, c, s))
                if r is None:
                    continue
                card = _card(r, k_m.get(name))
                eps = next(x for x in card if x.name == "adhesion utilisation").value
                steer = (f"{_fmt(r['steering_correction_2s_deg'], 0)} / {_fmt(r['steering_wheel_peak_deg'], 0)}"
                         if name in SPLITS else "–")
                lines.append(f"| `{name}` | {c} | {STRATEGY_NAMES[s]} | {_fmt(r['braking_rate_z'], 3)} | "
                             f"{_fmt(k_m.get(name), 3)} | {_fmt(eps, 2)} | {_fmt(r['lock_above_15kmh_s'], 2)} | "
                             f"{steer} | {_fmt(r['lane_excursion_m'], 2) if name in SPLITS else '–'} | "
                             f"{_verdict(card)} |")
        if name in ymb:
            r = ymb[name]
            card = _card(r, None)
            lines.append(f"| `{name}` | pi | mix + yaw-moment delay | {_fmt(r['braking_rate_z'], 3)} | – | – | "
                         f"{_fmt(r['lock_above_15kmh_s'], 2)} | {_fmt(r['steering_correction_2s_deg'], 0)} / "
                         f"{_fmt(r['steering_wheel_peak_deg'], 0)} | {_fmt(r['lane_excursion_m'], 2)} | "
                         f"{_verdict(card)} |")
    write_block(doc, "scorecard", "\n".join(lines) + "\n")
    write_block(doc, "delay-table", _delay_table(delays, list(SPLITS)))
    write_block(doc, "study-runs", f"{len(rows)} catalogue runs ({failed} failed), {len(none)} without ABS, "
                                   f"{len(delays)} of the delay against three drivers, k_M searched on {len(k_m)} roads "
                                   f"({', '.join(f'{UNIFORM[n]} {v:.3f}' for n, v in k_m.items())}).\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
