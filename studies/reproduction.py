#!/usr/bin/env python3
"""The thesis's closed-loop results beside abs-cosim's, as coded and consistent (docs/reproduction.md).

    python studies/reproduction.py

Runs the thesis's PI and sliding-mode stops from 30 and 20 m/s: the ports of its Matlab programs
(studies/thesis_code.py), the as-coded scenarios (co-simulation and reference), the consistent ones, and
variants between them that change one thing at a time; rewrites the tables of docs/reproduction.md.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pages

import thesis_code

from abs_cosim import simulate
from abs_cosim.apps.pages import replace_block

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "reproduction.md"
FIG = ROOT / "docs" / "figures"

THESIS = {
    ("pi", 30.0): (63.0, 4.55, 1975.0), ("pi", 20.0): (32.0, 3.3, 1840.0),
    ("smc", 30.0): (58.0, "3.8 (the plot axis, erratum 16)", "≈ 1100"),
    ("smc", 20.0): (26.0, "2.4–2.5", "≈ 1100"),
}


def run(name, v0, engine="cosim", changes=None):
    return simulate(name, engine=engine, v0=v0, start_values=changes)


def pressure(r) -> float:
    import numpy as np

    middle = (r.time > 0.25 * r.time[-1]) & (r.time < 0.75 * r.time[-1])
    return float(np.median(r["car.Tb"][middle]) / 0.9)


def section(rows, third) -> str:
    lines = [f"| | from | distance [m] | stop time [s] | {third} |", "|---|---|---|---|---|"]
    lines += [f"| {label} | {v0:g} m/s | {d} | {t} | {x} |" for label, v0, d, t, x in rows]
    return "\n".join(lines) + "\n"


#: per controller: the thesis's section, the port of its program, the port's third column, the runs
#: (label, scenario, engine, parameter changes) and their third column
STUDIES = {
    "pi": ("thesis, section 4.5", "port of Appendix C (studies/thesis_code.py)", thesis_code.pi_stop,
           "peak_torque_Nm", "peak torque [N m]", lambda r: r.metrics["peak_torque_Nm"], (
               ("abs-cosim `thesis-pi` (as coded), co-simulation", "thesis-pi", "cosim", None),
               ("abs-cosim `thesis-pi`, reference solver", "thesis-pi", "reference", None),
               ("… with Table 4.3's curve for tire and λ* (erratum 1)", "thesis-pi", "cosim",
                {"tire": {"preset": "table-4.2"},
                 "abs": {"preset": "consistent", "slip_max": 1.0, "anti_windup": False}}),
               ("abs-cosim `thesis-pi-consistent`", "thesis-pi-consistent", "cosim", None))),
    "smc": ("thesis, section 5.5", "port of Appendix D (studies/thesis_code.py)", thesis_code.smc_stop,
            "median_pressure", "median pressure mid-stop", pressure, (
                ("abs-cosim `thesis-smc` (as coded), co-simulation", "thesis-smc", "cosim", None),
                ("abs-cosim `thesis-smc`, reference solver", "thesis-smc", "reference", None),
                ("… with eq. 5.17's surface (delta = 1, erratum 11)", "thesis-smc", "cosim", {"abs": {"delta": 1.0}}),
                ("abs-cosim `thesis-smc-consistent`", "thesis-smc-consistent", "cosim", None))),
}


def rows_for(kind: str, v0: float) -> list[tuple]:
    """The thesis's numbers, the port's and ours, for one controller and initial speed."""
    thesis, port_label, port_stop, port_key, _, third, runs = STUDIES[kind]
    port = port_stop(v0)
    rows = [(thesis, v0, *THESIS[(kind, v0)]),
            (port_label, v0, f"{port['stopping_distance_m']:.2f}", f"{port['stop_time_s']:.3f}",
             f"{port[port_key]:.0f}")]
    for label, name, engine, changes in runs:
        r = run(name, v0, engine, changes)
        m = r.metrics
        rows.append((label, v0, f"{m['stopping_distance_m']:.2f}", f"{m['stop_time_s']:.3f}", f"{third(r):.0f}"))
    return rows


def main(argv=None) -> int:
    global DOC, FIG
    DOC, FIG = pages.target(argv, DOC, __doc__.splitlines()[0])
    text = DOC.read_text()
    rows = {kind: [] for kind in STUDIES}
    for v0 in (30.0, 20.0):
        for kind in STUDIES:
            rows[kind] += rows_for(kind, v0)
        print(f"{v0:g} m/s done", file=sys.stderr)
    for kind, body in rows.items():
        body = section(body, STUDIES[kind][4])
        text = replace_block(text, kind, body, source=str(DOC))
    DOC.write_text(text)
    print(text)
    return 0

if __name__ == "__main__":
    sys.exit(main())
