"""What the importer runs share: the signals to record and the Result they make."""

from __future__ import annotations

import numpy as np

from ...measure import metrics
from ...system.results import Result
from ...system.roles import DEFAULT_STOP_SPEED
from ...system.assembly import System


def signals_for(system: System) -> list[str]:
    """The metrics' signals, the scenario's recorded ones and its stop signal, without repeats;
    Real variables only (what every importer can record)."""
    sc = system.scenario
    names = metrics.signals_needed(system) + list(sc.record)
    if sc.stop_when is not None:
        names.append(f"{sc.stop_when.component}.{sc.stop_when.variable}")
    real = [n for n in names if system.components[n.split(".", 1)[0]].fmu.variables[n.split(".", 1)[1]].type == "Real"]
    return list(dict.fromkeys(real))


def source_of(system: System, signal: str) -> str:
    """A connected input's value is its source output's: the signal to read for it."""
    comp, var = signal.split(".", 1)
    for c in system.connections:
        if c.dst == comp and c.input == var:
            return f"{c.src}.{c.output}"
    return signal


def make_result(system: System, engine: str, time, signals: dict, step: float, info: dict | None = None,
                error: dict | None = None) -> Result:
    """A Result cut at the first sample where the stop condition holds, with the metrics computed."""
    time = np.asarray(time, dtype=float)
    signals = {k: np.asarray(v, dtype=float) for k, v in signals.items()}
    sc = system.scenario
    stopped = False
    if sc.stop_when is not None:
        name = f"{sc.stop_when.component}.{sc.stop_when.variable}"
        hits = np.nonzero([sc.stop_when.holds(x) for x in signals[name]])[0]
        if hits.size:
            end = int(hits[0]) + 1
            time, signals, stopped = time[:end], {k: v[:end] for k, v in signals.items()}, True
    result = Result(sc.name, engine, time, signals, step, str(sc.stop_when) if sc.stop_when else None,
                    stopped, error, info=dict(info or {}))
    result.metrics = metrics.compute(result, system)
    return result


def stop_position(v, x, threshold: float | None = None) -> float:
    """The car's x where v first reaches ``threshold`` (default: our stop speed, 0.5 m/s), linear
    between the two samples around it: the stopping distance from any importer's own output (a
    car that starts at x = 0), whatever its time labels. ValueError if v never gets there."""
    v, x = np.asarray(v, dtype=float), np.asarray(x, dtype=float)
    threshold = DEFAULT_STOP_SPEED if threshold is None else threshold
    hits = np.nonzero(v <= threshold)[0]
    if not hits.size:
        raise ValueError(f"v never reaches {threshold:g} m/s (last v = {v[-1]:.4g} m/s): the run ended too early")
    i = int(hits[0])
    if i == 0:
        return float(x[0])
    frac = (v[i - 1] - threshold) / (v[i - 1] - v[i])
    return float(x[i - 1] + frac * (x[i] - x[i - 1]))
