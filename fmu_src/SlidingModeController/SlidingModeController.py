"""SlidingModeController: the sliding-mode slip controller of Ch. V (Appendix D) as an FMI 2.0 slave.

Thin adapter: ports and parameters here, the physics is ``abs_physics.sliding_mode.SlidingModeController``.
"""

from pathlib import Path

from abs_fmu.controller import (SAMPLING_PARAMETERS, THETA_ESTIMATE, SampledController, controller_inputs,
                                torque_outputs)
from abs_fmu.peak_tables import peak_tables_file
from abs_fmu.slave import Var
from abs_fmu.tire import CONTROLLER_LUGRE_PARAMETERS
from abs_physics import sliding_mode
from abs_physics.lugre_steady import PEAK_TABLES_FILE, register_peak_tables
from abs_physics.presets import SMC_PRESETS

_D = SMC_PRESETS["thesis-as-coded"].values


class SlidingModeController(SampledController):
    """Sliding-mode control of the slip on the surface x3 + delta lambda_max x2 (eq. 5.17)."""

    PHYSICS = sliding_mode.SlidingModeController
    _DEPENDS = ("omega", "v", "Tb_driver", "z", "theta_est")
    _DEPENDS = ("omega", "v", "Tb_driver", "z")
    VARIABLES = (
        *controller_inputs(z=True),
        THETA_ESTIMATE,
        *torque_outputs(_DEPENDS),
        Var("surface", "output", unit="m/s", depends=_DEPENDS, description="the sliding variable s at the last sample"),
        Var("preset", "parameter", type="String", start="thesis-as-coded",
            description="named parameter set: " + ", ".join(SMC_PRESETS)
            + "; parameters left at their default take the preset's value"),
        *SAMPLING_PARAMETERS,
        Var("Ka", "parameter", start=_D["Ka"], unit="1", description="gain Ka on the sliding variable (Appendix D)"),
        Var("rho1", "parameter", start=_D["rho1"], unit="1", description="bound rho_1 (eq. 5.21)"),
        Var("rho2", "parameter", start=_D["rho2"], unit="1", description="bound rho_2 (eq. 5.21)"),
        Var("delta", "parameter", start=_D["delta"], unit="1",
            description="factor on lambda_max in the surface: 1.58 as coded, 1 in eq. 5.17 (erratum 11)"),
        Var("phi1", "parameter", start=_D["phi1"], unit="1", description="boundary layer of the first saturation"),
        Var("phi2", "parameter", start=_D["phi2"], unit="1",
            description="boundary layer of the second (Appendix D's missing divisor)"),
        Var("Pb_max", "parameter", start=_D["Pb_max"], unit="1", description="largest brake pressure P_b"),
        Var("Kb", "parameter", start=_D["Kb"], unit="N.m", description="brake gain: T_b = K_b P_b"),
        Var("M", "parameter", start=_D["M"], unit="kg", description="the plant's mass (controller's model)"),
        Var("J", "parameter", start=_D["J"], unit="kg.m2", description="the plant's wheel inertia (controller's model)"),
        Var("G", "parameter", start=_D["G"], unit="m/s2", description="gravitational acceleration (controller's model)"),
        Var("Ca", "parameter", start=_D["Ca"], unit="kg/m", description="the plant's drag coefficient (F_a = Ca v^2)"),
        Var("sigma_omega", "parameter", start=_D["sigma_omega"], unit="N.m.s",
            description="viscous wheel resistance of eq. 5.1 (0 in the code)"),
        Var("theta_hat", "parameter", start=_D["theta_hat"], unit="1",
            description="road factor of the controller's lambda_max (Appendix D: 1, while its plant has 0.6)"),
        Var("patch_edges", "parameter", type="Integer", choices=(1, 2), start=_D["patch_edges"],
            description="the lambda_max curve: 2 = eq. 3.4.11 (Appendix D), 1 = Appendix C's"),
        *CONTROLLER_LUGRE_PARAMETERS,
    )

    @classmethod
    def resource_files(cls) -> dict[str, bytes]:
        """What the builder adds under resources/: lambda* of every preset, so that no numpy is needed."""
        return peak_tables_file(cls)


# the tables this FMU's build computed (in resources/, beside this file; none when built from source)
register_peak_tables(Path(__file__).with_name(PEAK_TABLES_FILE))
