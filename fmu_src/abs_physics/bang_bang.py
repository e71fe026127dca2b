"""The bang-bang slip controller of MathWorks' "Modeling an Anti-Lock Braking System" (sldemo_absbrake).

    u     = sign(lambda_d - lambda)            (+1 at zero; lambda_d = 0.2, the peak of its table)
    dy/dt = (k u - y) / T_B                    the hydraulic lag k / (T_B s + 1), k = 100
    dP/dt = y,   0 <= P <= P_max               the brake pressure, an integrator with limits
    T_b   = K_f P

In the example's units (ft, lbf, s) k = 100 and P_max = 1500 with K_f = 1, so T_b is in lbf ft; in
SI the torque scale is k = 100 lbf ft/s = 135.58 N m/s and P_max = 1500 lbf ft = 2033.7 N m. The
sign is sampled every T_s and held; between samples the lag and the integrator are solved
exactly (they are linear), so the result does not depend on the co-simulation step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from . import modulation, slip
from .controller import Sampled, require_sample_period
from .errors import require_range

LBF_FT = 4.4482216152605 * 0.3048  # N m per lbf ft


@dataclass(frozen=True)
class BangBangParams:
    slip_d: float    # desired slip
    k: float         # N m/s, gain of the hydraulic lag
    T_B: float       # s, its time constant
    P_max: float     # N m (K_f P in torque units)
    Kf: float        # torque per pressure unit (1 in the example)
    Ts: float
    enabled: bool    # the example's ctrl: 1 ABS on, 0 off (u = +1 always)
    R: float
    v_eps: float = 0.1

    def validated(self) -> "BangBangParams":
        require_range("slip_d", self.slip_d, 0.0, 1.0, lo_open=True, hi_open=True)
        for name in ("k", "T_B", "P_max", "Kf", "R", "v_eps"):
            require_range(name, getattr(self, name), 0.0, None, lo_open=True)
        require_sample_period(self.Ts)
        return self

    @classmethod
    def from_values(cls, values: dict) -> "BangBangParams":
        return cls(slip_d=float(values["slip_d"]), k=float(values["k"]), T_B=float(values["T_B"]),
                   P_max=float(values["P_max"]), Kf=float(values["Kf"]), Ts=float(values["Ts"]),
                   enabled=bool(values["enabled"]), R=float(values["R"])).validated()


@dataclass(frozen=True)
class BangBangState:
    u: float = 1.0   # held sign
    y: float = 0.0   # lag output [N m/s]
    P: float = 0.0   # pressure in torque units [N m]


def sample(state: BangBangState, v: float, omega: float, p: BangBangParams) -> BangBangState:
    measured = float(slip.measured_braking_slip(v, omega, p.R, p.v_eps)) if p.enabled else 0.0
    error = p.slip_d - measured
    return BangBangState(1.0 if error >= 0.0 else -1.0, state.y, state.P)


def pressure_cap(Tb_driver: float, modulating: bool, p: BangBangParams) -> float:
    """The integrator's upper limit: P_max, and in modulating use the driver's (master-cylinder)
    pressure, so the pressure cannot wind up above what the driver supplies."""
    return min(p.P_max, modulation.driver_limit(Tb_driver) / p.Kf) if modulating else p.P_max


def flow(state: BangBangState, dt: float, p: BangBangParams, cap: float | None = None) -> BangBangState:
    """The lag and the pressure integrator over dt with u held: exact, then the limits [0, cap]."""
    cap = p.P_max if cap is None else cap
    target = p.k * state.u
    decay = math.exp(-dt / p.T_B)
    y = target + (state.y - target) * decay
    P = state.P + target * dt + (state.y - target) * p.T_B * (1.0 - decay)
    return BangBangState(state.u, y, min(max(P, 0.0), cap))


def rates(state: BangBangState, p: BangBangParams, cap: float | None = None) -> tuple[float, float]:
    """(dy/dt, dP/dt) for ODE solvers, the integrator held in [0, cap].

    ``flow`` clips P exactly; an ODE solver cannot take a switch at every crossing of a moving cap
    (the driver's pressure), so here P relaxes onto a bound within 0.1 ms instead.
    """
    cap = p.P_max if cap is None else cap
    dy = (p.k * state.u - state.y) / p.T_B
    dP = min(max(state.y, -state.P / 1e-4), (cap - state.P) / 1e-4)
    return dy, dP


def torque(state: BangBangState, p: BangBangParams) -> float:
    return p.Kf * state.P


@dataclass(frozen=True)
class BangBangABS(Sampled):
    """x = [y, P], the lag's output and the pressure (solved exactly between samples by ``flow``; the
    reference integrates ``rates``); d = the held sign u. It models the brake's hydraulics itself, so
    "no ABS" keeps it and bypasses the relay (``enabled = false``, MathWorks' ctrl = 0)."""

    MODEL = "BangBangABS"
    HAS_MODULATING = True
    SWITCH_OFF = {"enabled": False}
    SWITCH_OFF_LABEL = "no ABS: relay bypassed, full pressure demand (MathWorks' ctrl = 0)"
    n = 2
    params: BangBangParams
    modulating: bool

    @classmethod
    def from_values(cls, values):
        return cls(BangBangParams.from_values(values), bool(values["modulating"]))

    def _state(self, x, d) -> BangBangState:
        return BangBangState(d, x[0], x[1])

    def _cap(self, u) -> float:
        return pressure_cap(u["Tb_driver"], self.modulating, self.params)

    def initial(self, u):
        start = BangBangState()
        return [start.y, start.P]

    def initial_discrete(self, u):
        return BangBangState().u

    def sample(self, t, x, u, d):
        return sample(self._state(x, d), u["v"], u["omega"], self.params).u

    def step(self, t, h, x, u, d=None):
        s = flow(self._state(x, d), h, self.params, self._cap(u))
        return [s.y, s.P]

    def derivatives(self, t, x, u, d=None):
        return list(rates(self._state(x, d), self.params, self._cap(u)))

    def held(self, x, u, d):
        T = torque(self._state(x, d), self.params)
        if self.modulating:
            return {"Tb_cmd": modulation.cap_by_driver(T, u["Tb_driver"]), "slip_ref": self.params.slip_d,
                    "active": T < u["Tb_driver"]}
        return {"Tb_cmd": T, "slip_ref": self.params.slip_d, "active": self.params.enabled}
