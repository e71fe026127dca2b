"""Brake coordinator: between a four-wheel car's four ABS controllers and its four brake actuators.

Production ABS does not let each wheel brake at its own limit when the two wheels of an axle stand on
different roads: the difference of their brake forces yaws the car. The coordinator takes the four
controllers' commands (torque T_i, or the valve states v_i of a valve modulator) and gives each actuator
its own, per axle (``AXLE_STRATEGIES``):

    individual    T_l' = T_l,            T_r' = T_r               (each wheel at its own limit)
    select-low    T_l' = T_r' = min(T_l, T_r)                     (the worse wheel decides: stability)
    select-high   T_l' = T_r' = max(T_l, T_r)                     (the better wheel decides: distance)

and the valve states alike (select-low takes the more releasing state, min; select-high max). The
usual production mix is individual at the front and select-low at the rear (``STRATEGIES``).

Yaw-moment build-up delay (front axle, torque commands; Bosch's "Giermomentaufbauverzögerung"). On a
mu-split the front brake difference is what yaws the car; a driver can countersteer it if it grows
slowly. With ``ymb`` on, the front difference may not exceed

    D(tau) = ymb_initial + ymb_rate max(0, tau - ymb_hold)

where tau is how long the front commands have differed (by more than ``ymb_threshold``: the clock starts at
the low-mu wheel's first pressure reduction, as production systems start the delay there; the coordinator's
one state, d tau/dt = 1 while they differ, 0 otherwise, never reset): the wheel with the larger command gets
at most the other's plus D. The low wheel is never touched, so the delay only ever
takes brake torque away, and on a uniform road (equal commands) it does nothing.

The axle's worse wheel, for one controller per axle (the thesis's other option, Ch. 6.2): ``worse`` gives
the wheel of an axle with the larger braking slip (v_i - R omega_i) / max(v_i, v_eps), whose speed and
wheel speed the axle's controller reads; its command then goes to both wheels. The coordinator outputs
them as ``omega_front``, ``v_front``, ``omega_rear``, ``v_rear``.

``mode`` tells which wheels' commands the coordinator changed: bit 0 fl, 1 fr, 2 rl, 3 rr.
"""

from __future__ import annotations

from dataclasses import dataclass

from .errors import require_choice, require_range
from .slip import measured_braking_slip
from .model import Event, Model, unchanged

CORNERS = ("fl", "fr", "rl", "rr")
#: what one axle's two commands become
AXLE_STRATEGIES = ("individual", "select-low", "select-high")
#: the shipped strategies: (front, rear)
STRATEGIES = {
    "individual": ("individual", "individual"),
    "select-low": ("select-low", "select-low"),
    "select-high": ("select-high", "select-high"),
    "individual-front-select-low-rear": ("individual", "select-low"),
}


def axle(left: float, right: float, strategy: str) -> tuple[float, float]:
    """An axle's two commands after ``strategy`` (``AXLE_STRATEGIES``)."""
    if strategy == "select-low":
        low = min(left, right)
        return low, low
    if strategy == "select-high":
        high = max(left, right)
        return high, high
    return left, right


def allowed_difference(tau: float, initial: float, rate: float, hold: float) -> float:
    """D(tau) of the yaw-moment build-up delay [N m] after braking for tau [s] (module docstring)."""
    return initial + rate * max(0.0, tau - hold)


def limit_difference(left: float, right: float, allowed: float) -> tuple[float, float]:
    """The two front commands with their difference at most ``allowed``: the larger one comes down."""
    if left - right > allowed:
        return right + allowed, right
    if right - left > allowed:
        return left, left + allowed
    return left, right


def worse(v_left: float, omega_left: float, v_right: float, omega_right: float, R: float,
          v_eps: float) -> tuple[float, float]:
    """(v, omega) of the axle's wheel with the larger braking slip as an ABS measures it (unsigned speeds:
    ``slip.measured_braking_slip``; the left one where they are equal)."""
    if measured_braking_slip(v_right, omega_right, R, v_eps) > measured_braking_slip(v_left, omega_left, R,
                                                                                      v_eps):
        return v_right, omega_right
    return v_left, omega_left


