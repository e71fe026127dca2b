"""LuGreLumpedTire: the lumped LuGre tire of eq. 3.2.1 / 5.1 as an FMI 2.0 co-simulation slave.

Thin adapter: ports and parameters here, the physics is ``abs_physics.lugre_lumped.LuGreLumpedTire``.
"""

from abs_fmu.slave import Var
from abs_fmu.tire import GEOMETRY_PARAMETERS, LUGRE_PARAMETERS, TireSlave, tire_ports
from abs_physics import lugre_lumped


class LuGreLumpedTire(TireSlave):
    """Lumped LuGre tire (eq. 3.2.1): one bristle state z, advanced exactly over each step."""

    PHYSICS = lugre_lumped.LuGreLumpedTire
    description = "Lumped LuGre dynamic-friction tire (Gao, eq. 3.2.1 / 5.1)"
    VARIABLES = (
        *tire_ports(z_initial=("v", "omega", "theta")),
        *GEOMETRY_PARAMETERS,
        *LUGRE_PARAMETERS,
        Var("start_in_steady_state", "parameter", type="Boolean",
            start=lugre_lumped.LuGreLumpedTire.DEFAULTS["start_in_steady_state"],
            description="start z at its steady state for the initial inputs (a rolling wheel: z = 0); "
                        "false: z = 0, so a slip at t = 0 gives the spike sigma1 dz/dt = sigma1 v_r"),
    )
