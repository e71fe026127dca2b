"""Lumped LuGre tire: one bristle state z for the whole contact (eq. 3.2.1 / 5.1).

    dz/dt = v_r - theta * sigma0 * |v_r| / g(v_r) * z
    mu    = F / F_z = sigma0 * z + sigma1 * dz/dt + sigma2 * v_r

With v_r held over a step h (the zero-order hold of a co-simulation step) the z
equation is linear with constant coefficients, so it is advanced with its exact
solution: unconditionally stable, monotone (no overshoot of the steady state)
and exact for any h, although its rate reaches ~10^4 1/s.
"""

from __future__ import annotations

from dataclasses import dataclass

from . import slip
from .lugre import LuGreParams, bristle_decay_rate, relax_fraction, sign, stribeck, stribeck_array, viscous
from .lugre_steady import LuGreSteadyTire
from .presets import DEFAULT_LUGRE_PRESET, LUGRE_PRESETS, lugre_params
from .tire import Tire


def z_rate(z: float, v_r: float, theta: float, p: LuGreParams) -> float:
    """dz/dt of eq. 3.2.1 with the road factor of eq. 3.4.1 [m/s]."""
    return v_r - bristle_decay_rate(v_r, theta, p) * z


def z_step(z: float, v_r: float, h: float, theta: float, p: LuGreParams) -> float:
    """z after a step h with v_r held: the exact solution of the linear z equation.

    z(h) = z + (v_r - a z) * (1 - exp(-a h)) / a,  a = theta sigma0 |v_r| / g.
    """
    a = bristle_decay_rate(v_r, theta, p)
    return z + (v_r - a * z) * relax_fraction(a, h)


def mu(z: float, v_r: float, theta: float, p: LuGreParams) -> float:
    """Normalised force mu = F/F_z = sigma0 z + sigma1 dz/dt + sigma2 v_r (eq. 3.2.1)."""
    return p.sigma0 * z + p.sigma1 * z_rate(z, v_r, theta, p) + viscous(v_r, theta, p)


def steady_z(v_r: float, theta: float, p: LuGreParams) -> float:
    """Steady deflection z_ss = sgn(v_r) g(v_r) / (theta sigma0) (eq. 3.1.2 with theta)."""
    return sign(v_r) * stribeck(v_r, p) / (theta * p.sigma0)


def steady_mu(v_r: float, theta: float, p: LuGreParams) -> float:
    """Steady normalised force mu_ss = sgn(v_r) g(v_r)/theta + sigma2 v_r (eq. 3.1.6).

    It has no interior maximum in slip (erratum 13): |mu_ss| starts at
    mu_s/theta for vanishing v_r, falls with the Stribeck decay of g and rises
    again only through sigma2 |v_r|, so its largest value on [0, slip_max] sits
    at an end of the interval.
    """
    return sign(v_r) * stribeck(v_r, p) / theta + viscous(v_r, theta, p)


def steady_mu_array(v_r, theta, p: LuGreParams):
    """``steady_mu`` on an array of v_r: the steady curve on a grid of slips and speeds."""
    import numpy as np  # only the curves need arrays; the FMU's single values do not import numpy

    return np.sign(v_r) * stribeck_array(v_r, p) / theta + viscous(v_r, theta, p)


@dataclass(frozen=True)
class LuGreLumpedTire(Tire):
    """The lumped LuGre tire: one bristle state z, advanced exactly over each step (``z_step``)."""

    MODEL = "LuGreLumpedTire"
    CURVE_NAME = "lugre-lumped"
    CURVE_TITLE = "LuGre lumped, steady state (eq. 3.1.6)"
    PRESET_TABLE = LUGRE_PRESETS
    PRESETS = {name: p.values for name, p in LUGRE_PRESETS.items()}
    DEFAULT_PRESET = DEFAULT_LUGRE_PRESET
    DEFAULTS = {"start_in_steady_state": True}
    n = 1

    lugre: LuGreParams
    start_steady: bool

    @classmethod
    def from_values(cls, values, *, check: bool = True):
        """check=False takes the LuGre parameters as given (a preset printed with an erratum, for its curve)."""
        R, v_eps = cls.geometry(values)
        lugre = lugre_params(values)
        return cls(R, v_eps, lugre.validated() if check else lugre, bool(values["start_in_steady_state"]))

    def initial(self, u):
        """z at its steady state for the start inputs (a wheel rolling to round-off: undeflected), or 0."""
        if not self.start_steady:
            return [0.0]
        v_r = slip.start_relative_velocity(u["v"], u["omega"], self.R)
        return [steady_z(v_r, u["theta"], self.lugre)]

    def mu(self, x, u):
        return mu(x[0], self.v_r(u), u["theta"], self.lugre)

    def mean_z(self, x):
        return float(x[0])

    def partials(self, t, x, u, d=None, outputs=None):
        """The outputs' slopes in the inputs with z held (``Tire.bristle_partials``)."""
        return self.bristle_partials(x, u, outputs)

    def derivatives(self, t, x, u, d=None):
        return [z_rate(x[0], self.v_r(u), u["theta"], self.lugre)]

    def step(self, t, h, x, u, d=None):
        return [float(z_step(x[0], self.v_r(u), h, u["theta"], self.lugre))]

    def steady_braking_mu(self, slip_, v, theta, Fz):
        """eq. 3.1.6 at v_r = -lambda v: no interior peak (erratum 13), see ``reference_curve``."""
        import numpy as np  # a curve: arrays of slip and speed

        return -steady_mu_array(slip.braking_kinematics(np.asarray(slip_), v)[0], theta, self.lugre)

    def reference_curve(self):
        """The steady state of eq. 3.4.11 with this tire's parameters: the thesis takes lambda_max from it
        for the lumped model, whose own steady curve has no interior peak (erratum 13)."""
        return LuGreSteadyTire(self.R, self.v_eps, self.lugre, edges=2)
