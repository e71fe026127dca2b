"""Every controller on one scenario: a metrics table and overlay plots (``abs-cosim compare``)."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from abs_physics.errors import ParameterError

from ..measure import car_metrics, metrics, plots
from .controllers import (CONTROLLERS, DEFAULT_SET, NotApplicable, controller_component, label as choice_label,
                          with_controller)
from ..system.results import plain
from ..system.roles import CORNERS, find
from ..system.scenario import Scenario, ScenarioError
from ..engines.simulation import prepare, simulate
from ..system.assembly import build_system
from ..measure.tables import text_table

#: the metrics the comparison table shows (metrics.METRICS gives headings, units and digits)
COLUMNS = metrics.select("stopping_distance_m", "stop_time_s", "peak_torque_Nm", "mean_decel_g", "mu_utilization",
                         "slip_rms_error", "locked_time_s")
#: the same for a four-wheel car (car_metrics.METRICS): the stop, and what it did to the car's course
CAR_COLUMNS = tuple(m for m in car_metrics.METRICS if m.key in (
    "stopping_distance_m", "mfdd_mps2", "yaw_rate_peak_dps", "heading_change_deg", "lateral_deviation_m",
    "steering_correction_2s_deg", "locked_time_s"))


@dataclass
class Entry:
    name: str
    label: str
    result: object
    lam_star: np.ndarray | None
    car: str
    tire: str | None
    four_wheels: bool = False  # car is a four-wheel car (the role "car"), tire then the front-left one
    corners: dict | None = None  # a four-wheel car's corner -> its tire's name
    steering: str | None = None  # the signal that steers it (car_metrics.steering_of)


@dataclass
class Comparison:
    scenario: str
    engine: str
    entries: list = field(default_factory=list)

    def rows(self) -> list[dict]:
        return [{"controller": e.name, "label": e.label, **e.result.metrics} for e in self.entries]

    @property
    def columns(self):
        return CAR_COLUMNS if self.entries and self.entries[0].four_wheels else COLUMNS

    def table(self, markdown: bool = False) -> str:
        columns = self.columns
        heads = ["controller"] + [m.heading for m in columns]
        body = [[e.label] + [format(e.result.metrics[m.key], m.table_format) if e.result.metrics.get(m.key) is not None
                             else "–" for m in columns] for e in self.entries]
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
            step: float | None = None, strategies=None, progress=None) -> Comparison:
    """Run the scenario as shipped ("scenario") and with each controller swapped in (by default
    every one that fits: valve controllers need an actuator). A four-wheel car's scenario with
    ``strategies`` (``car_controllers.STRATEGY_CHOICES``): every controller with every strategy (the shipped
    run and no ABS once each)."""
    base = prepare(scenario, step_size=step)
    choices = [check_controller(c) for c in controllers or ("scenario",) + DEFAULT_SET]
    if strategies:
        return _with_strategies(base, choices, list(strategies), engine, v0, progress)
    try:
        own = base.components[controller_component(base)]
        shipped = f"{own.fmu} {own.parameters.get('preset', '')} (scenario)".replace("  ", " ")
    except ScenarioError:  # a car scenario as shipped: the driver brakes each wheel directly
        shipped = "as shipped (no ABS)"
    out = Comparison(base.name, engine)
    variants = []
    for choice in choices:
        try:
            variants.append((choice, base if choice == "scenario" else with_controller(base, choice)))
        except NotApplicable:
            if controllers:  # asked for by name: say why not
                raise
    labelled = [(choice, shipped if choice == "scenario" else choice_label(base, choice), sc) for choice, sc in variants]
    return _run_all(out, labelled, engine, v0, progress)


def _run_all(out: Comparison, variants, engine, v0, progress) -> Comparison:
    """Each (name, label, scenario) run and entered into ``out``."""
    for i, (choice, label, sc) in enumerate(variants):
        with build_system(sc) as system:
            result = simulate(system, engine=engine, v0=v0)
            four = find(system, "car")
            if four is not None:
                corners = {c: t.name for c, t in car_metrics.tires_of(system, four).items()}
                out.entries.append(Entry(choice, label, result, None, four.name, corners.get("fl"), True, corners,
                                         car_metrics.steering_of(system, four)))
            else:
                car, tire = find(system, "vehicle"), find(system, "tire")
                out.entries.append(Entry(choice, label, result, metrics.reference_slip(result, system), car.name,
                                         tire.name if tire else None))
        if progress:
            progress(i + 1, len(variants))
    return out


def _with_strategies(base: Scenario, choices, strategies, engine, v0, progress) -> Comparison:
    """A car scenario's every controller x strategy (issue 14 item 2); the shipped run and no ABS once."""
    from .car_controllers import STRATEGY_CHOICES, with_strategy

    for strategy in strategies:
        if strategy not in STRATEGY_CHOICES:
            raise ParameterError("strategies", strategy, ", ".join(STRATEGY_CHOICES), problem="is not known")
    variants = []
    for choice in choices:
        if choice == "scenario":
            variants.append((choice, "as shipped (no ABS)", base))
        elif choice == "none":
            variants.append((choice, choice_label(base, choice), with_controller(base, choice)))
        else:
            per_wheel = with_controller(base, choice)
            variants += [(f"{choice}+{s}", f"{choice_label(base, choice)}, {s}", with_strategy(per_wheel, s))
                         for s in strategies]
    return _run_all(Comparison(base.name, "cosim" if engine is None else engine), variants, engine, v0, progress)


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
    if comparison.entries and comparison.entries[0].four_wheels:
        return car_overlay_figures(comparison, directory)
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


