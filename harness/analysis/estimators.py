"""A road-friction estimator beside a model-based ABS controller (issue 15), and how it is wired in.

A model-based controller (PI, sliding mode) computes its reference slip lambda*(v, theta) on the road it
believes in: its parameter theta_hat. ``with_estimator`` puts a FrictionEstimator FMU beside each such
controller of a scenario and feeds the estimate to the controller's optional input ``theta_est``:

* the estimator reads what the controller reads -- the wheel speed and the reference speed it is given --,
  the controller's torque command (``Tb_cmd``; behind a BrakeCoordinator, the command that reaches the
  actuator) and the body's deceleration ``ax`` (for the load transfer);
* it is configured as an engineer would for the wheel: the car's wheel inertia, radius, rolling resistance
  and the wheel's static load and load-transfer mass; the actuator's lag and rate limits as its model of the
  brake; the controller's own tire model and belief (theta_initial = theta_hat), so that before it has seen
  anything it tells the controller what the controller believed anyway.

``oracle`` is not an estimator: it hands the controller the road's true theta (the road's output, at the
wheel's position), the best any estimator could do, which is what the study compares with.
"""

from __future__ import annotations

from abs_physics.registry import MODELS

from ..system.assembly import build_system
from ..system.roles import CORNERS, find
from ..system.scenario import ComponentSpec, Connection, Scenario, ScenarioError

#: the choices: name -> the estimator FMU (None: the road's true theta)
ESTIMATORS = {"oracle": None, "rls": "SlipRLSEstimator", "observer": "LuGreObserverEstimator"}
LABELS = {"none": "fixed belief (theta_hat)", "oracle": "true theta given", "rls": "slip-curve RLS",
          "observer": "LuGre observer"}


def _feeder(sc: Scenario, dst: str, inp: str) -> Connection | None:
    return next((c for c in sc.connections if c.dst == dst and c.input == inp), None)


def _model_based(sc: Scenario, system) -> list[str]:
    """The scenario's controllers that take an estimate (an input theta_est), in order."""
    names = [n for n, comp in system.components.items()
             if "theta_est" in comp.fmu.variables and comp.fmu.variables["theta_est"].causality == "input"]
    if not names:
        raise ScenarioError(f"scenario {sc.name} has no controller that takes an estimate of theta (PI or "
                            f"sliding mode: input theta_est); put one in first (--controller pi)")
    return names


def _wheel(name: str) -> str | None:
    """The corner of a per-wheel component (``abs_fl`` -> ``fl``), None on a quarter car."""
    corner = name.rsplit("_", 1)[-1]
    return corner if corner in CORNERS else None


def _wheel_parameters(vehicle: str, car_values: dict, corner: str | None) -> dict:
    """The estimator's wheel as the car model has it (``wheel_model``: inertia, radius, rolling resistance, and
    the load F_z = Fn - load_transfer a_x)."""
    if vehicle not in MODELS:
        raise ScenarioError(f"an estimator takes its wheel from the car model, and {vehicle} is not one of ours: "
                            "give the estimator's J, R, Fn and load_transfer as parameters")
    return MODELS[vehicle].from_values(car_values).wheel_model(corner)


def with_estimator(scenario: Scenario, choice: str, parameters: dict | None = None) -> Scenario:
    """A copy of the scenario whose model-based controllers are given an estimate of theta by ``choice``
    (one of ``ESTIMATORS``); ``parameters`` override the estimators' own."""
    if choice not in ESTIMATORS:
        from abs_physics.errors import ParameterError

        raise ParameterError("estimator", choice, "one of " + ", ".join(ESTIMATORS), problem="is not known")
    sc = scenario.copy()
    sc.name = f"{scenario.name}+{choice}"
    system = build_system(sc)
    try:
        controllers = _model_based(sc, system)
        vehicle = find(system, "car") or find(system, "vehicle")
        if vehicle is None:
            raise ScenarioError(f"scenario {sc.name} has no vehicle for an estimator to read")
        car_values = vehicle.effective_parameters()
        found = {n: system.components[n].effective_parameters() for n in controllers}
        actuator_values = {n: c.effective_parameters() for n, c in system.components.items()
                           if {"Tb_cmd", "Tb"} <= set(c.fmu.variables) and "tau" in c.fmu.variables}
    finally:
        system.close()
    fmu = ESTIMATORS[choice]
    for name in controllers:
        corner = _wheel(name)
        suffix = f"_{corner}" if corner else ""
        omega, speed = _feeder(sc, name, "omega"), _feeder(sc, name, "v")
        if omega is None or speed is None:
            raise ScenarioError(f"scenario {sc.name}: {name}'s omega and v are not connected")
        if fmu is None:  # the road's theta at this wheel, as the tire sees it
            tire_theta = [c for c in sc.connections if c.input == "theta" and c.dst == f"tire{suffix}"]
            if not tire_theta:
                raise ScenarioError(f"scenario {sc.name}: the oracle reads the road's theta, and nothing feeds "
                                    f"tire{suffix}.theta (the tire's theta is a parameter here): use rls or observer")
            sc.connections.append(Connection(tire_theta[0].src, tire_theta[0].output, name, "theta_est"))
            continue
        est = f"est{suffix}"
        if est in sc.components:
            raise ScenarioError(f"scenario {sc.name} already has a component {est}")
        # the torque this wheel's brake is commanded: what feeds the actuator (the coordinator's, if any)
        torque = next((c for c in sc.connections if c.src == name and c.output == "Tb_cmd"), None)
        if torque is None:
            raise ScenarioError(f"scenario {sc.name}: {name} commands no torque (Tb_cmd)")
        actuator_name = torque.dst
        if torque.dst not in actuator_values:  # through a coordinator: follow it to the actuator
            out = next((c for c in sc.connections if c.src == torque.dst and c.dst in actuator_values
                        and c.input == "Tb_cmd" and c.output.endswith(suffix)), None)
            if out is not None:
                torque, actuator_name = out, out.dst
        act = actuator_values.get(actuator_name, {})
        controller = found[name]
        params = {**{k: controller[k] for k in MODELS[fmu].TIRE_PARAMETERS},
                  "theta_initial": controller["theta_hat"],
                  **_wheel_parameters(sc.components[vehicle.name].fmu, car_values, corner),
                  **{k: act[k] for k in ("tau", "rate_apply", "rate_release") if k in act}}
        params.update(parameters or {})
        sc.components[est] = ComponentSpec(est, fmu, params)
        sc.connections += [
            Connection(omega.src, omega.output, est, "omega"),
            Connection(speed.src, speed.output, est, "v"),
            Connection(torque.src, torque.output, est, "Tb"),
            Connection(vehicle.name, "ax", est, "ax"),
            Connection(est, "theta_hat", name, "theta_est"),
        ]
        sc.record = [*sc.record, *(f"{est}.{out}" for out in ("theta_hat", "confidence")
                                   if f"{est}.{out}" not in sc.record)]
    if sc.open_inputs is not None:
        sc.open_inputs = [s for s in sc.open_inputs if not s.endswith(".theta_est")]
    return sc
