#!/usr/bin/env python3
"""Memory of the FMUs over many instantiate/free and reset-and-rerun cycles (run on demand; issue 11 row 9).

In this one FMPy process, for every FMU in dist/, each binary loaded once:

* instantiate/free: fmi2Instantiate, setupExperiment, enter/exit initialisation, 3 steps of 1 ms,
  terminate, fmi2FreeInstance -- ``--cycles`` times (default 10 000) after a warm-up of ``--warmup``
  (200) cycles; RSS growth from the end of the warm-up to the end;
* reset-and-rerun: one instance, the same cycle with fmi2Reset instead of free and instantiate;
* the same instantiate/free cycles with the shim's instance pool turned off (ABS_FMU_NO_POOL=1, read at
  every fmi2FreeInstance), ``--unpooled-cycles`` (default 1000): the leak the pool removes.

The issue's target: growth <= 1 MiB for each FMU over 10 000 cycles of each kind.

FMPy's ``FMU2Slave.freeInstance()`` also unloads the binary (dlclose), which empties the pool with it:
a host that instantiates again after that makes a new pythonfmu component each time. So the cycles here
call fmi2FreeInstance and keep the binary loaded, as FMI hosts do that keep one FMU loaded.

    python benchmarks/fmu_memory.py [--cycles N] [--fmus QuarterCar,PIController]
"""

from __future__ import annotations

import argparse
import gc
import os
import sys
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from machine import measured, write_page

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
FIGURE_NAME = "bench_fmu_memory.png"
SAMPLES = 20  # RSS points per curve


def rss_kib() -> int:
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith("VmRSS"))


class Binary:
    """One FMU's binary, loaded once for all its cycles."""

    def __init__(self, path: Path):
        md = read_model_description(str(path))
        self.name = md.coSimulation.modelIdentifier
        self.slave = FMU2Slave(guid=md.guid, unzipDirectory=str(extract(str(path))),
                               modelIdentifier=self.name, instanceName=self.name)

    def run(self):
        s = self.slave
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        for k in range(3):
            s.doStep(k * 1e-3, 1e-3)
        s.terminate()

    def instantiate_free(self):
        self.slave.instantiate()
        self.run()
        self.slave.fmi2FreeInstance(self.slave.component)  # not freeInstance(): that unloads the binary

    def reset_rerun(self):
        self.slave.reset()
        self.run()


