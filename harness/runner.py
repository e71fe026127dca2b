"""Deprecated: the old entry points, each a thin wrapper of ``simulation.simulate`` until its callers move."""

from __future__ import annotations

import warnings
from pathlib import Path

from . import metrics, plots
from .master import SimulationError
from .results import Result
from .scenario import Scenario
from .simulation import ENGINES, prepare as _prepare, simulate  # noqa: F401  (ENGINES: old import path)
from .system import build_system


def _deprecated(name: str, instead: str) -> None:
    warnings.warn(f"runner.{name} is deprecated: use {instead}", DeprecationWarning, stacklevel=3)


def prepare(scenario: str | Scenario, *, step: float | None = None, stop_time: float | None = None,
            algorithm: str | None = None) -> Scenario:
    _deprecated("prepare", "simulation.prepare(scenario, step_size=...)")
    return _prepare(scenario, step_size=step, stop_time=stop_time, algorithm=algorithm)


def execute(system, engine: str = "cosim", progress=None) -> Result:
    _deprecated("execute", "simulate(system, engine=...)")
    return simulate(system, engine=engine, progress=progress)


def simulate_scenario(scenario: str | Scenario, *, engine: str = "cosim", v0: float | None = None,
                      changes: dict | None = None, progress=None) -> Result:
    _deprecated("simulate_scenario", "simulate(scenario, engine=..., v0=..., start_values=...)")
    return simulate(scenario, engine=engine, v0=v0, start_values=changes, progress=progress)


def run_scenario(scenario: str | Scenario, *, engine: str = "cosim", out: str | Path | None = None,
                 figures: bool = True, progress=None, v0: float | None = None, step=None, **settings) -> Result:
    _deprecated("run_scenario", "simulate(...) and Result.write(out)")
    with build_system(_prepare(scenario, step_size=step, **settings)) as system:
        try:
            result = simulate(system, engine=engine, v0=v0, progress=progress)
        except SimulationError as err:
            if out is not None and err.result is not None:
                err.result.write(out)
            raise
        if out is not None:
            result.files = dict(result.write(out), figures=[])
            if figures:
                result.files["figures"] = plots.stop_figures(result, system, out, metrics.reference_slip(result, system))
        return result


def set_initial_speed(system, v0: float) -> None:
    _deprecated("set_initial_speed", "simulate(system, v0=...)")
    from abs_physics.errors import require_range

    from .roles import find
    from .scenario import ScenarioError
    from .system import resolve_bindings

    require_range("v0", v0, 0.0, None, lo_open=True)
    car = find(system, "vehicle")
    if car is None or "v0" not in car.fmu.variables:
        raise ScenarioError(f"--v0: scenario {system.scenario.name} has no vehicle with a v0 parameter")
    car.parameters["v0"] = float(v0)
    resolve_bindings(system)
