"""The README's main job: every controller on the thesis's PI stop and on a wet panic stop, as a report.

    abs-cosim demo [--out results/demo]

builds every FMU into dist/ (a no-op when they are current), then writes report.md (the thesis's
numbers beside ours, and each comparison's metrics table) and the overlay figures, one folder per
scenario.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..build import builder as build
from ..analysis import compare as comparing

THESIS_PI_30 = {"stopping_distance_m": 63.0, "stop_time_s": 4.55, "peak_torque_Nm": 1975.0}
RUNS = (("thesis-pi", 30.0, "The thesis's PI stop from 30 m/s (section 4.5), with every controller"),
        ("panic-wet", None, "A panic stop on wet asphalt from 30 m/s, with every controller"))


def _same_curves(a, b) -> bool:
    """Whether two entries drew the same curves (every signal of the overlay plots, sample for sample)."""
    names = [f"{a.car}.{v}" for v in ("v", "Tb", "x")] + ([f"{a.tire}.kappa"] if a.tire else [])
    ra, rb = a.result, b.result
    return (a.car == b.car and a.tire == b.tire and np.array_equal(ra.time, rb.time)
            and all(np.array_equal(ra[n], rb[n]) for n in names))


def drop_repeats(comparison) -> list:
    """Drop the controllers whose run is the scenario's own, exactly (panic-wet's PI is the consistent
    PI): one curve would hide the other. The scenario's label names them; returns the dropped entries."""
    own = comparison.entries[0]
    repeats = [e for e in comparison.entries[1:] if _same_curves(own, e)]
    if repeats:
        comparison.entries = [e for e in comparison.entries if e not in repeats]
        own.label += " = " + " = ".join(e.label for e in repeats)
    return repeats


def run(out="results/demo", progress=None, echo=print) -> Path:
    out = Path(out)
    # every FMU, not only the ones these stops use: the README's next step simulates any of them
    build.build_all(build.DEFAULT_DEST, echo=echo)
    sections = ["# abs-cosim demo: ABS controllers compared\n",
                "Every controller of abs-cosim (and no ABS) on two stops, co-simulated from the FMUs in "
                "`dist/` at a 1 ms step. `stopping distance` and `time` run to v <= 0.5 m/s, as the thesis's "
                "loops; `mu used` is the mean |mu| over the mean peak friction; `slip RMS` is against the "
                "tire's lambda*.\n"]
    for name, v0, title in RUNS:
        if echo:
            echo(f"{name}: running {len(comparing.DEFAULT_SET) + 1} controllers ...")
        comparison = comparing.compare(name, v0=v0, progress=progress)
        repeats = drop_repeats(comparison)
        written = comparing.write(comparison, out / name)
        if echo:
            echo(comparison.table())
        sections.append(f"## {title}\n")
        if repeats:
            sections.append("The scenario's own controller is " + " and ".join(f'"{e.label}"' for e in repeats)
                            + " (every recorded signal the same, sample for sample): one row and one curve "
                            "for both.\n")
        if name == "thesis-pi":
            own = comparison.entries[0].result.metrics
            sections.append("The scenario as shipped is the thesis's code (PI as coded, Appendix C's curve, "
                            "the Ch. IV car as coded). Against section 4.5:\n\n"
                            "| | distance [m] | time [s] | peak torque [N m] |\n|---|---|---|---|\n"
                            f"| thesis | {THESIS_PI_30['stopping_distance_m']:g} | {THESIS_PI_30['stop_time_s']:g} | "
                            f"{THESIS_PI_30['peak_torque_Nm']:g} |\n"
                            f"| abs-cosim | {own['stopping_distance_m']:.2f} | {own['stop_time_s']:.3f} | "
                            f"{own['peak_torque_Nm']:.0f} |\n")
        sections.append(comparison.table(markdown=True) + "\n")
        sections += [f"![{name}]({name}/{p.name})\n" for p in written["figures"]]
    report = out / "report.md"
    report.write_text("\n".join(sections))
    return report