@dataclass(frozen=True)
class BrakeCoordinator(Model):
    """Per-axle strategies and the front yaw-moment build-up delay; state: tau, how long the fronts differed."""

    MODEL = "BrakeCoordinator"
    ROLE = "coordinator"
    DEFAULTS = {"strategy": "individual-front-select-low-rear", "front_axle": "", "rear_axle": "", "ymb": False,
                "ymb_initial": 300.0, "ymb_rate": 2000.0, "ymb_hold": 0.1, "ymb_threshold": 10.0,
                "R": 0.326, "v_eps": 0.1}
    n = 1

    front: str
    rear: str
    ymb: bool
    ymb_initial: float
    ymb_rate: float
    ymb_hold: float
    ymb_threshold: float
    R: float
    v_eps: float

    @classmethod
    def from_values(cls, values):
        """``front_axle`` / ``rear_axle`` (an axle strategy each) override ``strategy``'s where they are given."""
        front, rear = STRATEGIES[require_choice("strategy", values["strategy"], tuple(STRATEGIES))]
        front = require_choice("front_axle", values["front_axle"] or front, AXLE_STRATEGIES)
        rear = require_choice("rear_axle", values["rear_axle"] or rear, AXLE_STRATEGIES)
        return cls(front, rear, bool(values["ymb"]),
                   require_range("ymb_initial", values["ymb_initial"], 0.0, None),
                   require_range("ymb_rate", values["ymb_rate"], 0.0, None),
                   require_range("ymb_hold", values["ymb_hold"], 0.0, None),
                   require_range("ymb_threshold", values["ymb_threshold"], 0.0, None),
                   require_range("R", values["R"], 0.0, None, lo_open=True),
                   require_range("v_eps", values["v_eps"], 0.0, None, lo_open=True))

    def braking(self, u) -> bool:
        """Whether the front commands differ now (by more than the threshold): tau runs."""
        return abs(u["Tb_cmd_fl"] - u["Tb_cmd_fr"]) > self.ymb_threshold

    def commands(self, tau: float, u) -> tuple[float, ...]:
        """The four torque commands to the actuators after the front commands differed for tau."""
        fl, fr = axle(u["Tb_cmd_fl"], u["Tb_cmd_fr"], self.front)
        rl, rr = axle(u["Tb_cmd_rl"], u["Tb_cmd_rr"], self.rear)
        if self.ymb:
            fl, fr = limit_difference(fl, fr, allowed_difference(tau, self.ymb_initial, self.ymb_rate,
                                                                 self.ymb_hold))
        return fl, fr, rl, rr

    def outputs(self, t, x, u, d=None):
        torques = self.commands(float(x[0]), u)
        valves = (*axle(u["valve_fl"], u["valve_fr"], self.front), *axle(u["valve_rl"], u["valve_rr"], self.rear))
        out, mode = {}, 0
        for i, corner in enumerate(CORNERS):
            out["Tb_cmd_out_" + corner] = torques[i]
            out["valve_out_" + corner] = int(valves[i])
            if torques[i] != u["Tb_cmd_" + corner] or valves[i] != u["valve_" + corner]:
                mode |= 1 << i
        out["mode"] = mode
        out["v_front"], out["omega_front"] = worse(u["v_fl"], u["omega_fl"], u["v_fr"], u["omega_fr"], self.R,
                                                   self.v_eps)
        out["v_rear"], out["omega_rear"] = worse(u["v_rl"], u["omega_rl"], u["v_rr"], u["omega_rr"], self.R,
                                                 self.v_eps)
        out["braking_time"] = float(x[0])
        return out

    def derivatives(self, t, x, u, d=None):
        return [1.0 if self.braking(u) else 0.0]

    def step(self, t, h, x, u, d=None):
        """tau after h with the commands held: exact."""
        return [x[0] + h if self.braking(u) else x[0]]

    def events(self):
        """The reference engine restarts where the front commands start or stop differing (tau's rate jumps) and
        where the delay's hold ends (D's kink)."""
        return [Event("split", lambda t, x, u, d: abs(u["Tb_cmd_fl"] - u["Tb_cmd_fr"]) - self.ymb_threshold, 0,
                      unchanged),
                Event("ymb-hold", lambda t, x, u, d: x[0] - self.ymb_hold, 1, unchanged)]
