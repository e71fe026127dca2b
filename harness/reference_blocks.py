"""The physics of each of our FMUs as an in-process block, for the monolithic reference solver.

A block has continuous states (``n``, ``initial``, ``rates``), algebraic
``outputs`` of its states and inputs, optional modes switched by events (the
wheel's lock), breakpoints where its inputs or outputs are not smooth, and a
sample period for discrete updates (controllers). Each block calls the same
``abs_physics`` functions its FMU adapter calls, with the parameters resolved
the same way, so the two engines differ only in how they integrate.
"""

from __future__ import annotations

import numpy as np

from abs_physics import actuator as act
from abs_physics import bang_bang as bb
from abs_physics import lugre_steady, road
from abs_physics import pi_controller as pi
from abs_physics import quarter_car as car
from abs_physics import rule_based as rb
from abs_physics import sliding_mode as smc
from abs_physics.presets import lugre_params


class Event:
    """A zero crossing of ``fn(t, x, u)`` (in ``direction``) that calls ``on(t, x, u) -> x``."""

    def __init__(self, name, fn, direction, on):
        self.name, self.fn, self.direction, self.on = name, fn, direction, on


class Block:
    n = 0
    sample_period: float | None = None

    def __init__(self, name: str, values: dict):
        self.name, self.values = name, values

    def initial(self, t0: float, u: dict) -> np.ndarray:
        return np.zeros(self.n)

    def outputs(self, t: float, x: np.ndarray, u: dict) -> dict:
        return {}

    def rates(self, t: float, x: np.ndarray, u: dict) -> np.ndarray:
        return np.zeros(self.n)

    def events(self) -> list[Event]:
        return []

    def breakpoints(self) -> list[float]:
        return []

    def sample(self, t: float, x: np.ndarray, u: dict) -> None:
        """Discrete update at t = k * sample_period (controllers)."""


class RoadBlock(Block):
    def __init__(self, name, values):
        super().__init__(name, values)
        self.constant = float(values["theta_constant"])
        self.interpolation = int(values["interpolation"])
        self.table = road.theta_table(values["table"]) if str(values["table"]).strip() else None

    def outputs(self, t, x, u):
        return {"theta": road.theta_at(u["x"], self.constant, self.table, self.interpolation)}

    def events(self):
        if self.table is None:
            return []
        # theta changes its slope or value where x passes a breakpoint: restart there
        return [Event(f"{self.name}.x={xb:g}", lambda t, x, u, xb=xb: u["x"] - xb, 1, lambda t, x, u: x)
                for xb in np.unique(self.table[0])]


class ActuatorBlock(Block):
    def __init__(self, name, values):
        super().__init__(name, values)
        self.p = act.ActuatorParams.from_values(values)
        self.n = 0 if self.p.ideal else 1

    def _target(self, u):
        return act.cap_by_driver(act.torque_target(u["Tb_cmd"], self.p), u["Tb_driver"], self.p)

    def outputs(self, t, x, u):
        if self.p.mode == act.VALVE_MODE:
            torque = self.p.K_p * min(x[0], act.pressure_limit(u["Tb_driver"], self.p))
        elif self.p.ideal:
            torque = self._target(u)
        else:
            torque = act.cap_by_driver(x[0], u["Tb_driver"], self.p)
        return {"Tb": torque, "p": torque / self.p.K_p}

    def rates(self, t, x, u):
        if self.n == 0:
            return np.zeros(0)
        if self.p.mode == act.VALVE_MODE:
            # The FMU clips the pressure to [0, limit] after each step; an ODE solver cannot take a switch
            # at every crossing, so near the bounds the pressure relaxes onto them within 0.1 ms instead.
            rate = act.valve_rate(int(u["valve"]), self.p)
            top = act.pressure_limit(u["Tb_driver"], self.p)
            return np.array([min(max(rate, -x[0] / 1e-4), (top - x[0]) / 1e-4)])
        return np.array([act.torque_rate(x[0], self._target(u), self.p)])


