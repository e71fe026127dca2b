#!/usr/bin/env python3
"""Section 4.3's open-loop narrative against the model, variant by variant (docs/open-loop.md).

Runs the reference engine (the ground truth) on ``thesis-open-loop`` and on variants that
isolate one thesis choice at a time, then rewrites the table and figure of docs/open-loop.md.

    python studies/open_loop_narrative.py
"""

from __future__ import annotations

import sys
from pathlib import Path

import pages

import numpy as np

from abs_cosim.measure import metrics, plots
from abs_cosim.engines.master import CoSimulation
from abs_cosim.engines.reference import Reference
from abs_cosim.system.loading import load
from abs_cosim.system.assembly import build_system
from abs_cosim.apps.pages import write_block

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "open-loop.md"
FIG = ROOT / "docs" / "figures"

#: (label, scenario, car parameters, tire parameters, driver parameters, co-simulation step or None)
VARIANTS = [
    ("A. Ch. IV as coded (J = 13.75, Appendix C curve, timing 1)", "thesis-open-loop", {}, {}, {}, None),
    ("B. A with erratum 15's second timing", "thesis-open-loop", {}, {}, {"fig42_timing": 2}, None),
    ("C. B with Table 5.1's J = 2.905", "thesis-open-loop", {"J": 2.905}, {}, {"fig42_timing": 2}, None),
    ("D. C with the factor-2 curve (Table 4.3's)", "thesis-open-loop", {"J": 2.905},
     {"preset": "table-4.2"}, {"fig42_timing": 2}, None),
    ("F. C with mu held over 5 ms, as Appendix C's loop does (co-simulation, 5 ms step)", "thesis-open-loop",
     {"J": 2.905}, {}, {"fig42_timing": 2}, 5e-3),
    ("E. Ch. V variant (Fig. 5.1: J = 2.905, lumped LuGre, theta = 0.6)", "thesis-open-loop-ch5", {}, {}, {}, None),
]

#: what section 4.3 says, in the columns below
THESIS = ["19", "58", "0.01", "0.22", "13.5", "yes", "0.75 @ 0.2", "0.7", "42", "9", "13", "0.54"]
COLUMNS = ["v(0.55) m/s", "ω(0.55) rad/s", "λ(0.5)", "decel(0.5) g", "v(1.2) m/s", "locks at 2000 N·m",
           "peak decel g @ λ", "locked decel g", "ω(1.8) rad/s", "v(2.5) m/s", "ω(2.5) rad/s", "λ(2.5)"]


def run(name, car, tire, drv, step):
    sc = load(name)
    sc.components["car"].parameters.update(car)
    sc.components["tire"].parameters.update(tire)
    sc.components["driver"].parameters.update(drv)
    if step:
        sc.step = step
    system = build_system(sc)
    try:
        needed = metrics.signals_needed(system)
        if step:
            with CoSimulation(system, needed) as master:
                return master.run()
        return Reference(system, needed).run()
    finally:
        system.close()


def row(r) -> list[str]:
    t, v, w = r.time, r["car.v"], r["car.omega"]
    lam, dec = -r["tire.kappa"], -r["car.ax"] / 9.81
    at = lambda x, s: float(np.interp(s, t, x))
    hard = (t > 0.5) & (t < 1.3)
    locked = hard & (w == 0.0)
    peak = int(np.argmax(np.where(hard, dec, -np.inf)))
    return [f"{at(v, 0.55):.1f}", f"{at(w, 0.55):.1f}", f"{at(lam, 0.5):.3f}", f"{at(dec, 0.5):.2f}",
            f"{at(v, 1.2):.1f}", f"yes, at {t[locked][0]:.2f} s" if locked.any() else "no (ω min %.0f)" % w[hard].min(),
            f"{dec[peak]:.2f} @ {lam[peak]:.2f}", f"{dec[locked].mean():.2f}" if locked.any() else "–",
            f"{at(w, 1.8):.1f}", f"{at(v, 2.5):.2f}", f"{at(w, 2.5):.1f}", f"{at(lam, 2.5):.2f}"]


def main(argv=None) -> int:
    global DOC, FIG
    DOC, FIG = pages.target(argv, DOC, __doc__.splitlines()[0])
    header = "| | " + " | ".join(COLUMNS) + " |\n|---|" + "---|" * len(COLUMNS) + "\n"
    lines = ["| **thesis, section 4.3** | " + " | ".join(THESIS) + " |"]
    curves = {}
    for label, name, car, tire, drv, step in VARIANTS:
        r = run(name, car, tire, drv, step)
        lines.append(f"| {label} | " + " | ".join(row(r)) + " |")
        curves[label.split(".")[0]] = r
        print(label, "done", file=sys.stderr)
    table = header + "\n".join(lines) + "\n"
    write_block(DOC, "table", table)
    figure(curves, FIG / "open-loop-variants.png")
    print(table)
    return 0


def figure(curves, path):
    plt = plots.plt
    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    for key, r in curves.items():
        axes[0].plot(r.time, r["car.v"], label=key)
        axes[1].plot(r.time, r["car.omega"], label=key)
        axes[2].plot(r.time, -r["car.ax"] / 9.81, label=key)
    for ax, ylabel in zip(axes, ("v [m/s]", "ω [rad/s]", "−a_x / g")):
        ax.set_xlabel("t [s]")
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle("Fig. 4.2 torque sequence from 20 m/s: variants A-F (F co-simulated at 5 ms, the others by the reference solver)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
