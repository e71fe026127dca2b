"""BangBangABS: the bang-bang slip controller of MathWorks' ABS example (sldemo_absbrake), as an FMI 2.0 slave.

Thin adapter: ports and parameters here, the physics is ``abs_physics.bang_bang.BangBangABS``.
"""

from abs_fmu.controller import SAMPLING_PARAMETERS, SampledController, controller_inputs, torque_outputs
from abs_fmu.slave import Var
from abs_physics import bang_bang as bb


class BangBangABS(SampledController):
    """sign(lambda_d - lambda) through a first-order hydraulic lag into a pressure integrator."""

    PHYSICS = bb.BangBangABS
    description = "Bang-bang slip controller with hydraulic lag and pressure integrator (MathWorks sldemo_absbrake)"
    # the page's plot: a car brake's build rate (abs-cosim compare's), so the 0.1 s show the torque turn at
    # slip_d; the example's own 136 N m/s reaches 5 N m in that time
    EXAMPLE_PARAMETERS = {"k": 10000.0, "P_max": 4000.0}
    VARIABLES = (
        *controller_inputs(),
        *torque_outputs(("omega", "v", "Tb_driver"),
                        Tb_cmd="commanded brake torque: the hydraulic lag's output, continuous between the "
                               "samples of the sign",
                        slip_ref="the desired slip slip_d",
                        active="true while the ABS is enabled (modulating: while it reduces the demand)"),
        *(v for v in SAMPLING_PARAMETERS if v.name != "Ts"),
        Var("Ts", "parameter", start=0.001, unit="s", description="sample time of the sign (the example is continuous)"),
        Var("slip_d", "parameter", start=0.2, unit="1", description="desired slip (the peak of the example's table)"),
        Var("k", "parameter", start=100.0 * bb.LBF_FT, unit="N.m/s", description="hydraulic lag gain (100 lbf ft/s)"),
        Var("T_B", "parameter", start=0.01, unit="s", description="hydraulic lag time constant"),
        Var("P_max", "parameter", start=1500.0 * bb.LBF_FT, unit="N.m", description="pressure limit (1500 lbf ft)"),
        Var("Kf", "parameter", start=1.0, unit="1", description="torque per pressure (K_f)"),
        Var("enabled", "parameter", type="Boolean", start=True, description="the example's ctrl: true ABS on, false off"),
    )