def car_overlay_figures(comparison: Comparison, directory: Path) -> list[Path]:
    """A four-wheel car's overlays: ``comparison.png`` (the path seen from above, yaw rate, steering wheel
    angle, speed, side slip) and ``comparison_wheels.png`` (the four wheels' braking slips)."""
    plt = plots.plt
    fig = plt.figure(figsize=(12, 9))
    grid = fig.add_gridspec(3, 2, height_ratios=(1.1, 1, 1))
    path_ax = fig.add_subplot(grid[0, :])
    axes = [fig.add_subplot(grid[i, j]) for i, j in ((1, 0), (1, 1), (2, 0), (2, 1))]
    for e in comparison.entries:
        r, t = e.result, e.result.time
        path_ax.plot(r[f"{e.car}.X"], r[f"{e.car}.Y"], label=e.label, lw=1.2)
        steering = np.degrees(r[e.steering]) if e.steering and e.steering in r else np.zeros_like(t)
        for ax, y in zip(axes, (np.degrees(r[f"{e.car}.r"]), steering, r[f"{e.car}.v"],
                                np.degrees(np.unwrap(r[f"{e.car}.beta"])))):
            ax.plot(t, y, label=e.label, lw=1.2)
    path_ax.set_xlabel("X [m]")
    path_ax.set_ylabel("Y [m] (left)")
    path_ax.set_title("path of the centre of gravity, seen from above", fontsize=9)
    for ax, ylabel in zip(axes, ("yaw rate r [deg/s]", "steering wheel δ_sw [deg]", "speed v [m/s]",
                                 "side slip β [deg]")):
        ax.set_ylabel(ylabel)
        ax.set_xlabel("time t [s]")
    for ax in (path_ax, *axes):
        ax.grid(True, alpha=0.3)
    fig.suptitle(f"{comparison.scenario}: every controller ({comparison.engine})", fontsize=10)
    plots.legend_below(fig, [path_ax, *axes])
    path = directory / "comparison.png"
    fig.savefig(path, dpi=105)
    plt.close(fig)

    fig, grid_axes = plt.subplots(2, 2, figsize=(12, 7), sharex=True, sharey=True)
    for ax, corner in zip(grid_axes.flat, CORNERS):
        for e in comparison.entries:
            tire = (e.corners or {}).get(corner)
            if tire and f"{tire}.kappa" in e.result:
                ax.plot(e.result.time, -e.result[f"{tire}.kappa"], label=e.label, lw=1.0)
        ax.set_title(f"wheel {corner}", fontsize=9)
        ax.set_ylabel("braking slip λ [1]")
        ax.set_ylim(-0.05, 1.05)
        ax.grid(True, alpha=0.3)
    for ax in grid_axes[-1]:
        ax.set_xlabel("time t [s]")
    fig.suptitle(f"{comparison.scenario}: the four wheels' slips ({comparison.engine})", fontsize=10)
    plots.legend_below(fig, grid_axes.flat)
    wheels = directory / "comparison_wheels.png"
    fig.savefig(wheels, dpi=105)
    plt.close(fig)
    return [path, wheels]
