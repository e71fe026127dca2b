"""Road: the road factor theta along the path (DESIGN section 3; Canudas-de-Wit's theta).

theta = 1 is the tire's nominal road; the steady friction is about 1/theta of
nominal (eq. 3.4.1), so theta > 1 is slipperier. The named surfaces take the
ratios of the average peak coefficients Wong lists (J. Y. Wong, Theory of
Ground Vehicles, Table 1.3: dry asphalt 0.8-0.9, wet asphalt 0.5-0.7,
hard-packed snow 0.2, ice 0.1): theta = mu_dry / mu_surface with mu_dry = 0.8,
dry being the tire's nominal road. The static tires scale their whole force by
1/theta; the LuGre tires scale g, and the viscous term sigma2 v_r only if their
``theta_scales_sigma2`` is set (otherwise it is a floor: with Table 4.2 the
steady peak at 20 m/s cannot go below about 0.27, so snow and ice need it).
"""

from __future__ import annotations

from dataclasses import dataclass

from .errors import require_choice, require_range
from .model import Event, Model, unchanged
from .tables import LINEAR, PREVIOUS, evaluate, parse_table

#: surface -> (theta, the peak friction it aims at)
SURFACES = {
    "dry": (1.0, 0.8),
    "wet": (1.33, 0.6),
    "snow": (4.0, 0.2),
    "ice": (8.0, 0.1),
}


def theta_table(text: str):
    """Parse a position -> theta table "x0 theta0; x1 theta1; ..." (x in m, theta > 0)."""
    xs, thetas = parse_table("table", text)
    for theta in thetas:
        require_range("table theta", theta, 0.0, None, lo_open=True)
    return xs, thetas


def theta_at(x: float, constant: float, table=None, interpolation: int = PREVIOUS) -> float:
    """theta at position x: the table's value if there is a table, else the constant."""
    if table is None:
        return constant
    return evaluate(x, table[0], table[1], interpolation)


@dataclass(frozen=True)
class Road(Model):
    """theta(x) from the car's position: no state, one output; a table's rows are events (kinks or steps)."""

    MODEL = "Road"
    ROLE = "road"
    PRESETS = {name: {"theta_constant": theta} for name, (theta, _) in SURFACES.items()}
    DEFAULT_PRESET = "dry"
    constant: float
    table: tuple | None  # (xs, thetas) or None: theta is the constant everywhere
    interpolation: int

    @classmethod
    def from_values(cls, values):
        constant = require_range("theta_constant", values["theta_constant"], 0.0, None, lo_open=True)
        interpolation = require_choice("interpolation", values["interpolation"], (PREVIOUS, LINEAR))
        table = theta_table(values["table"]) if str(values["table"]).strip() else None
        return cls(constant, table, interpolation)

    def outputs(self, t, x, u, d=None):
        return {"theta": theta_at(u["x"], self.constant, self.table, self.interpolation)}

    def events(self):
        """theta changes its value or slope where the position passes a row: the reference restarts there."""
        if self.table is None:
            return []
        return [Event(f"x = {xb:g} m", lambda t, x, u, d, xb=xb: u["x"] - xb, 1, unchanged)
                for xb in sorted(set(self.table[0]))]


__all__ = ["SURFACES", "theta_table", "theta_at", "Road", "LINEAR", "PREVIOUS"]
