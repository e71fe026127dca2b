"""Run a sweep grid on Dask: cases streamed to a Parquet table, resumable, with summary plots.

    from abs_cosim.sweep.run import run_sweep
    from abs_cosim.sweep.grid import load
    summary = run_sweep(load("theta-controllers"), "results/sweeps/theta-controllers", workers=2)

By default a ``LocalCluster`` of *process* workers (one thread each: pythonfmu FMUs share one
interpreter per process, so threads would serialise on it) runs the cases; ``scheduler`` joins
an existing cluster instead (its workers need abs-cosim installed and the FMUs' environment).
``workers=0`` runs the cases here, one by one, without Dask.

The results table ``OUT/cases.parquet/`` is a Parquet dataset: one file per batch of finished
cases, each complete when written, so an interrupted sweep loses at most the batch in flight.
A rerun reads the table and runs only the cases whose ids it lacks (failed cases included: they
are results too; delete their rows, or the table, to rerun them).
"""

from __future__ import annotations

import json
import logging
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..measure import car_metrics, metrics
from .grid import CONTROLLER_KEY, Grid
from .worker import FAILED, OK

#: the table's metric columns: every number metrics.compute gives (metrics.METRICS), then a four-wheel car's
#: (car_metrics.METRICS; empty for a quarter car's cases)
METRICS = tuple(dict.fromkeys([m.key for m in metrics.METRICS] + [m.key for m in car_metrics.METRICS]))
TABLE = "cases.parquet"


@dataclass
class SweepSummary:
    out: Path
    total: int
    skipped: int        # already in the table
    ran: int
    failed: int         # of those run now
    seconds: float
    figures: list
    startup_seconds: float = 0.0  # of those, starting (or joining) the cluster

    def as_dict(self) -> dict:
        return {"out": str(self.out), "total": self.total, "skipped": self.skipped, "ran": self.ran,
                "failed": self.failed, "seconds": self.seconds, "startup_seconds": self.startup_seconds,
                "figures": [str(f) for f in self.figures],
                "table": str(self.out / TABLE)}


def schema(grid: Grid):
    """The table's columns: one per swept key (typed by its values), the metrics, and bookkeeping."""
    import pyarrow as pa

    values: dict[str, list] = {k: [] for k in grid.keys}
    for keys, rows in grid.axes:
        for row in rows:
            for k, v in zip(keys, row):
                values[k].append(v)
    for k, (kind, args) in grid.random.items():
        values[k] += list(args) if kind == "choice" else [0.0]
    fields = [pa.field("case_id", pa.string()), pa.field("index", pa.int64())]
    for k, vs in values.items():
        if all(isinstance(v, bool) for v in vs):
            kind = pa.bool_()
        elif all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vs):
            kind = pa.float64()
        else:
            kind = pa.string()
        fields.append(pa.field(k, kind))
    fields += [pa.field("status", pa.string()), pa.field("error", pa.string()), pa.field("stopped", pa.bool_())]
    fields += [pa.field(m, pa.float64()) for m in METRICS]
    fields += [pa.field("wall_s", pa.float64()), pa.field("worker", pa.string()), pa.field("rss_mb", pa.float64())]
    return pa.schema(fields)


def read_table(out: Path):
    """The results so far (a pyarrow Table), or None if there are none."""
    import pyarrow.parquet as pq

    folder = Path(out) / TABLE
    parts = sorted(folder.glob("part-*.parquet")) if folder.is_dir() else []
    if not parts:
        return None
    import pyarrow as pa

    return pa.concat_tables([pq.read_table(p) for p in parts], promote_options="permissive")


class _Writer:
    """Appends finished cases to the dataset in batches (each part file complete when written)."""

    def __init__(self, out: Path, schema, every: int, seconds: float = 3.0):
        self.folder = Path(out) / TABLE
        self.folder.mkdir(parents=True, exist_ok=True)
        self.schema, self.every, self.seconds = schema, every, seconds
        self.rows: list[dict] = []
        self.last = time.monotonic()
        existing = sorted(self.folder.glob("part-*.parquet"))
        self.next = int(existing[-1].stem.split("-")[1]) + 1 if existing else 0

    def add(self, row: dict) -> None:
        self.rows.append(row)
        if len(self.rows) >= self.every or time.monotonic() - self.last > self.seconds:
            self.flush()

    def flush(self) -> None:
        import pyarrow as pa
        import pyarrow.parquet as pq

        if not self.rows:
            return
        columns = {f.name: [_cell(r.get(f.name), f.type) for r in self.rows] for f in self.schema}
        table = pa.table(columns, schema=self.schema)
        part = self.folder / f"part-{self.next:05d}.parquet"
        partial = part.with_suffix(".tmp")
        pq.write_table(table, partial)
        partial.replace(part)  # atomic: a reader (or a resumed sweep) never sees half a part
        self.next += 1
        self.rows = []
        self.last = time.monotonic()


