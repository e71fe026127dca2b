"""A production-style ABS: the phase logic of Bosch's control cycle, on wheel speed alone.

What production ABS measures is the wheel speed. From it this controller forms

    a_w   = R (omega_k - omega_k-1) / T_s            the wheel's circumferential acceleration,
                                                     low-pass filtered with time constant tau_f
    v_ref = max(R omega, v_ref - 1.2 d T_s)          a vehicle reference speed: the wheel speed, but
                                                     falling no faster than the car decelerates,
    d     = (peak_1 - peak_2) / (t_2 - t_1)          estimated from successive maxima of the wheel's
                                                     rim speed (each time it has spun up again after
                                                     a dump, it is close to the car's speed), within
                                                     [0.3, a_ref]; a_ref until two maxima are seen
    slip  = (v_ref - R omega) / v_ref

and drives the five valve states of the hydraulic modulator (BrakeActuator in valve mode) through
the cycle of the Bosch Automotive Handbook's "braking-control cycle" (thesis section 2.3 names the
same five outputs and calls the scheme "phase plane"):

    phase   valve        leaves when
    BUILD   +2 fast      a_w < -a          the wheel starts to decelerate hard: hold
    HOLD1    0           slip > lambda_1   slip threshold: the wheel is past the peak, dump
                                           (from any building or holding phase)
    DUMP    -2 fast      a_w > -a          deceleration has fallen back: hold
    HOLD2    0           a_w > +A          strong re-acceleration (high mu): build fast
                         or a_w < +a       re-acceleration over: re-apply slowly -- but only
                                           once the wheel has re-accelerated past +a (or its slip
                                           is back under 0.3 lambda_1) since the dump; until then
                                           dump slowly (-1): on low mu the wheel needs more
                                           pressure taken off to spin up
    FAST    +2           a_w < +A          then HOLD3
    HOLD3    0           a_w < +a          then SLOW
    SLOW    +1 slow      a_w < -a          the wheel decelerates again: DUMP (a new cycle)

The stepped, slower re-apply of SLOW is what keeps the wheel near the peak for longer on high
friction. Below v_off, or while the driver is not braking, the controller lets the driver's
pressure through (+2, which the modulator caps at the driver's pressure). The thresholds are
parameters; the defaults are this project's tuning for the quarter car (a = 15 m/s^2, A = 40
m/s^2 for +A, a = 8 m/s^2 for +a, lambda_1 = 0.12): the Handbook describes the cycle, not numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from .controller import Sampled, require_sample_period
from .errors import ParameterError, require_range

BUILD, HOLD1, DUMP, HOLD2, FAST, HOLD3, SLOW = range(7)
VALVE = {BUILD: 2, HOLD1: 0, DUMP: -2, HOLD2: 0, FAST: 2, HOLD3: 0, SLOW: 1}


@dataclass(frozen=True)
class RuleParams:
    Ts: float
    a_minus: float   # m/s^2, -a (given as its magnitude)
    a_plus: float    # m/s^2, +a
    A_plus: float    # m/s^2, +A
    slip_1: float    # lambda_1
    a_ref: float     # m/s^2, how fast the reference speed may fall
    tau_f: float     # s, filter of the wheel acceleration
    v_off: float     # m/s, below this the driver's pressure passes
    R: float

    def validated(self) -> "RuleParams":
        require_sample_period(self.Ts)
        require_range("a_minus", self.a_minus, 0.0, None, lo_open=True)
        require_range("a_plus", self.a_plus, 0.0, None, lo_open=True)
        if not (math.isfinite(self.A_plus) and self.A_plus > self.a_plus):  # NaN fails every comparison
            raise ParameterError("A_plus", self.A_plus, f"(a_plus, inf) = ({self.a_plus:g}, inf)",
                                 "thresholds out of order: +A must exceed +a" if math.isfinite(self.A_plus)
                                 else "not a finite number")
        require_range("slip_1", self.slip_1, 0.0, 1.0, lo_open=True, hi_open=True)
        require_range("a_ref", self.a_ref, 0.0, None, lo_open=True)
        require_range("tau_f", self.tau_f, 0.0, None)
        require_range("v_off", self.v_off, 0.0, None)
        require_range("R", self.R, 0.0, None, lo_open=True)
        return self

    @classmethod
    def from_values(cls, values: dict) -> "RuleParams":
        return cls(**{f.name: float(values[f.name]) for f in fields(cls)}).validated()


@dataclass(frozen=True)
class RuleState:
    phase: int = BUILD
    v_ref: float = 0.0
    omega_prev: float = math.nan
    a_wheel: float = 0.0
    decel: float = 0.0       # estimated vehicle deceleration d
    peak_speed: float = math.nan
    peak_time: float = math.nan
    time: float = 0.0
    spun_up: bool = False    # since the last dump the wheel re-accelerated past +a or its slip fell back
    valve: int = 2
    slip: float = 0.0
    active: bool = False


def initial(omega: float, p: RuleParams) -> RuleState:
    return RuleState(BUILD, p.R * omega, omega, decel=p.a_ref)


def sample(state: RuleState, omega: float, Tb_driver: float, p: RuleParams) -> RuleState:
    """One sample of the phase logic; returns the new state with the valve command to hold."""
    rim = p.R * omega
    previous = omega if math.isnan(state.omega_prev) else state.omega_prev
    raw = p.R * (omega - previous) / p.Ts
    weight = p.Ts / (p.tau_f + p.Ts)
    a_w = state.a_wheel + weight * (raw - state.a_wheel)
    time = state.time + p.Ts
    decel, peak_speed, peak_time = state.decel, state.peak_speed, state.peak_time
    if state.a_wheel > 0.0 >= a_w and state.slip < 0.5 * p.slip_1:  # the rim speed peaked: near the car's
        if not math.isnan(peak_time) and time - peak_time > 0.05 and rim < peak_speed:
            decel = min(max((peak_speed - rim) / (time - peak_time), 0.3), p.a_ref)
        peak_speed, peak_time = rim, time
    v_ref = max(rim, state.v_ref - 1.2 * decel * p.Ts)
    slip = (v_ref - rim) / v_ref if v_ref > 1e-6 else 0.0
    if Tb_driver <= 0.0 or v_ref < p.v_off:
        return RuleState(phase=BUILD, v_ref=v_ref, omega_prev=omega, a_wheel=a_w, decel=decel,
                         peak_speed=peak_speed, peak_time=peak_time, time=time, spun_up=state.spun_up,
                         valve=VALVE[BUILD], slip=slip, active=False)
    recovered = a_w > p.a_plus or slip < 0.3 * p.slip_1  # re-accelerating, or back near the reference
    spun_up = False if state.phase == DUMP else (state.spun_up or recovered)
    phase = _next_phase(state.phase, a_w, slip, spun_up, p)
    valve = -1 if (phase == HOLD2 and not spun_up and a_w < p.a_plus) else VALVE[phase]
    return RuleState(phase=phase, v_ref=v_ref, omega_prev=omega, a_wheel=a_w, decel=decel, peak_speed=peak_speed,
                     peak_time=peak_time, time=time, spun_up=spun_up, valve=valve, slip=slip,
                     active=state.active or phase != BUILD)


def _next_phase(phase: int, a_w: float, slip: float, spun_up: bool, p: RuleParams) -> int:
    if slip > p.slip_1 and phase in (BUILD, HOLD1, FAST, HOLD3, SLOW):
        return DUMP  # past the slip threshold while pressure is held or rising: dump
    if phase == BUILD:
        return HOLD1 if a_w < -p.a_minus else BUILD
    if phase == HOLD1:
        return SLOW if a_w > -p.a_minus and slip < 0.5 * p.slip_1 else HOLD1
    if phase == DUMP:
        return HOLD2 if a_w > -p.a_minus else DUMP
    if phase == HOLD2:
        if a_w > p.A_plus:
            return FAST
        if a_w < p.a_plus and spun_up:  # re-acceleration over: dump again if still past the threshold
            return DUMP if slip > p.slip_1 else SLOW
        return HOLD2  # (held, or slowly dumped until the wheel has spun up)
    if phase == FAST:
        return HOLD3 if a_w < p.A_plus else FAST
    if phase == HOLD3:
        return SLOW if a_w < p.a_plus else HOLD3
    return DUMP if a_w < -p.a_minus else SLOW  # SLOW


@dataclass(frozen=True)
class RuleBasedABS(Sampled):
    """The phase logic: d is its ``RuleState`` (started from the wheel speed); it reads omega and
    Tb_driver only and drives valves, so it has no modulating use of its own (the modulator caps)."""

    MODEL = "RuleBasedABS"
    params: RuleParams

    @classmethod
    def from_values(cls, values):
        return cls(RuleParams.from_values(values))

    def initial_discrete(self, u):
        return initial(u["omega"], self.params)

    def sample(self, t, x, u, d):
        return sample(d, u["omega"], u["Tb_driver"], self.params)

    def held(self, x, u, d):
        return {"valve": d.valve, "slip_ref": self.params.slip_1, "active": d.active, "phase": d.phase,
                "v_ref": d.v_ref}
