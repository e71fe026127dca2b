"""LuGreObserverEstimator: the road factor theta from an adaptive observer of the lumped LuGre tire.

Thin adapter: ports and parameters in ``abs_fmu.estimator``, the physics is ``abs_physics.lugre_observer``.
"""

from abs_fmu.estimator import EstimatorSlave
from abs_physics import lugre_observer


class LuGreObserverEstimator(EstimatorSlave):
    """theta adapted so that the lumped LuGre dynamics (Canudas-de-Wit et al. 2003) give the wheel's force."""

    PHYSICS = lugre_observer.LuGreObserverEstimator
    description = "Road-friction estimator: theta from an adaptive observer of the lumped LuGre tire"
