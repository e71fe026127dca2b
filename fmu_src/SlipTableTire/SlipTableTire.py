"""SlipTableTire: a mu-slip lookup-table tire (the Simulink ABS example's) as an FMI 2.0 slave.

Thin adapter: ports and parameters here, the physics is ``abs_physics.slip_table.SlipTableTire``.
"""

from abs_fmu.slave import Var
from abs_fmu.tire import GEOMETRY_PARAMETERS, TireSlave, tire_ports
from abs_physics import slip_table


class SlipTableTire(TireSlave):
    """mu(lambda) from a table, linear between rows, scaled by 1/theta."""

    PHYSICS = slip_table.SlipTableTire
    description = "Tire from a braking-slip -> friction table (default: MathWorks sldemo_absbrake's curve)"
    VARIABLES = (
        *tire_ports(),
        *GEOMETRY_PARAMETERS,
        Var("table", "parameter", type="String", start=slip_table.SlipTableTire.DEFAULTS["table"],
            description="braking slip -> mu table 'lambda0 mu0; lambda1 mu1; ...' starting at slip 0"),
    )
