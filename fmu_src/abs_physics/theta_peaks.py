"""lambda*(v, theta) for any theta: what a model-based controller needs when an estimator gives it theta.

A controller's reference is the peak of its own steady LuGre curve on the road it believes in. With a
fixed belief theta_hat that is one table over speed (``lugre_steady.peak_table``); an estimate moves, so the
peak is tabulated at nodes theta_hat * RATIO^k (k any integer: the nodes grow as the estimate visits them,
each computed once) and interpolated linearly in ln theta between the two nodes around the estimate.
At theta = theta_hat the result is the fixed belief's table to the last digit (node k = 0, weight 0): a
controller given its own belief behaves exactly as without an estimator.

lambda* moves smoothly and slowly with theta (0.16 at theta = 1, 0.13 at 8, at 20 m/s): with RATIO = 1.1
the interpolation error is below 2e-4 in slip (tests/test_friction_estimators.py measures it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .lugre import LuGreParams
from .lugre_steady import peak_table

#: the ratio of neighbouring theta nodes
RATIO = 1.1
_LOG_RATIO = math.log(RATIO)


@dataclass(frozen=True)
class ThetaPeaks:
    """lambda*(v, theta) of one controller's curve (LuGre parameters, patch edges, slip bound of the table)."""

    lugre: LuGreParams
    edges: int
    anchor: float  # theta_hat, the controller's fixed belief: node 0

    def node(self, k: int):
        return peak_table(self.lugre, self.edges, self.anchor * RATIO ** k if k else self.anchor)

    def slip(self, v: float, theta: float) -> float:
        """lambda* at speed v on a road theta > 0."""
        position = math.log(theta / self.anchor) / _LOG_RATIO
        k = math.floor(position)
        weight = position - k
        low = self.node(k).slip(v)
        if weight == 0.0:
            return low
        return low + weight * (self.node(k + 1).slip(v) - low)


def reference_peak(table, peaks: "ThetaPeaks", v: float, theta_est: float) -> float:
    """A controller's lambda* at speed v: of its fixed belief (``table``) while no estimate is given
    (theta_est = 0, the input unconnected), else on the estimated road."""
    return table.slip(v) if not theta_est > 0.0 else peaks.slip(v, theta_est)
