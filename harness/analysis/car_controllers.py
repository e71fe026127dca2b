"""An ABS controller per wheel of a four-wheel car (issue 13 item 5): four instances of the same FMU, each
fed its own wheel.

A car scenario brakes through one actuator per corner (``act_<corner>``: a BrakeActuator whose Tb_cmd and
Tb_driver the driver feeds, its ``demand_share`` the brake-force distribution). Putting a controller in
adds ``abs_<corner>`` for every corner, reading that wheel's spin and centre speed from the car
(``omega_<corner>``, ``vx_<corner>``: the wheel's own speed over ground stands for the reference speed an
ABS would estimate), the driver's demand, and its tire's bristle deflection if it needs it; its command
replaces the driver's at that corner's actuator. A model-based controller is given its corner's share of
the car: the wheel radius, a quarter of the mass and of the drag, the axle's wheel inertia.
"""

from __future__ import annotations

from abs_physics.registry import MODELS

from ..measure.car_metrics import driver_of, tires_of
from ..system.roles import CORNERS, find
from ..system.scenario import ComponentSpec, Connection, Scenario, ScenarioError


def actuators(scenario: Scenario, car: str) -> dict:
    """corner -> the component whose Tb feeds the car's Tb_<corner> (its brake actuator)."""
    feeds = {(c.dst, c.input): c.src for c in scenario.connections}
    found = {corner: feeds.get((car, f"Tb_{corner}")) for corner in CORNERS}
    missing = [corner for corner, name in found.items() if name is None]
    if missing:
        raise ScenarioError(f"scenario {scenario.name}: nothing feeds {', '.join(f'{car}.Tb_{c}' for c in missing)}")
    return found


def _corner_share(car_values: dict, corner: str, physics) -> dict:
    """The plant parameters a model-based controller takes (``BINDS``), as this corner's share of the car."""
    share = {"m": car_values["m"] / 4, "J": car_values["J_f" if corner[0] == "f" else "J_r"],
             "Ca": car_values["Ca"] / 4, "g": car_values["g"]}
    return {mine: share[theirs] for mine, theirs in physics.BINDS.items()}


def with_controller_per_wheel(scenario: Scenario, system, spec, modulating: bool) -> Scenario:
    """A copy of the car scenario with controller ``spec`` (a ``controllers.ControllerChoice``) at every wheel;
    ``system`` the scenario's built system (for its car, tires and driver)."""
    sc = scenario.copy()
    sc.name = f"{scenario.name}+{spec.name}"
    car = find(system, "car")
    driver = driver_of(system)
    acts = actuators(sc, car.name)
    if spec.name == "none":  # the driver's demand straight to the brakes: how a car scenario is shipped
        return sc
    physics = MODELS[spec.fmu]
    car_values = car.effective_parameters()
    tires = {corner: tire.name for corner, tire in tires_of(system, car).items()}
    # the controller drives one of the actuator's commands; the other is left open (the valve in torque mode)
    replaced = {(acts[corner], command) for corner in CORNERS for command in ("Tb_cmd", "valve")}
    sc.connections = [c for c in sc.connections if (c.dst, c.input) not in replaced]
    for corner in CORNERS:
        name = f"abs_{corner}"
        if name in sc.components:
            raise ScenarioError(f"scenario {scenario.name} already has a component {name}")
        params = dict(spec.parameters)
        if physics.TAKES_RADIUS:
            params["R"] = f"@{car.name}.R"
        if physics.HAS_MODULATING:
            params["modulating"] = modulating
        params.update(_corner_share(car_values, corner, physics))
        sc.components[name] = ComponentSpec(name, spec.fmu, params)
        wires = [Connection(car.name, f"omega_{corner}", name, "omega")]
        if spec.reads_speed:
            wires.append(Connection(car.name, f"vx_{corner}", name, "v"))
        if driver is not None:
            wires.append(Connection(driver.name, "Tb_driver", name, "Tb_driver"))
        if spec.reads_z and corner in tires:
            wires.append(Connection(tires[corner], "z", name, "z"))
        wires.append(Connection(name, spec.output, acts[corner], spec.output))
        sc.connections += wires
        actuator = sc.components[acts[corner]]
        actuator.parameters = dict(actuator.parameters, mode=1 if spec.output == "valve" else 0)
        if sc.open_inputs is not None:
            other = "Tb_cmd" if spec.output == "valve" else "valve"
            sc.open_inputs = [s_ for s_ in sc.open_inputs if s_ != f"{acts[corner]}.{spec.output}"]
            if f"{acts[corner]}.{other}" not in sc.open_inputs:
                sc.open_inputs.append(f"{acts[corner]}.{other}")
    if sc.open_inputs is not None:  # the new controllers' inputs nobody feeds (the driver's demand without one)
        fed = {(c.dst, c.input) for c in sc.connections}
        from fmpy import read_model_description

        from ..system.assembly import resolve_fmu

        inputs = [v.name for v in read_model_description(str(resolve_fmu(spec.fmu, sc))).modelVariables
                  if v.causality == "input"]
        sc.open_inputs += [f"abs_{corner}.{n}" for corner in CORNERS for n in inputs
                           if (f"abs_{corner}", n) not in fed and n not in sc.components[f"abs_{corner}"].parameters]
    return sc


