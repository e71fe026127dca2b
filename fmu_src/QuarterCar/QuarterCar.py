"""QuarterCar: the quarter-car vehicle of Ch. IV (3-DOF, load transfer) and Ch. V (2-DOF) as an FMI 2.0 slave.

Thin adapter: ports and parameters here, the physics is ``abs_physics.quarter_car.QuarterCar``.
"""

from pythonfmu import DefaultExperiment

from abs_fmu.model_slave import ModelSlave
from abs_fmu.slave import Var
from abs_physics import quarter_car

_PRESET = quarter_car.QuarterCar.DEFAULT_PRESET
_D = quarter_car.QuarterCar.PRESETS[_PRESET]


class QuarterCar(ModelSlave):
    """Quarter car with a friction brake: body speed v, wheel speed omega, distance x."""

    PHYSICS = quarter_car.QuarterCar
    PRE_INIT_STATE = "initial"  # during initialisation the outputs are those of the initial state
    description = "Quarter-car vehicle with friction brake and optional pitch load transfer (Gao, Ch. IV/V)"
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=2.0, step_size=1e-3)
    # brake torque and tire force build up together, as in a moderate stop: the brake takes a little more
    # than the tire force's moment R |Fx| and the wheel's own deceleration need (0.43 |Fx| N m for the
    # consistent car), so the wheel slows faster than the car and the braking slip grows, to about 20 %
    EXAMPLE_INPUTS = {"Tb": 900.0, "Fx": -2000.0}
    VARIABLES = (
        Var("Fx", "input", lo=-1e7, hi=1e7,
            start=0.0, unit="N", description="longitudinal tire force on the car, ISO sign "
            "(negative when braking)"),
        Var("Tb", "input", lo=0.0, hi=1e6, start=0.0, unit="N.m", description="brake torque magnitude (>= 0), "
            "a friction torque opposing the wheel's rotation"),
        Var("v", "output", unit="m/s", depends=(), description="vehicle (wheel-centre) speed"),
        Var("omega", "output", unit="rad/s", depends=(), description="wheel angular speed (>= 0)"),
        Var("x", "output", unit="m", depends=(), description="distance travelled"),
        Var("Fz", "output", unit="N", depends=("Fx",), initial_depends=("Fx",),
            description="normal load on the tire, with pitch load transfer m_eq a_x"),
        Var("ax", "output", unit="m/s2", depends=("Fx",), description="longitudinal acceleration dv/dt"),
        Var("preset", "parameter", type="String", start=_PRESET,
            description="named parameter set: " + ", ".join(quarter_car.QuarterCar.PRESETS)
            + "; parameters left at their default take the preset's value"),
        Var("m", "parameter", start=_D["m"], unit="kg", description="quarter-car mass m_t + m_car/4 (eq. 4.4)"),
        Var("J", "parameter", start=_D["J"], unit="kg.m2", description="effective wheel inertia (eq. 4.3)"),
        Var("R", "parameter", start=_D["R"], unit="m", description="wheel rolling radius"),
        Var("g", "parameter", start=_D["g"], unit="m/s2", description="gravitational acceleration"),
        Var("Ca", "parameter", start=_D["Ca"], unit="kg/m",
            description="drag coefficient: F_a = Ca v|v| (rho/2 C_d A_f per wheel)"),
        Var("rolling", "parameter", type="Integer", choices=(0, 1, 2), start=_D["rolling"],
            description="rolling resistance: 0 none, 1 eq. 4.5 (with /100 and Fz), 2 Appendix C as coded"),
        Var("f0", "parameter", start=_D["f0"], unit="1", description="rolling resistance basic coefficient"),
        Var("fs", "parameter", start=_D["fs"], unit="1", description="rolling resistance speed coefficient"),
        Var("K_mph", "parameter", start=_D["K_mph"], unit="1",
            description="speed conversion of eq. 4.5, mph per m/s"),
        Var("m_eq", "parameter", start=_D["m_eq"], unit="kg", description="load-transfer mass: Fz = m g - axle m_eq ax"),
        Var("axle", "parameter", type="Integer", choices=(-1, 0, 1), start=_D["axle"],
            description="load transfer: 1 front wheel (load rises when braking), -1 rear, 0 none (2-DOF)"),
        Var("load_share", "parameter", start=_D["load_share"], unit="1",
            description="share of m g on this wheel: 1 for a quarter car (0.25 in MathWorks' ABS example)"),
        Var("v0", "parameter", start=20.0, unit="m/s", description="initial speed"),
        Var("slip0", "parameter", start=0.0, unit="1", description="initial braking slip (omega0 = (1 - slip0) v0 / R)"),
    )
