#!/usr/bin/env python3
"""Sweep throughput on one and two Dask workers, and worker memory over a long sweep (run on demand).

Throughput: the same grid of panic stops (panic-dry, PI ABS, v0 from 8 to 20 m/s) run in this
process one by one (no Dask), then on a LocalCluster of 1 and of 2 process workers, one after
another. Parallel efficiency = T(1 worker) / (2 T(2 workers)), on the time after the cluster is up
(its start-up, reported apart, is paid once per sweep). Each worker's first case includes its
imports and opening the FMUs, in every configuration alike.

Memory: a seeded Monte Carlo sweep of ``--cases`` short stops (v0 uniform in 5..10 m/s, road
factor uniform in 1..2) on 2 workers; every case records its worker's resident memory after it
(the table's ``rss_mb``). Flat memory means no growth after the first cases: the slope over the
later cases is reported, per worker, and plotted.

    python benchmarks/sweep_scaling.py [--throughput-cases 40] [--cases 1000]
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np

from abs_cosim.sweep.run import read_table, run_sweep
from abs_cosim.sweep.grid import from_dict

from machine import measured, write_page

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"  # --docs: where the page and its figures go
FIGURE_NAME = "bench_sweep_memory.png"


def throughput(n_cases: int, tmp: Path) -> list[dict]:
    grid = from_dict({"name": "throughput", "scenario": "panic-dry",
                      "grid": {"car.v0": [float(v) for v in np.linspace(8.0, 20.0, n_cases)]}})
    rows = []
    for workers, label in ((0, "this process, one by one (no Dask)"), (1, "LocalCluster, 1 worker"),
                           (2, "LocalCluster, 2 workers")):
        print(f"throughput: {label}", flush=True)
        summary = run_sweep(grid, tmp / f"throughput-{workers}", workers=workers, figures=False)
        table = read_table(tmp / f"throughput-{workers}").to_pandas()
        assert summary.failed == 0 and len(table) == n_cases, summary
        running = summary.seconds - summary.startup_seconds
        rows.append({"label": label, "workers": workers, "seconds": summary.seconds,
                     "startup": summary.startup_seconds, "running": running,
                     "cases_per_s": n_cases / running, "case_wall_sum": float(table["wall_s"].sum()),
                     "distance_sum": float(table["stopping_distance_m"].sum())})
    one = next(r for r in rows if r["workers"] == 1)["running"]
    for r in rows:
        r["efficiency"] = one / (r["workers"] * r["running"]) if r["workers"] else None
    return rows


def memory(n_cases: int, tmp: Path) -> dict:
    grid = from_dict({"name": "memory", "scenario": "panic-dry",
                      "random": {"samples": n_cases, "seed": 7,
                                 "car.v0": {"uniform": [5.0, 10.0]},
                                 "road.theta_constant": {"uniform": [1.0, 2.0]}}})
    print(f"memory: {n_cases} cases on 2 workers", flush=True)
    summary = run_sweep(grid, tmp / "memory", workers=2, figures=False,
                        progress=lambda done, total: print(f"  {done}/{total}", flush=True) if done % 100 == 0 else None)
    df = read_table(tmp / "memory").to_pandas()
    workers = {}
    for worker, part in df.groupby("worker"):
        part = part.sort_values("index")
        rss = part["rss_mb"].to_numpy()
        n = np.arange(1, len(rss) + 1)
        later = n > max(20, len(rss) // 10)  # after the first cases (imports, FMUs opened, caches filled)
        slope = float(np.polyfit(n[later], rss[later], 1)[0]) * 100 if later.sum() > 2 else float("nan")
        workers[worker] = {"cases": len(rss), "first": float(rss[0]), "after_warmup": float(rss[later][0]),
                           "last": float(rss[-1]), "max": float(rss.max()), "slope_per_100": slope,
                           "n": n, "rss": rss}
    _plot(workers)
    return {"cases": n_cases, "failed": summary.failed, "seconds": summary.seconds, "workers": workers}


def _plot(workers: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.2))
    for i, (name, w) in enumerate(sorted(workers.items())):
        ax.plot(w["n"], w["rss"], lw=1.2, label=f"worker {i + 1}")
    ax.set_xlabel("cases run by the worker")
    ax.set_ylabel("resident memory [MiB]")
    ax.set_title("Worker memory over a sweep (each case: reset, run, metrics)")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    (DOCS / "figures").mkdir(parents=True, exist_ok=True)
    fig.savefig(DOCS / "figures" / FIGURE_NAME, dpi=110)
    plt.close(fig)


def report(rows: list[dict], mem: dict) -> str:
    lines = ["| run | cases | whole sweep [s] | cluster start-up [s] | running [s] | cases per s | parallel efficiency |",
             "|---|---|---|---|---|---|---|"]
    n = None
    for r in rows:
        n = round(r["cases_per_s"] * r["running"])
        eff = f"{r['efficiency']:.0%}" if r["efficiency"] is not None else "—"
        lines.append(f"| {r['label']} | {n} | {r['seconds']:.1f} | {r['startup']:.1f} | {r['running']:.1f} | "
                     f"{r['cases_per_s']:.2f} | {eff} |")
    dsum = {r["distance_sum"] for r in rows}
    lines += ["", "Every configuration gives the same metrics (sum of the stopping distances: "
              + ("identical, " if len(dsum) == 1 else "DIFFERENT, ") + f"{rows[0]['distance_sum']:.6f} m).", ""]
    lines += [f"Memory: {mem['cases']} cases on 2 workers in {mem['seconds']:.0f} s, {mem['failed']} failed.", "",
              "| worker | cases | RSS after its first case [MiB] | after warm-up | last | max | growth per 100 cases after warm-up [MiB] |",
              "|---|---|---|---|---|---|---|"]
    for i, (_, w) in enumerate(sorted(mem["workers"].items())):
        lines.append(f"| {i + 1} | {w['cases']} | {w['first']:.1f} | {w['after_warmup']:.1f} | {w['last']:.1f} | "
                     f"{w['max']:.1f} | {w['slope_per_100']:+.2f} |")
    lines += ["", f"![worker memory](figures/{FIGURE_NAME})"]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    global DOCS
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--throughput-cases", type=int, default=40)
    parser.add_argument("--cases", type=int, default=1000)
    parser.add_argument("--section", default="sweep-scaling")
    parser.add_argument("--docs", type=Path, default=DOCS, help="the docs folder to write into")
    args = parser.parse_args(argv)
    DOCS = args.docs
    with tempfile.TemporaryDirectory(prefix="abs_cosim_bench_sweep_") as tmp:
        rows = throughput(args.throughput_cases, Path(tmp))
        mem = memory(args.cases, Path(tmp))
    body = f"{measured()}.\n\n" + report(rows, mem)
    write_page(DOCS, args.section, body)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