#: the coordinator's name in a scenario (``with_strategy``)
COORDINATOR = "coord"
#: what ``with_strategy`` offers: the coordinator's strategies, and one controller per axle
STRATEGY_CHOICES = ("individual", "select-low", "select-high", "individual-front-select-low-rear", "per-axle")


def with_strategy(scenario: Scenario, strategy: str, ymb: bool = False) -> Scenario:
    """A copy of a car scenario with a controller at every wheel (``with_controller_per_wheel``) whose
    commands go through a BrakeCoordinator (issue 14 item 1) with ``strategy`` (one of its strategies),
    the yaw-moment build-up delay on if ``ymb``; or, for "per-axle", one controller per axle (``abs_fl``
    and ``abs_rl``, renamed ``abs_front`` and ``abs_rear``) reading its axle's worse wheel from the
    coordinator and braking both of the axle's wheels."""
    if strategy not in STRATEGY_CHOICES:
        from abs_physics.errors import ParameterError

        raise ParameterError("strategy", strategy, ", ".join(STRATEGY_CHOICES), problem="is not known")
    controllers = {corner: f"abs_{corner}" for corner in CORNERS}
    if not all(name in scenario.components for name in controllers.values()):
        raise ScenarioError(f"scenario {scenario.name} has no controller at every wheel (abs_fl ... abs_rr) for "
                            f"a strategy to coordinate: choose a controller too")
    sc = scenario.copy()
    sc.name = f"{scenario.name}+{strategy}" + ("+ymb" if ymb else "")
    if COORDINATOR in sc.components:
        raise ScenarioError(f"scenario {scenario.name} already has a component {COORDINATOR}")
    commands = {c.src: c for c in sc.connections if c.src in controllers.values() and c.output in ("Tb_cmd", "valve")}
    car = next(c.src for c in sc.connections if c.dst == "abs_fl" and c.input == "omega")
    params = {"ymb": ymb, "R": f"@{car}.R"}
    if strategy != "per-axle":
        params["strategy"] = strategy
    sc.components[COORDINATOR] = ComponentSpec(COORDINATOR, "BrakeCoordinator", params)
    kept = [c for c in sc.connections if c.src not in commands]
    wires = []
    for corner, name in controllers.items():
        out = commands[name]
        channel = "Tb_cmd" if out.output == "Tb_cmd" else "valve"
        wires += [Connection(name, out.output, COORDINATOR, f"{channel}_{corner}"),
                  Connection(COORDINATOR, f"{channel}_out_{corner}", out.dst, out.input)]
    if strategy == "per-axle":
        kept, wires = _per_axle(sc, kept, commands, car)
    sc.connections = kept + wires
    return sc


def _per_axle(sc: Scenario, kept: list, commands: dict, car: str) -> tuple[list, list]:
    """One controller per axle: abs_fl / abs_rl become abs_front / abs_rear and read the axle's worse wheel
    (the coordinator's v_front, omega_front, ...); abs_fr and abs_rr go; each command brakes both wheels."""
    wires = []
    for axle, (left, right) in (("front", ("fl", "fr")), ("rear", ("rl", "rr"))):
        old, gone, name = f"abs_{left}", f"abs_{right}", f"abs_{axle}"
        spec = sc.components.pop(old)
        sc.components.pop(gone)
        sc.components[name] = ComponentSpec(name, spec.fmu, spec.parameters, spec.step_multiple, spec.step)
        for corner in (left, right):
            wires += [Connection(car, f"vx_{corner}", COORDINATOR, f"v_{corner}"),
                      Connection(car, f"omega_{corner}", COORDINATOR, f"omega_{corner}")]
        moved = []
        for c in kept:
            if c.dst == gone or c.src == gone:
                continue  # the right wheel's controller and its feeds
            if c.dst == old:  # the axle controller reads the worse wheel where it read its own
                src, output = (COORDINATOR, f"omega_{axle}") if c.input == "omega" else \
                    (COORDINATOR, f"v_{axle}") if c.input == "v" else (c.src, c.output)
                moved.append(Connection(src, output, name, c.input))
            else:
                moved.append(c)
        kept = moved
        out = commands[old]
        for corner in (left, right):
            dst = commands[f"abs_{corner}"]
            wires.append(Connection(name, out.output, dst.dst, dst.input))
    if sc.open_inputs is not None:
        sc.open_inputs = [s for s in sc.open_inputs
                          if s.split(".", 1)[0] not in ("abs_fl", "abs_fr", "abs_rl", "abs_rr")] + \
                         [s.replace("abs_fl.", "abs_front.").replace("abs_rl.", "abs_rear.") for s in sc.open_inputs
                          if s.split(".", 1)[0] in ("abs_fl", "abs_rl")]
    return kept, wires
