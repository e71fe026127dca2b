#!/usr/bin/env python3
"""The four-wheel car's scenarios without ABS and with an ABS controller per wheel (docs/car.md).

    python studies/car.py [--controllers none pi smc] [--docs DIR]

Every shipped car scenario (``car-*``) is run with each controller at every wheel (four instances of the same
FMU, each fed its own wheel: ``analysis.car_controllers``); the table of the car metrics goes into
docs/car.md between its ``car-runs`` markers, and each scenario's top view without ABS and with the first
ABS controller into docs/figures.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from abs_cosim import simulate
from abs_cosim.analysis.controllers import with_controller
from abs_cosim.apps.pages import write_block
from abs_cosim.measure import car_plots
from abs_cosim.system import scenario
from abs_cosim.system.assembly import build_system
from abs_cosim.system.loading import load

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "car.md"
COLUMNS = (("stopping_distance_m", "distance [m]", ".1f"), ("stop_time_s", "time [s]", ".2f"),
           ("mfdd_mps2", "MFDD [m/s²]", ".2f"), ("yaw_rate_peak_dps", "yaw rate peak [°/s]", ".1f"),
           ("heading_change_deg", "heading change [°]", ".1f"), ("lateral_deviation_m", "deviation [m]", ".2f"),
           ("sideslip_peak_deg", "side slip peak [°]", ".1f"), ("steering_correction_2s_deg", "steering 2 s [°]", ".1f"),
           ("locked_time_s", "longest lock [s]", ".2f"))


def _cell(metrics: dict, key: str, fmt: str, stopped: bool) -> str:
    value = metrics.get(key)
    if value is None:
        return "–"
    text = format(value, fmt)
    return text if stopped or key not in ("stopping_distance_m", "stop_time_s") else f"> {text}"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--controllers", nargs="+", default=["none", "pi", "smc"])
    parser.add_argument("--docs", type=Path, default=DOC.parent, help="the docs folder to write into")
    args = parser.parse_args(argv)
    doc, fig = args.docs / DOC.name, args.docs / "figures"
    fig.mkdir(parents=True, exist_ok=True)
    names = [n for n in scenario.available() if n.startswith("car-")]
    lines = ["| scenario | ABS | " + " | ".join(h for _, h, _ in COLUMNS) + " |", "|---|---|" + "---|" * len(COLUMNS)]
    for name in names:
        for choice in args.controllers:
            sc = with_controller(load(name), choice)
            with build_system(sc) as system:
                result = simulate(system)
                m = result.metrics
                if choice in (args.controllers[0], args.controllers[1] if len(args.controllers) > 1 else None):
                    car_plots.top_view(result, system, fig / f"{name}-{choice}-top.png")
            print(f"  {name} {choice}: {m['stopping_distance_m']:.1f} m", file=sys.stderr)
            lines.append(f"| `{name}` | {choice} | "
                         + " | ".join(_cell(m, k, f, m.get("stopped", False)) for k, _, f in COLUMNS) + " |")
    write_block(doc, "car-runs", "\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
