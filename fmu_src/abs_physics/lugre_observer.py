"""The LuGre observer: theta adapted so that the lumped LuGre dynamics, run beside the wheel, give its force.

Canudas-de-Wit, Tsiotras, Velenis, Basset and Gissinger ("Dynamic friction models for road/tire
longitudinal interaction", Vehicle System Dynamics 39(3), 2003) estimate theta with an observer of the
average lumped LuGre model,

    dz/dt = v_r - (a + kappa R|omega|) z,   a = theta sigma0 |v_r| / g(v_r)
    mu    = -(sigma0 z + sigma1 (v_r - a z) + sigma2 v_r)   (braking > 0; sigma2 / theta if it scales)

z is the patch's mean bristle deflection. Each bristle obeys eq. 3.2.1, d(dz)/dt = v_r - a dz, on its way
through the patch, so the patch's mean force is exactly sigma0 z + sigma1 (v_r - a z) + sigma2 v_r (the
damping acts on each bristle's own rate: in steady rolling it is not zero, and with the thesis's
sigma1 = 0.7 s/m it is a third of the force at small slip). What the lumped model approximates is only
the bristles entering and leaving the patch, the kappa R|omega| z term. As Canudas-de-Wit et al. do, kappa
is the value at which the lumped steady state is the distributed one: the mean of the steady profile
(v_r / a)(1 - exp(-a zeta / R|omega|)) over a patch of length L / e (e patch edges, ``lugre_steady``) is
(v_r / a)(1 - phi(x)), x = a L / (e R|omega|), and the lumped steady z is v_r / (a + kappa R|omega|), so

    kappa R|omega| = a phi(x) / (1 - phi(x))          (2 e / L at small slip, e / L when sliding)

and the observer's steady curve is eq. 3.4.11 itself: in steady braking it fits theta exactly as the
slip-curve estimator does, and it differs in the transients, where it follows the bristles' dynamics.

The observer runs that z with the measured v_r and rim speed, exactly over each sample interval (the z
equation is linear with the inputs held: ``z_interval``), and predicts the interval's mean force (the
patch's, ``lugre.mu_of_mean``, at the interval's mean z);
``friction_estimator`` adapts q = 1/theta from the prediction error. Canudas-de-Wit et al. adapt theta with
a Lyapunov gradient law; recursive least squares with forgetting is the same prediction error driven with
a gain that normalises itself, so one forgetting time serves dry asphalt and ice. The observer's state is
(z, dz/dq), the second its sensitivity to q, carried so that the adaptation sees what q did to z.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .friction_estimator import LuGreEstimator
from .lugre import bristle_decay_rate, mu_of_mean
from .lugre_steady import phi


def transport_rate(a: float, rim_speed: float, L: float, edges: int) -> float:
    """kappa R|omega| [1/s]: the rate at which bristles entering and leaving the patch relax its mean deflection,
    at which the lumped steady state is the distributed one (module docstring); a locked wheel: 0."""
    if rim_speed <= 0.0:
        return 0.0
    x = a * L / (edges * rim_speed)
    if x < 1e-6:
        return 2.0 * edges * rim_speed / L * (1.0 + x / 6.0)  # a phi / (1 - phi) at small x, without 0/0
    ph = phi(x)
    return a * ph / (1.0 - ph)


def z_interval(z0: float, v_r: float, b: float, h: float) -> tuple[float, float]:
    """(z at the end, z's mean) over an interval h with v_r and the rate b held: dz/dt = v_r - b z."""
    x = b * h
    if x < 1e-9:
        return z0 + v_r * h, z0 + 0.5 * v_r * h
    z_inf = v_r / b
    decay = math.exp(-x)
    return z_inf + (z0 - z_inf) * decay, z_inf + (z0 - z_inf) * (-math.expm1(-x)) / x


@dataclass(frozen=True)
class LuGreObserverEstimator(LuGreEstimator):
    """theta from the lumped LuGre model run as an observer: its extra state is (z, dz/dq)."""

    MODEL = "LuGreObserverEstimator"
    STATEFUL = True

    def rates(self, v_r: float, rim_speed: float, theta: float) -> tuple[float, float]:
        """(a, b): the bristles' own decay rate and the mean deflection's, a + kappa R|omega|."""
        a = bristle_decay_rate(v_r, theta, self.lugre)
        return a, a + transport_rate(a, rim_speed, self.lugre.L, self.edges)

    def predict(self, extra, v_r, rim_speed, q):
        theta = 1.0 / q
        _, b = self.rates(v_r, rim_speed, theta)
        if extra is None:  # z starts where the wheel is, at the first interval's steady state
            z0, dz_dq = (v_r / b if b > 0.0 else 0.0), 0.0
        else:
            z0, dz_dq = extra
        z1, z_mean = z_interval(z0, v_r, b, self.params.Ts)
        return -mu_of_mean(z_mean, v_r, theta, self.lugre), (z1, dz_dq)

    def perturbed(self, extra, dq):
        if extra is None:
            return None
        z, dz_dq = extra
        return (z + dz_dq * dq, dz_dq)

    def with_sensitivity(self, after, after_up, dq):
        """z after the interval, and its dz/dq from the same interval run with q + dq."""
        return after[0], (after_up[0] - after[0]) / dq

    def steady_mu(self, slip_: float, v: float, theta: float) -> float:
        """The observer model's steady braking curve (z at rest): what it fits to a steady tire."""
        v_r, rim = -slip_ * v, (1.0 - slip_) * v
        _, b = self.rates(v_r, rim, theta)
        return -mu_of_mean(v_r / b if b > 0.0 else 0.0, v_r, theta, self.lugre)
