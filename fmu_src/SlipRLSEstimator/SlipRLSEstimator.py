"""SlipRLSEstimator: the road factor theta by recursive least squares on the steady mu-slip curve.

Thin adapter: ports and parameters in ``abs_fmu.estimator``, the physics is ``abs_physics.slip_rls``.
"""

from abs_fmu.estimator import EstimatorSlave
from abs_physics import slip_rls


class SlipRLSEstimator(EstimatorSlave):
    """theta fitted to the measured force and slip on the estimator's steady LuGre curve (eq. 3.4.11)."""

    PHYSICS = slip_rls.SlipRLSEstimator
    description = "Road-friction estimator: theta by recursive least squares on the steady LuGre mu-slip curve"