class QuarterCarBlock(Block):
    """States x, v, omega; modes 'rolling' and 'locked' (omega = 0 held by the brake)."""

    n = 3

    def __init__(self, name, values):
        super().__init__(name, values)
        self.p = car.QuarterCarParams.from_values(values)
        self.v0, self.slip0 = float(values["v0"]), float(values["slip0"])
        self.locked = False

    def initial(self, t0, u):
        omega0 = (1.0 - self.slip0) * self.v0 / self.p.R
        self.locked = omega0 == 0.0 and not self._turns(np.array([0.0, self.v0, 0.0]), u)
        return np.array([0.0, self.v0, omega0])

    def outputs(self, t, x, u):
        ax = car.body_acceleration(u["Fx"], x[1], self.p)
        return {"x": x[0], "v": x[1], "omega": 0.0 if self.locked else max(x[2], 0.0), "ax": ax,
                "Fz": car.normal_load(ax, self.p)}

    def _torques(self, x, u):
        Fz = car.normal_load(car.body_acceleration(u["Fx"], x[1], self.p), self.p)
        return -self.p.R * u["Fx"], u["Tb"] + car.rolling_moment(x[1], Fz, self.p)

    def _turns(self, x, u):
        tire, resist = self._torques(x, u)
        return tire > resist

    def rates(self, t, x, u):
        tire, resist = self._torques(x, u)
        dv = car.body_acceleration(u["Fx"], x[1], self.p) if x[1] > 0 or u["Fx"] > 0 else 0.0
        domega = 0.0 if self.locked else (tire - resist) / self.p.J
        return np.array([x[1], dv, domega])

    def events(self):
        def lock(t, x, u):
            return 1.0 if self.locked else x[2]

        def on_lock(t, x, u):
            x = x.copy()
            x[2] = 0.0
            self.locked = not self._turns(x, u)
            return x

        def unlock(t, x, u):
            if not self.locked:
                return -1.0
            tire, resist = self._torques(x, u)
            return tire - resist

        def on_unlock(t, x, u):
            self.locked = False
            return x

        return [Event(f"{self.name} locks", lock, -1, on_lock),
                Event(f"{self.name} unlocks", unlock, 1, on_unlock)]


class _SampledBlock(Block):
    """A controller: discrete state updated at t0 + k Ts, outputs held in between."""

    def outputs(self, t, x, u):
        return {name: getattr(self.state, name) for name in ("Tb_cmd", "slip_ref", "active")}


class PIBlock(_SampledBlock):
    def __init__(self, name, values):
        super().__init__(name, values)
        self.p = pi.PIParams.from_values(values)
        self.sample_period = self.p.Ts
        self.table = lugre_steady.peak_table(lugre_params(values).validated(), int(values["patch_edges"]),
                                             float(values["theta_hat"]))
        self.state = pi.PIState()

    def sample(self, t, x, u):
        self.state = pi.sample(self.state, u["v"], u["omega"], u["Tb_driver"], self.table.slip(u["v"]), self.p)


class SMCBlock(_SampledBlock):
    def __init__(self, name, values):
        super().__init__(name, values)
        self.p = smc.SMCParams.from_values(values)
        self.sample_period = self.p.Ts
        self.table = lugre_steady.peak_table(self.p.lugre, int(values["patch_edges"]), float(values["theta_hat"]))
        self.state = smc.SMCState(lam_prev=0.0)

    def initial(self, t0, u):
        self.state = smc.SMCState(lam_prev=self.table.slip(u["v"]))
        return np.zeros(0)

    def outputs(self, t, x, u):
        return {**super().outputs(t, x, u), "surface": self.state.surface}

    def sample(self, t, x, u):
        self.state = smc.sample(self.state, u["z"], u["v"], u["omega"], u["Tb_driver"],
                                self.table.slip(u["v"]), self.p)


class RuleBlock(_SampledBlock):
    def __init__(self, name, values):
        super().__init__(name, values)
        self.p = rb.RuleParams.from_values(values)
        self.sample_period = self.p.Ts
        self.state = rb.RuleState()

    def initial(self, t0, u):
        self.state = rb.initial(u["omega"], self.p)
        return np.zeros(0)

    def outputs(self, t, x, u):
        s = self.state
        return {"valve": s.valve, "slip_ref": self.p.slip_1, "active": s.active, "phase": s.phase, "v_ref": s.v_ref}

    def sample(self, t, x, u):
        self.state = rb.sample(self.state, u["omega"], u["Tb_driver"], self.p)


class BangBangBlock(_SampledBlock):
    n = 2  # lag output y, pressure P

    def __init__(self, name, values):
        super().__init__(name, values)
        self.p = bb.BangBangParams.from_values(values)
        self.modulating = bool(values["modulating"])
        self.sample_period = self.p.Ts
        self.u = 1.0

    def outputs(self, t, x, u):
        torque = bb.torque(bb.BangBangState(self.u, x[0], x[1]), self.p)
        if self.modulating:
            return {"Tb_cmd": min(torque, u["Tb_driver"]), "slip_ref": self.p.slip_d, "active": torque < u["Tb_driver"]}
        return {"Tb_cmd": torque, "slip_ref": self.p.slip_d, "active": self.p.enabled}

    def rates(self, t, x, u):
        cap = bb.pressure_cap(u["Tb_driver"], self.modulating, self.p)
        return np.array(bb.rates(bb.BangBangState(self.u, x[0], x[1]), self.p, cap))

    def sample(self, t, x, u):
        self.u = bb.sample(bb.BangBangState(self.u, x[0], x[1]), u["v"], u["omega"], self.p).u


BLOCKS = {
    "Road": RoadBlock,
    "BrakeActuator": ActuatorBlock,
    "QuarterCar": QuarterCarBlock,
    "PIController": PIBlock,
    "SlidingModeController": SMCBlock,
    "RuleBasedABS": RuleBlock,
    "BangBangABS": BangBangBlock,
}
