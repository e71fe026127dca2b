"""PIController: the PI slip controller of Ch. IV (Appendix C) as an FMI 2.0 slave.

Thin adapter: ports and parameters here, the physics is ``abs_physics.pi_controller.PIController``.
"""

from pathlib import Path

from abs_fmu.controller import (SAMPLING_PARAMETERS, THETA_ESTIMATE, SampledController, controller_inputs,
                                torque_outputs)
from abs_fmu.peak_tables import peak_tables_file
from abs_fmu.slave import Var
from abs_fmu.tire import CONTROLLER_LUGRE_PARAMETERS
from abs_physics import pi_controller
from abs_physics.lugre_steady import PEAK_TABLES_FILE, register_peak_tables
from abs_physics.presets import PI_PRESETS

_D = PI_PRESETS["consistent"].values


class PIController(SampledController):
    """PI control of the braking slip towards lambda* of the controller's own LuGre model."""

    PHYSICS = pi_controller.PIController
    description = "PI slip controller with a model-based optimal-slip reference (Gao, Ch. IV, Appendix C)"
    VARIABLES = (
        *controller_inputs(),
        THETA_ESTIMATE,
        *torque_outputs(("omega", "v", "Tb_driver", "theta_est")),
        Var("preset", "parameter", type="String", start="consistent",
            description="named parameter set: " + ", ".join(PI_PRESETS)
            + "; parameters left at their default take the preset's value"),
        *SAMPLING_PARAMETERS,
        Var("Kp", "parameter", start=_D["Kp"], unit="N.m", description="proportional gain (N m per unit slip)"),
        Var("Ki", "parameter", start=_D["Ki"], unit="N.m/s",
            description="integral gain (N m per unit slip and second; Appendix C's 320 per 5 ms = 64 000)"),
        Var("slip_max", "parameter", start=_D["slip_max"], unit="1", description="upper bound lambda_bar of the reference"),
        Var("anti_windup", "parameter", type="Boolean", start=_D["anti_windup"],
            description="stop integrating while the command is held at 0 or its cap"),
        Var("Tb_max", "parameter", start=4000.0, unit="N.m", description="largest command (autonomous use)"),
        Var("theta_hat", "parameter", start=_D["theta_hat"], unit="1",
            description="the road factor the controller believes in (its lambda* model), not the road's"),
        Var("patch_edges", "parameter", type="Integer", choices=(1, 2), start=_D["patch_edges"],
            description="the lambda* curve: 2 = eq. 3.4.11 (Table 4.3), 1 = Appendix C's (as coded)"),
        *CONTROLLER_LUGRE_PARAMETERS,
    )

    @classmethod
    def resource_files(cls) -> dict[str, bytes]:
        """What the builder adds under resources/: lambda* of every preset, so that no numpy is needed."""
        return peak_tables_file(cls)


# the tables this FMU's build computed (in resources/, beside this file; none when built from source)
register_peak_tables(Path(__file__).with_name(PEAK_TABLES_FILE))