def _cell(value, kind):
    import pyarrow as pa

    if value is None:
        return None
    if kind == pa.float64():
        return float(value) if isinstance(value, (int, float, np.floating)) else None
    if kind == pa.bool_():
        return bool(value)
    if kind == pa.string():
        return str(value)
    return value


def _client(workers: int, scheduler: str | None):
    import dask
    from distributed import Client, LocalCluster

    if scheduler:
        return Client(scheduler), None
    # No statistical profiler on the workers: it samples the running task's stack every 10 ms and keeps
    # a profile per second for the last 1000 s, which over a sweep of long-running cases grew each
    # worker by ~90 KiB a case (docs/benchmarks.md) and costs CPU. And the workers' logs of task
    # transitions are kept short (1000 entries each by default). The Nanny passes this config on.
    with dask.config.set({"distributed.worker.profile.enabled": False, "distributed.admin.low-level-log-length": 100}):
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                               silence_logs=logging.ERROR)
    return Client(cluster), cluster


def run_sweep(grid: Grid, out: Path, workers: int = 2, scheduler: str | None = None, progress=None,
              figures: bool = True) -> SweepSummary:
    """Run the grid's cases that ``out``'s table lacks; see the module docstring."""
    from ..build.builder import DEFAULT_DEST, build_all
    from .worker import run_case

    out = Path(out)
    t0 = time.perf_counter()
    cases = grid.cases()
    done = read_table(out)
    done_ids = set(done.column("case_id").to_pylist()) if done is not None else set()
    todo = [c for c in cases if c.id not in done_ids]
    skipped = len(cases) - len(todo)
    out.mkdir(parents=True, exist_ok=True)
    (out / "grid.json").write_text(json.dumps({"name": grid.name, "scenario": grid.scenario,
                                               "settings": grid.settings, "keys": grid.keys,
                                               "cases": len(cases), "source": grid.source}, indent=2))
    writer = _Writer(out, schema(grid), every=max(1, min(50, len(todo) // 20)))
    failed, startup = 0, 0.0
    if todo:
        build_all(DEFAULT_DEST, echo=None)  # once, here: workers then find every FMU up to date
        payload = [{"index": c.index, "id": c.id, "values": c.values} for c in todo]
        try:
            if workers == 0 and not scheduler:
                for i, case in enumerate(payload, 1):
                    row = run_case(case, grid.scenario, grid.settings)
                    failed += row["status"] != OK
                    writer.add(row)
                    if progress:
                        progress(i, len(payload))
            else:
                failed, startup = _run_on_dask(payload, grid, workers, scheduler, writer, progress)
        finally:
            writer.flush()  # an interrupted sweep keeps every finished case
    figs = summary_figures(out, grid) if figures else []
    return SweepSummary(out, len(cases), skipped, len(todo), failed, time.perf_counter() - t0, figs, startup)


def _run_on_dask(payload, grid, workers, scheduler, writer, progress) -> tuple[int, float]:
    from distributed import as_completed

    from .worker import run_case

    started = time.perf_counter()
    client, cluster = _client(workers, scheduler)
    startup = time.perf_counter() - started
    failed = 0
    pending = {}
    try:
        for case in payload:
            future = client.submit(run_case, case, grid.scenario, grid.settings, key=f"case-{case['id']}", pure=False)
            pending[future.key] = future
        done = as_completed(list(pending.values()))
        for i, future in enumerate(done, 1):
            row = future.result()
            # let go of it at once: a held future keeps its result, and its task's record, on the worker
            pending.pop(future.key).release()
            failed += row["status"] != OK
            writer.add(row)
            if progress:
                progress(i, len(payload))
    finally:
        for f in pending.values():
            f.cancel()
        client.close()
        if cluster is not None:
            cluster.close()
    return failed, startup


# ----------------------------------------------------------------------------- summary
def _frame(out: Path):
    table = read_table(out)
    return table.to_pandas() if table is not None else None


def summary_figures(out: Path, grid: Grid) -> list[Path]:
    """Stopping distance against each numeric key (one line per controller, or per text key),
    and a heat map over the first two numeric keys; means over the other keys, ok cases only."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    df = _frame(out)
    if df is None:
        return []
    df = df[df["status"] == OK]
    if df.empty:
        return []
    numeric = [k for k in grid.keys if k in df and df[k].dtype.kind == "f" and df[k].nunique() > 1]
    text = [k for k in grid.keys if k in df and df[k].dtype.kind in "Ob" and df[k].nunique() > 1]
    group = CONTROLLER_KEY if CONTROLLER_KEY in text else (text[0] if text else None)
    figs = []
    for key in numeric[:3]:
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        groups = df.groupby(group) if group else [("all cases", df)]
        for label, part in groups:
            if grid.random:  # Monte Carlo: the samples as points
                ax.plot(part[key], part["stopping_distance_m"], "o", ms=3, label=str(label))
            else:
                mean = part.groupby(key)["stopping_distance_m"].mean()
                ax.plot(mean.index, mean.values, "o-", label=str(label))
        ax.set_xlabel(key)
        ax.set_ylabel("stopping distance [m]")
        ax.set_title(f"{grid.name}: stopping distance against {key}", fontsize=10)
        ax.grid(alpha=0.3)
        if group:
            ax.legend(fontsize=8, title=group)
        fig.tight_layout()
        path = Path(out) / f"distance_vs_{key.replace('.', '_')}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        figs.append(path)
    if len(numeric) >= 2 and not grid.random:
        x, y = numeric[0], numeric[1]
        pivot = df.pivot_table(index=y, columns=x, values="stopping_distance_m", aggfunc="mean")
        fig, ax = plt.subplots(figsize=(6.4, 4.8))
        image = ax.imshow(pivot.values, origin="lower", aspect="auto", cmap="viridis")
        ax.set_xticks(range(len(pivot.columns)), [f"{v:g}" for v in pivot.columns])
        ax.set_yticks(range(len(pivot.index)), [f"{v:g}" for v in pivot.index])
        for (i, j), value in np.ndenumerate(pivot.values):
            if np.isfinite(value):
                ax.text(j, i, f"{value:.1f}", ha="center", va="center", fontsize=7, color="w")
        ax.set_xlabel(x)
        ax.set_ylabel(y)
        fig.colorbar(image, ax=ax, label="stopping distance [m]" + (" (mean)" if len(grid.keys) > 2 else ""))
        ax.set_title(f"{grid.name}: stopping distance over {x} and {y}", fontsize=10)
        fig.tight_layout()
        path = Path(out) / f"heatmap_{x.replace('.', '_')}_{y.replace('.', '_')}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        figs.append(path)
    return figs


def table_text(out: Path, limit: int = 40) -> str:
    """The table as aligned text (first ``limit`` cases by index), failures with their reason."""
    df = _frame(out)
    if df is None:
        return "(no cases)"
    df = df.sort_values("index")
    keys = [c for c in df.columns if c not in ("case_id", "index", "status", "error", "worker", "wall_s", "rss_mb")
            and c not in METRICS + metrics.FLAGS]
    distance = metrics.BY_KEY["stopping_distance_m"]
    lines = ["  ".join([f"{'#':>4}"] + [f"{k:>20}" for k in keys] + [f"{distance.heading:>12}", "status"])]
    for _, r in df.head(limit).iterrows():
        cells = [f"{int(r['index']):>4}"] + [f"{_fmt(r[k]):>20}" for k in keys]
        dist = r["stopping_distance_m"]
        cells += [f"{format(dist, distance.format):>12}" if r["status"] == OK and dist == dist else f"{'-':>12}",
                  r["status"] if r["status"] == OK else f"{FAILED}: {r['error']}"]
        lines.append("  ".join(cells))
    if len(df) > limit:
        lines.append(f"... {len(df) - limit} more in {Path(out) / TABLE}")
    return "\n".join(lines)


def _fmt(v) -> str:
    return f"{v:g}" if isinstance(v, float) else str(v)
