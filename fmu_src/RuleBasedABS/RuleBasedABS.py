"""RuleBasedABS: a production-style phase-logic ABS on wheel speed alone, as an FMI 2.0 slave.

Thin adapter: ports and parameters here, the physics is ``abs_physics.rule_based.RuleBasedABS``.
"""

from abs_fmu.controller import SampledController, controller_inputs
from abs_fmu.slave import Var
from abs_physics import rule_based


class RuleBasedABS(SampledController):
    """Bosch-style control cycle: hold, dump, re-apply on wheel-acceleration and slip thresholds."""

    PHYSICS = rule_based.RuleBasedABS
    description = "Rule-based ABS: wheel-acceleration/slip phase logic driving a 5-state valve (Bosch cycle)"
    _DEPENDS = ("omega", "Tb_driver")
    # a wheel decelerating at 49 m/s^2 at the rim (omega -150 rad/s^2): build, hold at -a, dump past lambda_1
    EXAMPLE_INPUTS = {"omega": -150.0}
    VARIABLES = (
        *controller_inputs(
            omega="wheel angular speed: the logic's only measurement (wheel acceleration, reference speed)",
            v="not used: the logic estimates its own reference speed v_ref from omega (the role's port)",
            Tb_driver="driver's brake demand: the cycle runs while it is > 0; the valves modulate the "
                      "pressure it builds"),
        Var("valve", "output", type="Integer", depends=_DEPENDS,
            description="valve state for BrakeActuator (mode 1): -2 fast dump .. 0 hold .. +2 fast build"),
        Var("slip_ref", "output", unit="1", depends=_DEPENDS, description="the slip threshold lambda_1"),
        Var("active", "output", type="Boolean", depends=_DEPENDS, description="true once the cycle has started"),
        Var("phase", "output", type="Integer", depends=_DEPENDS,
            description="phase: 0 build, 1 hold, 2 dump, 3 hold, 4 fast build, 5 hold, 6 slow build"),
        Var("v_ref", "output", unit="m/s", depends=_DEPENDS, description="the reference speed estimated from omega"),
        Var("Ts", "parameter", start=0.005, unit="s", description="sample time"),
        Var("R", "parameter", start=0.326, unit="m", description="wheel radius the controller assumes"),
        Var("a_minus", "parameter", start=15.0, unit="m/s2", description="-a: wheel deceleration threshold (magnitude)"),
        Var("a_plus", "parameter", start=8.0, unit="m/s2", description="+a: wheel re-acceleration threshold"),
        Var("A_plus", "parameter", start=40.0, unit="m/s2", description="+A: strong re-acceleration (high mu), > +a"),
        Var("slip_1", "parameter", start=0.12, unit="1", description="slip threshold lambda_1 for dumping"),
        Var("a_ref", "parameter", start=12.0, unit="m/s2", description="fastest fall of the reference speed"),
        Var("tau_f", "parameter", start=0.01, unit="s", description="filter time constant of the wheel acceleration"),
        Var("v_off", "parameter", start=1.5, unit="m/s", description="below this reference speed the driver's pressure passes"),
    )
