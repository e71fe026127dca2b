"""BrakeCoordinator: a four-wheel car's ABS strategy per axle and the yaw-moment build-up delay, as an FMI 2.0
slave between the four wheel controllers and the four brake actuators.

Thin adapter: ports and parameters here, the physics is ``abs_physics.brake_coordinator.BrakeCoordinator``.
"""

from pythonfmu import DefaultExperiment

from abs_fmu.model_slave import ModelSlave
from abs_fmu.slave import Var
from abs_physics import actuator, brake_coordinator as bc

_D = bc.BrakeCoordinator.DEFAULTS
_NAMES = {"fl": "front left", "fr": "front right", "rl": "rear left", "rr": "rear right"}
_TORQUES = tuple(f"Tb_cmd_{c}" for c in bc.CORNERS)
_VALVES = tuple(f"valve_{c}" for c in bc.CORNERS)


def _wheel_ports(corner: str) -> tuple[Var, ...]:
    name = _NAMES[corner]
    axle = "front" if corner.startswith("f") else "rear"
    return (
        Var(f"Tb_cmd_{corner}", "input", lo=-1e6, hi=1e6, start=0.0, unit="N.m", optional=True,
            description=f"{name} controller's brake torque command (torque-mode controllers)"),
        Var(f"valve_{corner}", "input", type="Integer", start=0, choices=actuator.VALVE_STATES, optional=True,
            description=f"{name} controller's valve state (valve-mode controllers: -2 fast dump ... 2 fast build)"),
        Var(f"v_{corner}", "input", lo=-100.0, hi=100.0, start=0.0, unit="m/s", optional=True,
            description=f"{name} wheel centre's speed along its heading (for the {axle} axle's worse wheel)"),
        Var(f"omega_{corner}", "input", lo=-1e4, hi=1e4, start=0.0, unit="rad/s", optional=True,
            description=f"{name} wheel speed (for the {axle} axle's worse wheel)"),
        Var(f"Tb_cmd_out_{corner}", "output", unit="N.m", depends=_TORQUES,
            description=f"{name} actuator's torque command after the {axle} axle's strategy"
                        + (" and the yaw-moment build-up delay" if axle == "front" else "")),
        Var(f"valve_out_{corner}", "output", type="Integer", depends=_VALVES,
            description=f"{name} actuator's valve state after the {axle} axle's strategy"),
    )


class BrakeCoordinator(ModelSlave):
    """Brake coordinator: individual, select-low or select-high per axle; front yaw-moment build-up delay."""

    PHYSICS = bc.BrakeCoordinator
    description = ("ABS brake coordinator: per-axle individual / select-low / select-high, yaw-moment build-up "
                   "delay at the front, the axles' worse wheels for one controller per axle")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=1.0, step_size=1e-3)
    # a mu-split's commands: the left (dry) wheels ask more than the right (icy) ones
    # (per second: the commands ramp to these in the 1 s experiment); the wheels spin up unequally, so the
    # axles' worse wheels change
    EXAMPLE_INPUTS = {"Tb_cmd_fl": 2400.0, "Tb_cmd_fr": 300.0, "Tb_cmd_rl": 960.0, "Tb_cmd_rr": 120.0,
                      "v_fl": 20.0, "omega_fl": 55.0, "v_fr": 20.0, "omega_fr": 60.0,
                      "v_rl": 20.0, "omega_rl": 58.0, "v_rr": 20.0, "omega_rr": 52.0}
    EXAMPLE_PARAMETERS = {"ymb": True}
    VARIABLES = (
        *(port for corner in bc.CORNERS for port in _wheel_ports(corner)),
        Var("mode", "output", type="Integer", depends=(*_TORQUES, *_VALVES),
            description="the wheels whose command the coordinator changed: bit 0 fl, 1 fr, 2 rl, 3 rr"),
        Var("v_front", "output", unit="m/s", depends=("v_fl", "omega_fl", "v_fr", "omega_fr"),
            description="speed of the front wheel with the larger braking slip (one controller per axle)"),
        Var("omega_front", "output", unit="rad/s", depends=("v_fl", "omega_fl", "v_fr", "omega_fr"),
            description="wheel speed of the front wheel with the larger braking slip"),
        Var("v_rear", "output", unit="m/s", depends=("v_rl", "omega_rl", "v_rr", "omega_rr"),
            description="speed of the rear wheel with the larger braking slip"),
        Var("omega_rear", "output", unit="rad/s", depends=("v_rl", "omega_rl", "v_rr", "omega_rr"),
            description="wheel speed of the rear wheel with the larger braking slip"),
        Var("braking_time", "output", unit="s", depends=(),
            description="how long the front commands have differed by more than ymb_threshold (the delay's clock)"),
        Var("strategy", "parameter", type="String", choices=tuple(bc.STRATEGIES), start=_D["strategy"],
            description="individual, select-low, select-high (both axles), or individual-front-select-low-rear"),
        Var("front_axle", "parameter", type="String", choices=("", *bc.AXLE_STRATEGIES), start=_D["front_axle"],
            description="the front axle's strategy, overriding strategy's (empty: strategy's)"),
        Var("rear_axle", "parameter", type="String", choices=("", *bc.AXLE_STRATEGIES), start=_D["rear_axle"],
            description="the rear axle's strategy, overriding strategy's (empty: strategy's)"),
        Var("ymb", "parameter", type="Boolean", start=_D["ymb"],
            description="yaw-moment build-up delay on the front axle's torque commands"),
        Var("ymb_initial", "parameter", start=_D["ymb_initial"], unit="N.m",
            description="front left/right torque difference allowed at once"),
        Var("ymb_rate", "parameter", start=_D["ymb_rate"], unit="N.m/s",
            description="rate at which the allowed difference grows after the hold"),
        Var("ymb_hold", "parameter", start=_D["ymb_hold"], unit="s",
            description="braking time before the allowed difference starts to grow"),
        Var("ymb_threshold", "parameter", start=_D["ymb_threshold"], unit="N.m",
            description="front commands differing by more than this run the delay's clock"),
        Var("R", "parameter", start=_D["R"], unit="m", description="wheel radius, for the braking slips"),
        Var("v_eps", "parameter", start=_D["v_eps"], unit="m/s", description="speed floor of the slip denominator"),
    )
