"""SlipTableTire: a mu-slip lookup-table tire (the Simulink ABS example's) as an FMI 2.0 slave.

Thin adapter: ports and parameters here, the table in ``abs_physics.slip_table``.
"""

from types import SimpleNamespace

from abs_fmu.slave import Var
from abs_fmu.tire import GEOMETRY_PARAMETERS, LegacyTireSlave, tire_ports
from abs_physics import slip, slip_table


class SlipTableTire(LegacyTireSlave):
    """mu(lambda) from a table, linear between rows, scaled by 1/theta."""

    description = "Tire from a braking-slip -> friction table (default: MathWorks sldemo_absbrake's curve)"
    VARIABLES = (
        *tire_ports(),
        *GEOMETRY_PARAMETERS,
        Var("table", "parameter", type="String", start=slip_table.SIMULINK_TABLE,
            description="braking slip -> mu table 'lambda0 mu0; lambda1 mu1; ...' starting at slip 0"),
    )

    def build_model(self, values):
        R, v_eps = self.build_geometry(values)
        return SimpleNamespace(R=R, v_eps=v_eps, table=slip_table.slip_table(values["table"]))

    def mu_value(self, model):
        return slip_table.mu(slip.iso_slip(self.v, self.omega, model.R, model.v_eps), self.theta, model.table)
