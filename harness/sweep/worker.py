"""One sweep case, run where a Dask worker (or the caller) is: ``run_case``.

A worker process keeps one co-simulation per system variant (the scenario, or the case's ``scenario``,
with a controller swapped in and a car's brake strategy): its FMUs are instantiated once and reset for every case (the master's ``run``),
which is what makes a sweep cheap. A case runs that system with its component parameters as start values
(``simulate(..., co_simulation=)``: bindings follow them, preset overrides are checked) and returns one
flat row -- its values, the metrics, or the error that stopped it. A case that
fails never stops the sweep; after a failure the variant's instances are remade, so that an FMU
left in an error state cannot spoil the next case.
"""

from __future__ import annotations

import os
import time
import traceback

from .grid import CONTROLLER_KEY, SCENARIO_KEY, STRATEGY_KEY, VARIANT_KEYS

#: a row's "status": the case ran (its metrics are in the row) or failed (its "error" says why)
OK, FAILED = "ok", "failed"

_MASTERS: dict = {}   # (scenario, settings, controller) -> (System, CoSimulation), per process


def _variant(scenario: str, settings: dict, controller: str | None, strategy: str | None = None):
    from ..measure import metrics
    from ..analysis.controllers import with_controller
    from ..engines.master import CoSimulation
    from ..engines.simulation import prepare
    from ..system.assembly import build_system

    key = (scenario, tuple(sorted(settings.items())), controller, strategy)
    if key not in _MASTERS:
        sc = prepare(scenario, step_size=settings.get("step"), stop_time=settings.get("stop_time"),
                     algorithm=settings.get("algorithm"))
        if controller is not None:
            sc = with_controller(sc, controller)
        if strategy is not None:
            from ..analysis.car_controllers import with_strategy

            sc = with_strategy(sc, strategy)
        system = build_system(sc)
        _MASTERS[key] = (system, CoSimulation(system, metrics.signals_needed(system)))
    return key, _MASTERS[key]


def _drop(key) -> None:
    system, master = _MASTERS.pop(key)
    master.close()
    system.close()


def _changes(system, values: dict) -> dict:
    """{component: {parameter: value}} for the case; a key the system lacks is the case's error."""
    from ..system.scenario import ScenarioError

    changes: dict = {}
    for key, value in values.items():
        if key in VARIANT_KEYS:
            continue
        comp, name = key.split(".", 1)
        if comp not in system.components:
            raise ScenarioError(f"{key}: the system has no component {comp!r}; it has "
                                + ", ".join(system.components))
        variable = system.components[comp].fmu.variables.get(name)
        if variable is None or variable.causality not in ("parameter", "input"):
            raise ScenarioError(f"{key}: {system.components[comp].model} has no parameter {name!r}")
        changes.setdefault(comp, {})[name] = value
    return changes


def run_case(case: dict, scenario: str, settings: dict) -> dict:
    """Run one case ({"index", "id", "values"}); a row for the results table, never an exception."""
    from ..engines.simulation import simulate

    t0 = time.perf_counter()
    row = {"case_id": case["id"], "index": case["index"], **case["values"], "status": OK, "error": None,
           "worker": f"{os.uname().nodename}:{os.getpid()}"}
    key = None
    try:
        values = case["values"]
        key, (system, master) = _variant(values.get(SCENARIO_KEY, scenario), settings, values.get(CONTROLLER_KEY),
                                         values.get(STRATEGY_KEY))
        # the cached master's instances reset, not remade; the system's parameters restored after
        result = simulate(system, start_values=_changes(system, case["values"]), co_simulation=master,
                          validate=False)
        row.update(result.metrics)
    except Exception as err:  # recorded, and the sweep goes on
        row.update(status=FAILED, error=_message(err))
        if key is not None and key in _MASTERS:
            _drop(key)
    row["wall_s"] = time.perf_counter() - t0
    row["rss_mb"] = _resident_mb()
    return row


def _resident_mb() -> float | None:
    """This process's resident memory after the case (flat over a sweep, or a leak shows)."""
    try:
        import psutil
    except ImportError:  # psutil comes with distributed; without it, the column stays empty
        return None
    return psutil.Process().memory_info().rss / 2**20


def _message(err: Exception) -> str:
    """A user-facing one-liner; a bug (not one of our error types) keeps its last frame."""
    from abs_physics.errors import ParameterError

    from ..fmi.fmu import FmuError
    from ..engines.master import SimulationError
    from ..system.scenario import ScenarioError

    if isinstance(err, (SimulationError, FmuError, ScenarioError, ParameterError)):
        return str(err)
    frame = traceback.extract_tb(err.__traceback__)[-1] if err.__traceback__ else None
    where = f" ({frame.filename.rsplit('/', 1)[-1]}:{frame.lineno})" if frame else ""
    return f"{type(err).__name__}: {err}{where}"
