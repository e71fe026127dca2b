"""Every controller on one scenario: a metrics table and overlay plots (``abs-cosim compare``)."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from abs_physics.errors import ParameterError

from ..measure import metrics, plots
from .controllers import (CONTROLLERS, DEFAULT_SET, NotApplicable, controller_component, label as choice_label,
                          with_controller)
from ..system.results import plain
from ..system.roles import find
from ..system.scenario import Scenario
from ..engines.simulation import prepare, simulate
from ..system.assembly import build_system
from ..measure.tables import text_table

#: the metrics the comparison table shows (metrics.METRICS gives headings, units and digits)
COLUMNS = metrics.select("stopping_distance_m", "stop_time_s", "peak_torque_Nm", "mean_decel_g", "mu_utilization",
                         "slip_rms_error", "locked_time_s")


@dataclass
class Entry:
    name: str
    label: str
    result: object
    lam_star: np.ndarray | None
    car: str
    tire: str | None


@dataclass
class Comparison:
    scenario: str
    engine: str
    entries: list = field(default_factory=list)

    def rows(self) -> list[dict]:
        return [{"controller": e.name, "label": e.label, **e.result.metrics} for e in self.entries]

    def table(self, markdown: bool = False) -> str:
        heads = ["controller"] + [m.heading for m in COLUMNS]
        body = [[e.label] + [format(e.result.metrics[m.key], m.table_format) if e.result.metrics.get(m.key) is not None
                             else "–" for m in COLUMNS] for e in self.entries]
        if markdown:
            lines = ["| " + " | ".join(heads) + " |", "|" + "---|" * len(heads)]
            return "\n".join(lines + ["| " + " | ".join(r) + " |" for r in body])
        return text_table(heads, body)  # fits 80 columns


def check_controller(name: str) -> str:
    """``name`` if it is "scenario" (the controller as shipped) or one of CONTROLLERS."""
    if name != "scenario" and name not in CONTROLLERS:
        raise ParameterError("controllers", name, "scenario, " + ", ".join(CONTROLLERS), problem="is not known")
    return name


def compare(scenario: str | Scenario, controllers=None, *, engine: str = "cosim", v0: float | None = None,
            step: float | None = None, progress=None) -> Comparison:
    """Run the scenario as shipped ("scenario") and with each controller swapped in (by default
    every one that fits: valve controllers need an actuator)."""
    base = prepare(scenario, step_size=step)
    choices = [check_controller(c) for c in controllers or ("scenario",) + DEFAULT_SET]
    own = base.components[controller_component(base)]
    out = Comparison(base.name, engine)
    variants = []
    for choice in choices:
        try:
            variants.append((choice, base if choice == "scenario" else with_controller(base, choice)))
        except NotApplicable:
            if controllers:  # asked for by name: say why not
                raise
    choices = [choice for choice, _ in variants]
    for i, (choice, sc) in enumerate(variants):
        label = (f"{own.fmu} {own.parameters.get('preset', '')} (scenario)".replace("  ", " ")
                 if choice == "scenario" else choice_label(base, choice))
        with build_system(sc) as system:
            result = simulate(system, engine=engine, v0=v0)
            car, tire = find(system, "vehicle"), find(system, "tire")
            out.entries.append(Entry(choice, label, result, metrics.reference_slip(result, system), car.name,
                                     tire.name if tire else None))
        if progress:
            progress(i + 1, len(choices))
    return out


def write(comparison: Comparison, directory) -> dict:
    """comparison.md, comparison.json and the overlay plots into ``directory``."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    figures = overlay_figures(comparison, directory)
    md = directory / "comparison.md"
    md.write_text(f"# {comparison.scenario}: controllers compared ({comparison.engine})\n\n"
                  + comparison.table(markdown=True) + "\n\n"
                  + "\n".join(f"![{p.stem}]({p.name})" for p in figures) + "\n")
    js = directory / "comparison.json"
    js.write_text(json.dumps(plain({"scenario": comparison.scenario, "engine": comparison.engine,
                                     "controllers": comparison.rows()}), indent=2) + "\n")
    return {"markdown": md, "json": js, "figures": figures}


def overlay_figures(comparison: Comparison, directory: Path) -> list[Path]:
    plt = plots.plt
    panels = [("speed", "vehicle speed v [m/s]"), ("slip", "braking slip λ [1]"),
              ("torque", "brake torque at the wheel [N·m]"), ("distance", "distance x [m]")]
    fig, axes = plt.subplots(2, 2, figsize=(12, 7.5))
    for ax, (key, ylabel) in zip(axes.flat, panels):
        for e in comparison.entries:
            r, t = e.result, e.result.time
            if key == "speed":
                y = r[f"{e.car}.v"]
            elif key == "slip":
                y = -r[f"{e.tire}.kappa"] if e.tire else np.zeros_like(t)
            elif key == "torque":
                y = r[f"{e.car}.Tb"]
            else:
                y = r[f"{e.car}.x"]
            ax.plot(t, y, label=e.label, lw=1.2)
        if key == "slip" and comparison.entries and comparison.entries[0].lam_star is not None:
            first = comparison.entries[0]
            ax.plot(first.result.time, first.lam_star, "k--", lw=1, label="λ* of the tire")
            ax.set_ylim(0, 1.05)
        ax.set_ylabel(ylabel)
        ax.set_xlabel("time t [s]")
        ax.grid(True, alpha=0.3)
    fig.suptitle(f"{comparison.scenario}: every controller ({comparison.engine})", fontsize=10)
    plots.legend_below(fig, axes.flat)  # under the panels: a legend inside one covered the slip curves
    path = directory / "comparison.png"
    fig.savefig(path, dpi=105)
    plt.close(fig)
    return [path]
