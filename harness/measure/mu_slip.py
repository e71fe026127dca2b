"""Static mu-slip curves of every tire model and their peaks (Table 4.3, Fig. 4.10, Fig. 3.4).

A tire's curve here is its steady braking adhesion mu(lambda, v) >= 0 in the
thesis's sign: the static map itself for the steady-state LuGre and Magic
Formula tires, and the steady state of the bristle dynamics for the lumped and
distributed LuGre tires. Each is its physics object's ``steady_braking_mu``
(``abs_physics.tire.Tire``): the tires the command line offers, their curves and
which curve gives lambda* all come from ``abs_physics.registry``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from abs_physics.errors import require_choice, require_range
from abs_physics.peak import peak
from abs_physics.presets import DEFAULT_LUGRE_PRESET, LUGRE_PRESETS, QUARTER_CAR_LOAD  # noqa: F401 (cli reads the first two here)
from abs_physics.registry import MODELS, by_role

#: The speeds of Table 4.3 [m/s].
TABLE_4_3_SPEEDS = (30.0, 26.0, 22.0, 18.0, 14.0, 10.0)
#: The speed of Fig. 3.3 and 3.4 [m/s].
COMPARE_SPEED = 20.0

Curve = Callable[[np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True)
class Tire:
    """A tire model as the command line knows it."""

    name: str
    model: str        # FMU model identifier
    title: str
    presets: dict     # preset name -> abs_physics.presets.Preset
    default_preset: str


#: the registered tires with a command-line name (``CURVE_NAME``), in registration order
TIRES = {
    t.name: t
    for t in (Tire(m.CURVE_NAME, m.MODEL, m.CURVE_TITLE, m.PRESET_TABLE, m.DEFAULT_PRESET)
              for m in map(MODELS.get, by_role("tire")) if m.CURVE_NAME)
}


def tire(name: str) -> Tire:
    return TIRES[require_choice("tire", name, tuple(TIRES))]


def preset_in_range(tire_name: str, preset: str) -> bool:
    """False for presets kept only to show an erratum (Table 3.1 as printed): the FMUs refuse them."""
    t = tire(tire_name)
    known = t.presets[require_choice("preset", preset, tuple(t.presets))]
    return "invalid" not in known.tags


def curve(tire_name: str, preset: str | None = None, theta: float = 1.0, *, cells: int = 200,
          load: float = QUARTER_CAR_LOAD, check: bool = True) -> Curve:
    """mu(slip, v) of a tire with a named preset at road factor theta.

    check=False evaluates a preset that violates the models' ranges (Table 3.1
    as printed, erratum 8) instead of refusing it.
    """
    t = tire(tire_name)
    preset = t.default_preset if preset is None else preset
    values = MODELS[t.model].default_values(require_choice("preset", preset, tuple(t.presets)))
    values.update(n_cells=cells, Fz=load)
    return curve_from_values(t.model, values, theta, check=check)


def curve_from_values(model: str, values: dict, theta: float = 1.0, *, check: bool = True) -> Curve:
    """mu(slip, v) >= 0 of a tire model (FMU model identifier) with these parameter values.

    values: the model's parameters (as the FMU resolves them); ``Fz`` sets the load (the
    Magic Formula's shape depends on it), default the quarter-car load.
    """
    theta = require_range("theta", theta, 0.0, None, lo_open=True)
    return _steady_curve(_tire_model(model, values, check), theta, values.get("Fz", QUARTER_CAR_LOAD))


def reference_curve(model: str, values: dict, theta: float = 1.0) -> Curve:
    """The curve whose peak is lambda* for a tire (its physics' ``reference_curve``): its own
    static map, or for the lumped and distributed LuGre tires the steady state of eq. 3.4.11
    with their parameters (the lumped model has no interior peak, erratum 13; the thesis takes
    lambda_max from this curve for it)."""
    theta = require_range("theta", theta, 0.0, None, lo_open=True)
    return _steady_curve(_tire_model(model, values).reference_curve(), theta, values.get("Fz", QUARTER_CAR_LOAD))


def _tire_model(model: str, values: dict, check: bool = True):
    cls = MODELS.get(model)
    if cls is None or cls.ROLE != "tire":
        raise ValueError(f"no mu-slip curve for model {model}")
    return cls.from_values(values, check=check)


def _steady_curve(tire_model, theta: float, load: float) -> Curve:
    return lambda slip, v: tire_model.steady_braking_mu(slip, v, theta, load)


def peak_table(tire_name: str, preset: str | None = None, theta: float = 1.0, speeds=TABLE_4_3_SPEEDS,
               slip_max: float = 1.0, **options) -> list[dict]:
    """Table 4.3's rows: for each speed v, the peak mu and the slip at the peak."""
    speeds = np.array([require_range("v", v, 0.0, None, lo_open=True) for v in speeds])
    mu_of = curve(tire_name, preset, theta, **options)
    slip, mu = peak(mu_of, speeds, slip_max)
    return [{"v": float(v), "mu_peak": float(m), "slip_peak": float(s)} for v, m, s in zip(speeds, mu, slip)]


def format_table(rows: list[dict], title: str) -> str:
    """Rows in the layout of Table 4.3 (speeds across, max mu and lambda at max down)."""
    head = "Velocity [m/s]  " + "".join(f"{r['v']:>9.4g}" for r in rows)
    mus = "Max. mu         " + "".join(f"{r['mu_peak']:>9.4f}" for r in rows)
    lams = "lambda at max   " + "".join(f"{r['slip_peak']:>9.4f}" for r in rows)
    return "\n".join((title, head, mus, lams))
