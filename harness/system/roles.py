"""Roles: what a component is in a stop, recognised by its ports (DESIGN section 3: every FMU of a role
has the same ports), so a user's own vehicle or tire FMU is found as ours. Used by the metrics, the
system's default stop condition, the controller swap, simulate's v0 and the plots."""

from __future__ import annotations

LOCKED_SLIP = 0.95  # a wheel with lambda above this counts as locked (metrics' locked_time_s)
DEFAULT_STOP_SPEED = 0.5  # the thesis's stop: vehicle v <= 0.5 m/s, when a scenario names none

#: the corners of a four-wheel car (DESIGN section 8): a per-corner signal is ``<name>_<corner>``
CORNERS = ("fl", "fr", "rl", "rr")

ROLE_PORTS = {
    "vehicle": ({"Fx", "Tb"}, {"v", "omega", "x"}),
    "car": ({f"{p}_{c}" for c in CORNERS for p in ("Fx", "Fy", "Tb")},
            {"v", "X", "Y", "psi", "r", *(f"{p}_{c}" for c in CORNERS for p in ("vx", "vy", "omega", "Fz"))}),
    "tire": ({"v", "omega", "Fz", "theta"}, {"Fx", "mu", "kappa"}),
    "road": ({"x"}, {"theta"}),
    "driver": (set(), {"Tb_driver"}),
    "actuator": ({"Tb_cmd", "Tb_driver"}, {"Tb"}),
    "estimator": ({"omega", "v", "Tb"}, {"theta_hat", "confidence"}),
}


def role_of(component) -> str | None:
    variables = component.fmu.variables
    inputs = {n for n, v in variables.items() if v.causality == "input"}
    outputs = {n for n, v in variables.items() if v.causality == "output"}
    for role, (ins, outs) in ROLE_PORTS.items():
        # a driver feeds the brake demand and needs nothing fed: every input it has (a steering driver's
        # car pose, for its closed loop) is optional
        if ins <= inputs and outs <= outputs and (role != "driver" or all(variables[n].optional for n in inputs)):
            return role
    return None


def find(system, role: str):
    """The first component with this role, or None."""
    for comp in system.components.values():
        if role_of(comp) == role:
            return comp
    return None
