"""Quarter car: body speed v, wheel speed omega, distance x (Ch. III.5, IV.2, V.2).

ISO 8855 signs: F_x is the tire force on the car, negative when braking.

    m dv/dt     = F_x - F_a(v)                                   (eq. 4.2 / 5.1)
    J domega/dt = -R F_x - T_resist,  T_resist = T_b + M_roll    (eq. 4.1 / 5.1)
    F_z         = c m g - s m_eq a_x,   a_x = dv/dt             (eq. 4.8, s = +1 front, -1 rear, 0 none)

c is the share of the body's weight on this wheel: 1 for a quarter car, which carries its own
weight; MathWorks' ABS example brakes its whole vehicle mass m with one wheel carrying m g / 4.

The brake is a friction device. T_b and the rolling-resistance moment M_roll
oppose the wheel's rotation and cannot reverse it: at omega = 0 the wheel
sticks while T_resist can hold the tire torque -R F_x, and turns again when
the tire torque exceeds it. So omega never goes negative and a locked wheel
neither chatters across zero nor divides by zero. Likewise the body speed does
not go below zero: the tire force is friction too.

The three variants of the thesis differ only in parameters (``presets``):
drag F_a = Ca v|v| (the code's Ca = 0.25 C_d A_f, erratum 3), the rolling term
(erratum 4), and load transfer (erratum 5).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from .bounds import V0_MAX
from .errors import ParameterError, require_choice, require_range
from .model import MAX_SUBSTEPS, Event, Model
from .presets import DEFAULT_QUARTER_CAR_PRESET, QUARTER_CAR_PRESETS

#: the longest RK4 sub-step of ``step`` [s]
SUBSTEP = 1e-3

ROLLING_NONE, ROLLING_EQ_4_5, ROLLING_AS_CODED = 0, 1, 2
AXLE_NONE, AXLE_FRONT, AXLE_REAR = 0, 1, -1


@dataclass(frozen=True)
class QuarterCarParams:
    """m [kg] (eq. 4.4), J [kg m^2] (eq. 4.3), R [m], g [m/s^2], Ca [N s^2/m^2] drag, rolling model,
    f0 [1], fs [1], K_mph [mph per m/s] (eq. 4.5), m_eq [kg] load-transfer mass, axle (+1/-1/0),
    load_share [1] of m g on the wheel."""

    m: float
    J: float
    R: float
    g: float
    Ca: float
    rolling: int
    f0: float
    fs: float
    K_mph: float
    m_eq: float
    axle: int
    load_share: float = 1.0

    def validated(self) -> "QuarterCarParams":
        require_range("m", self.m, 0.0, None, lo_open=True)
        require_range("J", self.J, 0.0, None, lo_open=True)
        require_range("R", self.R, 0.0, None, lo_open=True)
        require_range("g", self.g, 0.0, None, lo_open=True)
        require_range("Ca", self.Ca, 0.0, None)
        require_choice("rolling", self.rolling, (ROLLING_NONE, ROLLING_EQ_4_5, ROLLING_AS_CODED))
        require_range("f0", self.f0, 0.0, None)
        require_range("fs", self.fs, 0.0, None)
        require_range("K_mph", self.K_mph, 0.0, None)
        require_range("m_eq", self.m_eq, 0.0, self.m, hi_open=True, why="must stay below the mass m")
        require_choice("axle", self.axle, (AXLE_NONE, AXLE_FRONT, AXLE_REAR))
        require_range("load_share", self.load_share, 0.0, 1.0, lo_open=True)
        return self

    def as_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def from_values(cls, values: dict) -> "QuarterCarParams":
        """The validated parameters from a dict of (at least) their names."""
        return cls(**{f.name: values[f.name] for f in fields(cls)}).validated()


def drag_force(v: float, p: QuarterCarParams) -> float:
    """Aerodynamic drag F_a = Ca v |v| [N] (eq. 4.6 with Ca = rho/2 C_d A_f share)."""
    return p.Ca * v * abs(v)


def body_acceleration(Fx: float, v: float, p: QuarterCarParams) -> float:
    """dv/dt = (F_x - F_a) / m [m/s^2] (eq. 4.2 / 5.1)."""
    return (Fx - drag_force(v, p)) / p.m


def normal_load(ax: float, p: QuarterCarParams) -> float:
    """F_z = c m g - s m_eq a_x [N] (eq. 4.8 with the sign of the axle), never below 0."""
    return max(p.load_share * p.m * p.g - p.axle * p.m_eq * ax, 0.0)


def coupled_normal_load(mu: float, v: float, p: QuarterCarParams) -> float:
    """F_z that satisfies F_z = m g - s m_eq a_x with F_x = mu F_z: the load-transfer loop solved.

    This is eq. 4.11's rearrangement (the thesis's Appendix C codes it for a front wheel).
    """
    weight = p.load_share * p.m * p.g
    return max((weight + p.axle * p.m_eq * drag_force(v, p) / p.m) / (1.0 + p.axle * p.m_eq * mu / p.m), 0.0)


def rolling_coefficient(speed: float, f0: float, fs: float, K_mph: float) -> float:
    """The rolling-resistance coefficient f = f0 + 3.24 fs (K_mph v / 100)^2.5 of eq. 4.5 at speed v >= 0."""
    return f0 + 3.24 * fs * (K_mph * speed / 100.0) ** 2.5


def rolling_moment(v: float, Fz: float, p: QuarterCarParams) -> float:
    """Rolling-resistance moment on the wheel [N m], opposing rotation.

    eq. 4.5 : R (f0 + 3.24 fs (K_mph v / 100)^2.5) F_z, applied as a moment on the wheel: the car
              feels it through the tire force (eq. 4.9/4.10 put it on both with opposite signs).
    as coded: R (f0 + 3.24 fs (K_mph v)^2.5) N m, Appendix C (no /100, no F_z; erratum 4).
    """
    speed = abs(v)
    if p.rolling == ROLLING_EQ_4_5:
        return p.R * rolling_coefficient(speed, p.f0, p.fs, p.K_mph) * Fz
    if p.rolling == ROLLING_AS_CODED:
        return p.R * (p.f0 + 3.24 * p.fs * (p.K_mph * speed) ** 2.5)
    return 0.0


def wheel_turns(omega: float, tire_torque: float, resist: float) -> bool:
    """The stick rule: a wheel turns while omega > 0, and a standing one (omega = 0) starts to turn only
    when the tire torque -R F_x exceeds the friction resist = T_b + M_roll >= 0 (eq. 4.1 / 5.1 with the
    brake as a friction device)."""
    return omega > 0.0 or tire_torque > resist


def body_stopped(v: float, Fx: float) -> bool:
    """The body-stop rule: a body at rest (v <= 0) stays at rest while the tire force does not push it
    forward (F_x <= 0): the tire force is friction too."""
    return v <= 0.0 and Fx <= 0.0


def wheel_acceleration(omega: float, tire_torque: float, resist: float, J: float) -> float:
    """domega/dt of a braked wheel; resist = T_b + M_roll >= 0 acts as friction.

    Turning (omega > 0): (T_tire - T_resist) / J. Standing (omega = 0): 0 while the
    friction holds (T_tire <= T_resist), else (T_tire - T_resist) / J (it unlocks).
    """
    if wheel_turns(omega, tire_torque, resist):
        return (tire_torque - resist) / J
    return 0.0


def load_transfer_partials(Fz: float, p: QuarterCarParams) -> dict:
    """The car's outputs' slopes in its inputs at the load F_z (``QuarterCar.partials``)."""
    return {"ax": {"Fx": 1.0 / p.m}, "Fz": {"Fx": -p.axle * p.m_eq / p.m if Fz > 0.0 else 0.0},
            "v": {}, "omega": {}, "x": {}}


@dataclass
class CarState:
    v: float
    omega: float
    x: float


def step(state: CarState, Fx: float, Tb: float, Fz: float, h: float, p: QuarterCarParams) -> CarState:
    """Advance the car over h with F_x, T_b and F_z held (a co-simulation step).

    The body is integrated with RK4 on sub-steps of at most 1 ms (only the drag
    is nonlinear). The wheel's torques are constant over a sub-step but for the
    rolling moment, taken at its mid-point, so omega moves linearly and the
    instant it reaches 0 is found exactly; there the friction rule decides
    between sticking and turning on.
    """
    n = substep_count(h)
    if n > MAX_SUBSTEPS:
        raise ParameterError("communicationStepSize", h, f"(0, {MAX_SUBSTEPS * SUBSTEP:g}] s",
                             f"{n:.3g} sub-steps of {SUBSTEP:g} s: at most {MAX_SUBSTEPS} per step")
    n = int(n)
    dt = h / n
    v, omega, x = state.v, state.omega, state.x
    tire_torque = -p.R * Fx
    for _ in range(n):
        v_new, x_new = _body_substep(v, x, Fx, dt, p)
        resist = Tb + rolling_moment(0.5 * (v + v_new), Fz, p)
        omega = max(omega + dt * wheel_acceleration(omega, tire_torque, resist, p.J), 0.0)
        v, x = v_new, x_new
    return CarState(v, omega, x)


def substep_count(h: float) -> float:
    """The number of RK4 sub-steps ``step`` takes over h: ceil(h / SUBSTEP), at least 1 (a float, so
    that an absurd h can be refused before it is counted out)."""
    return float(max(1, math.ceil(h / SUBSTEP - 1e-9))) if h < 1e15 else h / SUBSTEP


def _body_substep(v: float, x: float, Fx: float, dt: float, p: QuarterCarParams) -> tuple[float, float]:
    """RK4 for (x, v) with v kept >= 0: a body that stops within the step stays stopped."""
    if body_stopped(v, Fx):
        return 0.0, x
    k1 = body_acceleration(Fx, v, p)
    k2 = body_acceleration(Fx, v + 0.5 * dt * k1, p)
    k3 = body_acceleration(Fx, v + 0.5 * dt * k2, p)
    k4 = body_acceleration(Fx, v + dt * k3, p)
    v_new = v + dt * (k1 + 2 * k2 + 2 * k3 + k4) / 6.0
    if v_new >= 0.0:
        x_new = x + dt * (v + 2 * (v + 0.5 * dt * k1) + 2 * (v + 0.5 * dt * k2) + (v + dt * k3)) / 6.0
        return v_new, x_new
    # Stops inside the sub-step: under (nearly) constant deceleration it covers v^2 / (2 |a|).
    return 0.0, x + v * v / (2.0 * abs(k1))


@dataclass(frozen=True)
class QuarterCar(Model):
    """The quarter car: state x = [distance, v, omega]; discrete state d = the wheel is locked.

    The FMU steps with ``step`` (RK4 sub-steps, the stick rule inside each); the reference integrates
    ``derivatives`` with the wheel's lock as a mode that ``events`` switch, by the same two rules
    (``wheel_turns``, ``body_stopped``). ``step`` finds the stick itself and never reads d.
    """

    MODEL = "QuarterCar"
    ROLE = "vehicle"
    PRESETS = {name: preset.values for name, preset in QUARTER_CAR_PRESETS.items()}
    DEFAULT_PRESET = DEFAULT_QUARTER_CAR_PRESET
    n = 3
    car: QuarterCarParams
    v0: float
    slip0: float

    @classmethod
    def from_values(cls, values):
        return cls(QuarterCarParams.from_values(values), require_range("v0", values["v0"], 0.0, V0_MAX),
                   require_range("slip0", values["slip0"], 0.0, 1.0))

    def wheel_model(self, corner=None) -> dict:
        """What a model of this wheel needs (a friction estimator's): J, R, eq. 4.5's rolling coefficients (0
        without eq. 4.5), and the load F_z = Fn - load_transfer a_x of eq. 4.8 (``normal_load``)."""
        p = self.car
        rolling = (p.f0, p.fs) if p.rolling == ROLLING_EQ_4_5 else (0.0, 0.0)
        return {"J": p.J, "R": p.R, "f0": rolling[0], "fs": rolling[1], "K_mph": p.K_mph,
                "Fn": normal_load(0.0, p), "load_transfer": p.axle * p.m_eq}

    def initial(self, u):
        """At rest on the road, at v0, the wheel at omega0 = (1 - slip0) v0 / R."""
        return [0.0, self.v0, (1.0 - self.slip0) * self.v0 / self.car.R]

    def initial_discrete(self, u):
        """Locked: the wheel starts at omega = 0 and the brake holds it."""
        x = self.initial(u)
        return x[2] == 0.0 and not wheel_turns(0.0, *self.torques(x, u))

    def outputs(self, t, x, u, d=None):
        ax, Fz = self._acceleration_and_load(x, u)
        return {"x": x[0], "v": x[1], "omega": max(x[2], 0.0), "ax": ax, "Fz": Fz}

    def partials(self, t, x, u, d=None, outputs=None):
        """d a_x / d F_x = 1/m (eq. 4.2) and d F_z / d F_x = -s m_eq / m (eq. 4.8's load transfer; 0 where
        F_z is held at 0, a wheel lifted off); v, omega and x are states."""
        fz = outputs["Fz"] if outputs is not None else self._acceleration_and_load(x, u)[1]
        return load_transfer_partials(fz, self.car)

    def _acceleration_and_load(self, x, u) -> tuple[float, float]:
        """(a_x, F_z) at this state and tire force: eq. 4.2 and the load transfer of eq. 4.8, once."""
        ax = body_acceleration(u["Fx"], x[1], self.car)
        return ax, normal_load(ax, self.car)

    def torques(self, x, u) -> tuple[float, float]:
        """(tire torque -R F_x, resisting torque T_b + M_roll) on the wheel, M_roll at this speed and load."""
        _, Fz = self._acceleration_and_load(x, u)
        return -self.car.R * u["Fx"], u["Tb"] + rolling_moment(x[1], Fz, self.car)

    def derivatives(self, t, x, u, d=None):
        tire, resist = self.torques(x, u)
        dv = 0.0 if body_stopped(x[1], u["Fx"]) else body_acceleration(u["Fx"], x[1], self.car)
        domega = 0.0 if d else (tire - resist) / self.car.J
        return [x[1], dv, domega]

    def step(self, t, h, x, u, d=None):
        _, Fz = self._acceleration_and_load(x, u)
        s = step(CarState(x[1], x[2], x[0]), u["Fx"], u["Tb"], Fz, h, self.car)
        return [s.x, s.v, s.omega]

    def substeps(self, h):
        return substep_count(h)

    def events(self):
        """The wheel locks where omega falls to 0 and the brake holds it; it turns again where the tire
        torque outgrows the brake's."""

        def lock(t, x, u, d):
            return 1.0 if d else x[2]

        def on_lock(t, x, u, d):
            x = [x[0], x[1], 0.0]
            return x, not wheel_turns(0.0, *self.torques(x, u))

        def unlock(t, x, u, d):
            if not d:
                return -1.0
            tire, resist = self.torques(x, u)
            return tire - resist

        def on_unlock(t, x, u, d):
            return x, False

        return [Event("wheel locks", lock, -1, on_lock), Event("wheel turns", unlock, 1, on_unlock)]
