"""Driver: the brake torque demand over time (step, ramp, Fig. 4.2 sequence, table) as an FMI 2.0 slave.

Thin adapter: ports and parameters here, the physics is ``abs_physics.driver.Driver``.
"""

from pythonfmu import DefaultExperiment

from abs_fmu.model_slave import ModelSlave
from abs_fmu.slave import Var
from abs_physics import driver


class Driver(ModelSlave):
    """Brake torque demand T_driver(t)."""

    PHYSICS = driver.Driver
    description = "Driver brake demand: step, ramp, the thesis's Fig. 4.2 sequence, or a table"
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=2.5, step_size=1e-3)
    VARIABLES = (
        Var("Tb_driver", "output", unit="N.m", depends=(), description="brake torque demand"),
        Var("profile", "parameter", type="String", choices=driver.PROFILES, start="fig4.2",
            description="demand profile: " + ", ".join(driver.PROFILES)),
        Var("t_start", "parameter", start=0.1, unit="s", description="step/ramp: when the demand starts to rise"),
        Var("level", "parameter", start=1500.0, unit="N.m", description="step/ramp: final demand"),
        Var("rise_time", "parameter", start=0.15, unit="s", description="step: linear rise time (0: a jump)"),
        Var("rate", "parameter", start=5000.0, unit="N.m/s", description="ramp: rate of rise"),
        Var("initial", "parameter", start=0.0, unit="N.m", description="step/ramp: demand before t_start"),
        Var("fig42_timing", "parameter", type="Integer", choices=(1, 2), start=1,
            description="fig4.2: ramps start at 0.5/1.1/1.7 s (1) or 0.6/1.2/1.8 s (2), erratum 15"),
        Var("table", "parameter", type="String", start="",
            description="table: 't0 T0; t1 T1; ...' [s, N m], linear between rows"),
    )