def measure(cycle, warmup: int, cycles: int) -> dict:
    for _ in range(warmup):
        cycle()
    gc.collect()
    start = rss_kib()
    curve = [(0, 0)]
    every = max(1, cycles // SAMPLES)
    for n in range(1, cycles + 1):
        cycle()
        if n % every == 0 or n == cycles:
            curve.append((n, rss_kib() - start))
    gc.collect()
    growth = rss_kib() - start
    return {"growth_kib": growth, "per_cycle_b": growth * 1024 / cycles, "curve": curve, "cycles": cycles}


def sys_path_entries(binary: Binary) -> int:
    resources = str(Path(binary.slave.unzipDirectory) / "resources")
    return sum(1 for p in sys.path if p == resources)


def process_warmup(binary: Binary, cycles: int) -> dict:
    """The process's own warm-up, before anything is measured: the allocator's arenas, FMPy's and Python's
    caches grow over the first few thousand cycles of whichever FMU comes first (2.4 MiB over about 8500
    pooled cycles, then flat; the second FMU, measured after it, grew 0.9 MiB and the third none, on
    2026-12-17, before `churn_intern_table` ran first), which would be charged to that FMU."""
    print(f"process warm-up: {cycles} instantiate/free cycles of {binary.name}", flush=True)
    return measure(binary.instantiate_free, 0, cycles)


def churn_intern_table(insertions: int = 1 << 18) -> int:
    """Make CPython's pending rehash of its interned-string table happen now; returns the RSS change [KiB].

    CPython keeps interned strings in one dict and sizes it only when a rehash finds its free slots used
    up. A host interns temporaries all the time (FMPy's ``pathlib.Path(...).as_uri()`` in every
    fmi2Instantiate interns each part of the path, which is freed right after), and every such insertion
    uses a slot. Once all FMUs' modules are imported the table holds more than a third of its size, so the
    rehash that those insertions trigger doubles it: a one-time +0.9 MiB (malloc'd by mmap, 2^16 -> 2^17
    slots) at whatever cycle it falls, charged to whichever FMU runs then -- BrakeActuator near its cycle
    6800 after BangBangABS, on 2026-12-19; with the table rehashed first BrakeActuator grew 4 KiB over the
    same 10 000 cycles. ``insertions`` temporaries, each freed at once (the same churn, all at once, with
    the number of live strings unchanged), cover any table up to 2^18 slots."""
    before = rss_kib()
    for i in range(insertions):
        sys.intern(f"abs-cosim-churn-{i}")
    gc.collect()
    return rss_kib() - before


def run(paths, warmup, cycles, unpooled_cycles, warmup_cycles=0) -> tuple[list[dict], dict | None]:
    rows = []
    binaries = [Binary(p) for p in paths]
    os.environ.pop("ABS_FMU_NO_POOL", None)
    for b in binaries:  # import every FMU's modules before the interpreter's tables are sized
        b.instantiate_free()
    interned = churn_intern_table()
    first = process_warmup(binaries[0], warmup_cycles) if warmup_cycles and binaries else None
    if first is not None:
        first["interned_kib"] = interned
    for b in binaries:
        print(f"{b.name}: {cycles} instantiate/free cycles (pool)", flush=True)
        pooled = measure(b.instantiate_free, warmup, cycles)
        entries = sys_path_entries(b)
        print(f"{b.name}: {cycles} reset-and-rerun cycles", flush=True)
        b.slave.instantiate()
        reset = measure(b.reset_rerun, warmup, cycles)
        b.slave.fmi2FreeInstance(b.slave.component)
        rows.append({"name": b.name, "pooled": pooled, "reset": reset, "sys_path": entries})
    os.environ["ABS_FMU_NO_POOL"] = "1"
    try:
        for b, row in zip(binaries, rows):
            print(f"{b.name}: {unpooled_cycles} instantiate/free cycles (no pool)", flush=True)
            before = sys_path_entries(b)
            row["unpooled"] = measure(b.instantiate_free, 20, unpooled_cycles)
            row["sys_path_unpooled"] = sys_path_entries(b) - before
    finally:
        os.environ.pop("ABS_FMU_NO_POOL", None)
    return rows, first


def _mib(kib: float) -> str:
    return f"{kib / 1024:+.2f}"


def table(rows, target_kib=1024) -> str:
    lines = ["| FMU | instantiate/free, pool: growth [MiB] | per cycle [B] | reset-and-rerun: growth [MiB] "
             "| per cycle [B] | without the pool: per cycle [B] | sys.path entries of its resources (pool / "
             "+ without, per run) | ≤ 1 MiB |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        ok = r["pooled"]["growth_kib"] <= target_kib and r["reset"]["growth_kib"] <= target_kib
        lines.append(f"| {r['name']} | {_mib(r['pooled']['growth_kib'])} | {r['pooled']['per_cycle_b']:.0f} | "
                     f"{_mib(r['reset']['growth_kib'])} | {r['reset']['per_cycle_b']:.0f} | "
                     f"{r['unpooled']['per_cycle_b']:.0f} | {r['sys_path']} / +{r['sys_path_unpooled']} | "
                     f"{'met' if ok else '**missed**'} |")
    return "\n".join(lines)


def plot(rows) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(12, 3.4), sharey=False)
    for ax, key, title in ((axes[0], "pooled", "instantiate/free, pool"), (axes[1], "reset", "reset-and-rerun"),
                           (axes[2], "unpooled", "instantiate/free, no pool")):
        for i, r in enumerate(rows):  # 14 FMUs: tab20's colours, and a dash for the second ten
            n, kib = zip(*r[key]["curve"])
            ax.plot(n, [k / 1024 for k in kib], lw=1, label=r["name"], color=plt.cm.tab20(i % 20),
                    ls="-" if i < 10 else "--")
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("cycles after the warm-up")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("RSS growth [MiB]")
    axes[2].legend(fontsize=6, ncol=2)
    fig.tight_layout()
    (DOCS / "figures").mkdir(parents=True, exist_ok=True)
    fig.savefig(DOCS / "figures" / FIGURE_NAME, dpi=110)


def main(argv=None) -> None:
    global DOCS
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=int, default=10_000)
    ap.add_argument("--unpooled-cycles", type=int, default=1000)
    ap.add_argument("--warmup", type=int, default=200, help="unmeasured cycles before each FMU's curve")
    ap.add_argument("--process-warmup", type=int, default=10_000,
                    help="unmeasured instantiate/free cycles of the first FMU before anything (the process's own)")
    ap.add_argument("--fmus", default="", help="comma-separated model identifiers (default: every FMU in dist/)")
    ap.add_argument("--dist", type=Path, default=ROOT / "dist")
    ap.add_argument("--docs", type=Path, default=DOCS)
    args = ap.parse_args(argv)
    DOCS = args.docs
    names = [n for n in args.fmus.split(",") if n]
    paths = sorted(args.dist.glob("*.fmu")) if not names else [args.dist / f"{n}.fmu" for n in names]
    rows, first = run(paths, args.warmup, args.cycles, args.unpooled_cycles, args.process_warmup)
    plot(rows)
    process = (f"First one instantiate/free of every FMU (their modules imported), then a rehash of CPython's "
               f"interned-string table forced ({_mib(first['interned_kib'])} MiB; see `churn_intern_table`: "
               f"without it the table's one-time doubling, +0.9 MiB, falls into whichever FMU is being "
               f"measured when the host's churn triggers it), then the process's own warm-up, "
               f"{first['cycles']} instantiate/free cycles of {rows[0]['name']}: "
               f"{_mib(first['growth_kib'])} MiB. Then " if first else "")
    body = (f"{measured()}.\n\n{process}{args.cycles} cycles of each kind after a warm-up of {args.warmup} "
            f"(without the pool: {args.unpooled_cycles}), every FMU in one process, one after another:\n\n"
            f"{table(rows)}\n\n![RSS against cycles](figures/{FIGURE_NAME})")
    write_page(DOCS, "fmu-memory", body)


if __name__ == "__main__":
    main()
