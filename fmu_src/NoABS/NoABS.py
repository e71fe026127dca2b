"""NoABS: the driver's demand passes through -- the baseline every ABS is judged against."""

from pythonfmu import DefaultExperiment

from abs_fmu.controller import controller_inputs, torque_outputs
from abs_fmu.model_slave import ModelSlave
from abs_physics import no_abs


class NoABS(ModelSlave):
    """Tb_cmd = Tb_driver."""

    PHYSICS = no_abs.NoABS
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=0.1, step_size=1e-3)
    description = "No ABS: the brake command is the driver's demand (the wheels lock)"
    EXAMPLE_INPUTS = {"Tb_driver": 5000.0}
    VARIABLES = (
        *controller_inputs(omega="not used (the role's port)", v="not used (the role's port)",
                           Tb_driver="driver's brake demand, passed on as Tb_cmd"),
        *torque_outputs(("Tb_driver",), Tb_cmd="the driver's demand, unchanged", slip_ref="0: no slip target",
                        active="always false: nothing modulates the demand"),
    )
