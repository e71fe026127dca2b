#!/usr/bin/env python3
"""How the cost of a co-simulation grows (run on demand): with the distributed tire's cells, with the
simulated time, and with the number of FMUs.

All on panic-dry at 1 ms with no stop condition, warm (instances made once, reset per run), the
median of three runs, everything in this one process one after another:

* cells: the distributed LuGre tire with N = 10 ... 400 cells along the contact patch, 1 s;
* simulated time: 0.5 ... 3.5 s of the same stop (per step the cost should stay flat: results are
  kept in memory as rows, nothing is re-read);
* FMUs: k independent corners (PI ABS, actuator, quarter car, tire, road; one driver for all) in
  one system, k = 1 ... 8, i.e. 6 ... 41 FMUs, 1 s.

    python benchmarks/cost_growth.py
"""

from __future__ import annotations

import argparse
import statistics
import time
import tomllib
from pathlib import Path

import abs_cosim
from abs_cosim.fmi import fmu as fmi
from abs_cosim.measure import metrics
from abs_cosim.engines.master import CoSimulation
from abs_cosim.engines.simulation import prepare
from abs_cosim.system.scenario import from_dict
from abs_cosim.system.assembly import build_system

from machine import measured, write_page

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"  # --docs: where the page and its figures go
FIGURE_NAME = "bench_cost_growth.png"


def _time_runs(sc, repeat: int = 3) -> dict:
    system = build_system(sc)
    try:
        timer = fmi.CallTimer()
        with CoSimulation(system, metrics.signals_needed(system)) as m:
            m.run()
            walls = []
            for _ in range(repeat):
                start = time.perf_counter()
                result = m.run()
                walls.append(time.perf_counter() - start)
        fmi.time_calls(timer)
        try:
            with CoSimulation(system, metrics.signals_needed(system)) as m:
                m.run()
                timer.seconds, timer.calls = 0.0, 0
                m.run()
        finally:
            fmi.time_calls(None)
    finally:
        system.close()
    steps = len(result.time) - 1
    wall = statistics.median(walls)
    return {"wall": wall, "steps": steps, "per_step_us": wall / steps * 1e6,
            "inside_us": timer.seconds / steps * 1e6, "calls": timer.calls / steps}


def _panic(stop_time: float, **changes):
    sc = prepare("panic-dry", stop_time=stop_time)
    sc.stop_when = None
    for comp, values in changes.items():
        sc.components[comp].parameters.update(values)
    return sc


def cells(values) -> list[dict]:
    rows = []
    for n in values:
        print(f"cells: N = {n}", flush=True)
        rows.append({"n": n, **_time_runs(_panic(1.0, tire={"n_cells": n}))})
    return rows


def horizon(values) -> list[dict]:
    rows = []
    for t in values:
        print(f"simulated time: {t} s", flush=True)
        rows.append({"t": t, **_time_runs(_panic(t))})
    return rows


def corners_scenario(k: int, stop_time: float = 1.0):
    """panic-dry with k independent corners sharing one driver."""
    data = tomllib.loads((Path(abs_cosim.__file__).parent / "scenarios" / "panic-dry.toml").read_text())
    components = {"driver": data["components"]["driver"]}
    connections = []
    for i in range(k):
        s = f"_{i + 1}"
        for name in ("abs", "actuator", "car", "tire", "road"):
            components[name + s] = data["components"][name]
        for c in data["connections"]:
            src, dst = (p.strip() for p in c.split("->"))
            src = src if src.startswith("driver.") else src.replace(".", s + ".", 1)
            dst = dst.replace(".", s + ".", 1)
            connections.append(f"{src} -> {dst}")
    simulation = {k_: v for k_, v in data["simulation"].items() if k_ not in ("stop_when", "record")}
    simulation["stop_time"] = stop_time
    simulation["open_inputs"] = [o.replace(".", f"_{i + 1}.", 1) for o in data["simulation"]["open_inputs"]
                                 for i in range(k)]
    return from_dict({"name": f"panic-dry-x{k}", "components": components, "connections": connections,
                      "simulation": simulation})


def fmus(values) -> list[dict]:
    rows = []
    for k in values:
        print(f"FMUs: {k} corners", flush=True)
        rows.append({"k": k, "fmus": 1 + 5 * k, **_time_runs(corners_scenario(k))})
    return rows


def _plot(c, h, f) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(11, 3.2))
    for ax, rows, key, label in ((axes[0], c, "n", "tire cells N"), (axes[1], h, "t", "simulated time [s]"),
                                 (axes[2], f, "fmus", "FMUs in the system")):
        x = [r[key] for r in rows]
        ax.plot(x, [r["per_step_us"] for r in rows], "o-", label="wall")
        ax.plot(x, [r["inside_us"] for r in rows], "s--", label="inside FMU calls")
        ax.set_xlabel(label)
        ax.set_ylabel("per step [µs]")
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
    axes[0].legend()
    fig.suptitle("Cost of a 1 ms communication step, panic-dry (warm)")
    fig.tight_layout()
    (DOCS / "figures").mkdir(parents=True, exist_ok=True)
    fig.savefig(DOCS / "figures" / FIGURE_NAME, dpi=110)
    plt.close(fig)


def _table(rows, key, label) -> list[str]:
    lines = [f"| {label} | steps | wall [s] | per step [µs] | inside FMU calls per step [µs] | FMI calls per step |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r[key]:g} | {r['steps']} | {r['wall']:.3f} | {r['per_step_us']:.0f} | {r['inside_us']:.0f} | "
                     f"{r['calls']:.1f} |")
    return lines


def main(argv=None) -> int:
    global DOCS
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", nargs="+", type=int, default=[10, 20, 40, 100, 200, 400])
    parser.add_argument("--times", nargs="+", type=float, default=[0.5, 1.0, 2.0, 3.5])
    parser.add_argument("--corners", nargs="+", type=int, default=[1, 2, 4, 8])
    parser.add_argument("--section", default="cost-growth")
    parser.add_argument("--docs", type=Path, default=DOCS, help="the docs folder to write into")
    args = parser.parse_args(argv)
    DOCS = args.docs
    c, h, f = cells(args.cells), horizon(args.times), fmus(args.corners)
    _plot(c, h, f)
    lines = [f"{measured()}.", ""]
    lines += ["Distributed tire cells (1 s):", ""] + _table(c, "n", "cells N") + [""]
    lines += ["Simulated time:", ""] + _table(h, "t", "simulated [s]") + [""]
    lines += ["Number of FMUs (k corners + one driver, 1 s):", ""] + _table(f, "fmus", "FMUs") + [""]
    lines += [f"![cost growth](figures/{FIGURE_NAME})", ""]
    body = "\n".join(lines)
    write_page(DOCS, args.section, body)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
