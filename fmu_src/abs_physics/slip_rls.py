"""The slip-curve estimator: theta by recursive least squares on the steady mu-slip curve (eq. 3.4.11).

The slip-based family of road-friction estimators (Gustafsson, "Slip-based tire-road friction estimation",
Automatica 33(6), 1997) fits a tire curve to the measured force and slip. Gustafsson fits the slope of the
curve at small slip; here the whole braking curve of the LuGre tire is fitted, since on the thesis's
LuGre curve theta leaves the slope at the origin unchanged and moves the peak and everything after it
(eq. 3.4.11 with g -> g/theta): the estimator's model is the steady distributed LuGre curve

    mu_hat(q) = -mu_ss(v_r, R|omega|, 1/q)        (``lugre_steady.steady_mu``; braking > 0)

at the measured slip, of the LuGre parameters the controller believes in (``patch_edges`` 1 or 2), and
``friction_estimator`` updates q = 1/theta from it. A steady curve has no state: the fit is exact where the
tire is in steady state and lags by the bristles' relaxation (milliseconds) where it is not.
"""

from __future__ import annotations

from dataclasses import dataclass

from .friction_estimator import LuGreEstimator
from .lugre_steady import steady_mu


@dataclass(frozen=True)
class SlipRLSEstimator(LuGreEstimator):
    """theta from the steady LuGre curve by recursive least squares (no state of its own)."""

    MODEL = "SlipRLSEstimator"

    def predict(self, extra, v_r, rim_speed, q):
        return -steady_mu(v_r, rim_speed, 1.0 / q, self.lugre, self.edges), extra

    def fitted_curve(self, slips, v: float, theta: float):
        """The curve the estimate stands for: mu_hat over ``slips`` at speed v for this theta (a plot's)."""
        return [-steady_mu(-s * v, (1.0 - s) * v, theta, self.lugre, self.edges) for s in slips]
