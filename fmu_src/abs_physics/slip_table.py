"""A tire given by a table of braking slip -> friction coefficient (the Simulink example's tire).

    mu = -sign(kappa) mu_table(|kappa|) / theta,   kappa the ISO slip (braking slip lambda = -kappa)

linear between the rows, constant beyond the last. Like the Magic Formula it scales with 1/theta.
The default table is MathWorks' sldemo_absbrake curve (slip 0:0.05:1).
"""

from __future__ import annotations

from dataclasses import dataclass

from .errors import ParameterError, require_range
from .lugre import sign
from .tables import interpolate, parse_table
from .tire import Tire

SIMULINK_TABLE = ("0 0; 0.05 0.4; 0.1 0.8; 0.15 0.97; 0.2 1.0; 0.25 0.98; 0.3 0.96; 0.35 0.94; 0.4 0.92; "
                  "0.45 0.9; 0.5 0.88; 0.55 0.855; 0.6 0.83; 0.65 0.81; 0.7 0.79; 0.75 0.77; 0.8 0.75; "
                  "0.85 0.73; 0.9 0.72; 0.95 0.71; 1 0.7")


def slip_table(text: str):
    """Parse and check a slip -> mu table: slips from 0 up, mu >= 0."""
    slips, mus = parse_table("table", text)
    if slips[0] != 0.0 or any(s < 0.0 for s in slips):
        raise ParameterError("table", text, "slips starting at 0 and rising")
    for mu in mus:
        require_range("table mu", mu, 0.0, None)
    return slips, mus


def mu(kappa: float, theta: float, table) -> float:
    """Signed mu = F_x / F_z at ISO slip kappa."""
    slips, mus = table
    return -sign(-kappa) * interpolate(abs(kappa), slips, mus) / theta


def braking_mu(slip, theta, table):
    """mu(lambda) >= 0 at braking slip lambda (thesis sign), ``mu`` on an array of slips (the curve)."""
    import numpy as np  # only the curves need arrays; the FMU's single values do not import numpy

    kappa = -np.asarray(slip, dtype=float)
    slips, mus = table
    return -(-np.sign(-kappa) * np.interp(np.abs(kappa), slips, mus) / theta)


@dataclass(frozen=True)
class SlipTableTire(Tire):
    """mu of the ISO slip from a braking slip -> friction table, scaled by 1/theta; no internal state."""

    MODEL = "SlipTableTire"
    DEFAULTS = {"table": SIMULINK_TABLE}

    table: tuple  # (slips, mus) as ``slip_table`` returns them

    @classmethod
    def from_values(cls, values, *, check: bool = True):
        """The table is always checked (check is for the tires with presets printed with an erratum)."""
        R, v_eps = cls.geometry(values)
        return cls(R, v_eps, slip_table(values["table"]))

    def mu(self, x, u):
        return mu(self.kappa(u), u["theta"], self.table)

    def steady_braking_mu(self, slip_, v, theta, Fz):
        """The table at braking slip lambda, the same at every speed and load."""
        import numpy as np  # a curve: arrays of slip and speed

        return braking_mu(slip_ + 0.0 * np.asarray(v), theta, self.table)
