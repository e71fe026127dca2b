"""What every LuGre tire model shares: its parameters and the Stribeck curve g(v_r).

Notation follows the thesis (Ch. III): v_r = R*omega - v is the relative
(slip) velocity of the contact, negative under braking; z is the bristle
deflection in metres; theta is the road factor of eq. 3.4.1, which *divides*
g (erratum 9: the text says g~ = theta*g, the equations and both Matlab
listings divide), so theta > 1 is a slipperier road and theta = 0.6 raises
friction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from .errors import ParameterError, require_range


@dataclass(frozen=True)
class LuGreParams:
    """Normalised LuGre parameters of eq. 3.2.1 (Table 4.2 names and units).

    sigma0 : rubber longitudinal stiffness per unit normal force [1/m]
    sigma1 : rubber longitudinal damping [s/m]
    sigma2 : viscous relative damping [s/m]
    mu_c   : Coulomb friction level [1]
    mu_s   : static friction level [1], mu_c <= mu_s
    v_s    : Stribeck relative velocity [m/s]
    L      : contact patch length [m] (distributed and steady-state models)
    stribeck_exponent : Stribeck exponent alpha [1] (the thesis uses 1/2, eq. 3.2.1)
    theta_scales_sigma2 : divide the viscous term by theta too. Eq. 3.4.1 scales only g, so
             sigma2 |v_r| is a friction floor no road can lower (0.22 at 20 m/s locked with
             Table 4.2): false is the thesis; true lets theta reach snow and ice.
    """

    sigma0: float
    sigma1: float
    sigma2: float
    mu_c: float
    mu_s: float
    v_s: float
    L: float
    stribeck_exponent: float = 0.5
    theta_scales_sigma2: bool = False

    def validated(self) -> "LuGreParams":
        """Return self if every parameter is inside its range, else raise ParameterError."""
        require_range("sigma0", self.sigma0, 0.0, None, lo_open=True)
        require_range("sigma1", self.sigma1, 0.0, None)
        require_range("sigma2", self.sigma2, 0.0, None)
        require_range("mu_c", self.mu_c, 0.0, None, lo_open=True)
        require_range("mu_s", self.mu_s, 0.0, None, lo_open=True)
        if self.mu_c > self.mu_s:
            raise ParameterError(
                "mu_c", self.mu_c, f"(0, mu_s] = (0, {self.mu_s:g}]",
                "Coulomb level above static level, cf. thesis erratum 8",
            )
        require_range("v_s", self.v_s, 0.0, None, lo_open=True)
        require_range("L", self.L, 0.0, None, lo_open=True)
        require_range("stribeck_exponent", self.stribeck_exponent, 0.0, 2.0, lo_open=True)
        return self

    def as_dict(self) -> dict[str, float]:
        return {f.name: getattr(self, f.name) for f in fields(self)}


def sign(x: float) -> float:
    """sgn(x): 1.0, -1.0 or 0.0 (numpy's ``sign`` on one number, without numpy)."""
    return 1.0 if x > 0.0 else -1.0 if x < 0.0 else 0.0


def stribeck(v_r: float, p: LuGreParams) -> float:
    """g(v_r) = mu_c + (mu_s - mu_c) * exp(-|v_r / v_s|^alpha)   (eq. 3.2.1), at one v_r."""
    return p.mu_c + (p.mu_s - p.mu_c) * math.exp(-abs(v_r / p.v_s) ** p.stribeck_exponent)


def stribeck_array(v_r, p: LuGreParams):
    """``stribeck`` on an array of v_r (the steady curves, evaluated on grids of slip and speed)."""
    import numpy as np  # only the curves need arrays; the FMUs' single values do not import numpy

    return p.mu_c + (p.mu_s - p.mu_c) * np.exp(-np.abs(np.asarray(v_r) / p.v_s) ** p.stribeck_exponent)


def viscous(v_r, theta, p: LuGreParams):
    """The viscous term sigma2 v_r of eq. 3.2.1 (divided by theta if the model asks for it); v_r a
    number or an array."""
    return (p.sigma2 / theta if p.theta_scales_sigma2 else p.sigma2) * v_r


def bristle_decay_rate(v_r: float, theta: float, p: LuGreParams) -> float:
    """a = theta * sigma0 * |v_r| / g(v_r) [1/s]: the rate at which z relaxes (eq. 3.4.1).

    It reaches ~10^4 1/s at |v_r| = 30 m/s with the Table 4.2 tire, which is
    why every z update below is an exact exponential rather than an explicit
    integration step.
    """
    return theta * p.sigma0 * abs(v_r) / stribeck(v_r, p)


def mu_of_mean(zbar: float, v_r, theta, p: LuGreParams) -> float:
    """Normalised force F/F_z of a patch of bristles whose load-weighted mean deflection is zbar (eq. 3.2.2-3.2.4
    summed over the patch): each bristle's sigma0 dz_j + sigma1 (v_r - a dz_j) is linear in dz_j, so

        F/F_z = (sigma0 - sigma1 a) zbar + sigma1 v_r + sigma2 v_r

    The distributed tire's force (``lugre_distributed``) and the LuGre observer's (``lugre_observer``)."""
    a = float(bristle_decay_rate(v_r, theta, p))
    return (p.sigma0 - p.sigma1 * a) * zbar + p.sigma1 * v_r + viscous(v_r, theta, p)


def relax_fraction(rate: float, h: float) -> float:
    """(1 - exp(-rate*h)) / rate, the exact weight of a held input over a step h.

    Equals h at rate = 0 and tends to 1/rate for rate*h >> 1, without
    cancellation at either end.
    """
    x = rate * h
    if x < 1e-12:
        return h * (1.0 - 0.5 * x)
    return -math.expm1(-x) / rate


# ------------------------------------------------ partial derivatives (fmi2GetDirectionalDerivative)

def decay_rate_slope(v_r: float, theta: float, p: LuGreParams) -> float:
    """d a / d v_r of a = theta sigma0 |v_r| / g(v_r) (eq. 3.4.1 with eq. 3.2.1's g), in the form

        da/dv_r = theta sigma0 sgn(v_r) (1/g + (mu_s - mu_c) alpha s^alpha e^(-s^alpha) / g^2),  s = |v_r|/v_s

    (|v_r| g'(v_r) is finite at v_r = 0 for every alpha > 0, g' alone is not for alpha < 1). At v_r = 0,
    where |v_r| has a kink, it is 0: the mean of the one-sided slopes, what a central difference sees."""
    if v_r == 0.0:
        return 0.0
    s_alpha = (abs(v_r) / p.v_s) ** p.stribeck_exponent
    decay = math.exp(-s_alpha)
    g = p.mu_c + (p.mu_s - p.mu_c) * decay
    sign = 1.0 if v_r > 0.0 else -1.0
    return theta * p.sigma0 * sign * (1.0 / g + (p.mu_s - p.mu_c) * p.stribeck_exponent * s_alpha * decay / (g * g))


def bristle_mu_slopes(z: float, v_r: float, theta: float, p: LuGreParams) -> tuple[float, float]:
    """(d mu / d v_r, d mu / d theta) of mu = sigma0 z + sigma1 (v_r - a z) + sigma2' v_r with the
    deflection z held (eq. 3.2.1 / 3.4.1; z is the lumped state or the distributed field's mean, whose mu
    has this same form), a = theta sigma0 |v_r| / g and sigma2' = sigma2 (/ theta if theta_scales_sigma2)."""
    a = theta * p.sigma0 * abs(v_r) / (p.mu_c + (p.mu_s - p.mu_c) * math.exp(-(abs(v_r) / p.v_s) ** p.stribeck_exponent))
    sigma2 = p.sigma2 / theta if p.theta_scales_sigma2 else p.sigma2
    d_vr = p.sigma1 * (1.0 - z * decay_rate_slope(v_r, theta, p)) + sigma2
    d_theta = -p.sigma1 * z * a / theta - (sigma2 * v_r / theta if p.theta_scales_sigma2 else 0.0)
    return d_vr, d_theta
