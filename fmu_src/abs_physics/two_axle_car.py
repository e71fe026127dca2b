"""TwoAxleCar: a planar four-wheel car braking while it steers (thesis Ch. 6.2's future work; DESIGN section 8).

ISO 8855: body x forward, y left, z up; yaw psi and yaw rate r positive turning left. Corners fl, fr, rl,
rr at (x_i, y_i) = (+-l_f or -l_r, +-t/2) from the centre of gravity. The body is a rigid plane with the
CG as reference point; each wheel's tire force (F_x, F_y in the wheel's own frame, the front wheels
steered by delta_i) is rotated into the body frame,

    F_bx,i = F_x,i cos(delta_i) - F_y,i sin(delta_i),     F_by,i = F_x,i sin(delta_i) + F_y,i cos(delta_i)

and (the sums over the four corners; F_a the aerodynamic drag at the CG)

    m (dv_x/dt - r v_y) = sum F_bx - F_a(v_x),   F_a = Ca v_x |v_x|            (eq. 4.2, 4.6, the whole car)
    m (dv_y/dt + r v_x) = sum F_by
    I_z dr/dt           = sum (x_i F_by,i - y_i F_bx,i) + sum M_z,i
    J_i domega_i/dt     = -R F_x,i - T_b,i - M_roll,i   (the quarter car's friction brake: it sticks at 0)
    dX/dt = v_x cos psi - v_y sin psi,   dY/dt = v_x sin psi + v_y cos psi,   dpsi/dt = r,   ds/dt = |v|

Loads: the moments of the ground forces about the CG, roll centres on the ground, the roll moment shared
between the axles by the front roll-stiffness share phi_f (quasi-static, Gillespie, Fundamentals of
Vehicle Dynamics, ch. 2 and 8):

    F_z,f = m g l_r / L - h S_x / L,   F_z,r = m g l_f / L + h S_x / L           (S_x = sum F_bx)
    F_z,fl/fr = F_z,f / 2 -+ phi_f h S_y / t_f,   F_z,rl/rr = F_z,r / 2 -+ (1 - phi_f) h S_y / t_r   (S_y = sum F_by)

each at least 0 (a wheel lifts off). Quasi-static, the loads read this step's tire forces, which read the
loads: an algebraic loop, as the quarter car's. With a load-transfer lag tau > 0 the loads read the sums
S_x, S_y through a first-order lag (two states) instead: no loop, at the price of a delay.

Steering: the road-wheel angle delta = delta_f + delta_sw / steering_ratio; the front wheels take it with
Ackermann geometry (``ackermann_angles``), the rear wheels none. Wheel-frame velocities of the wheel centres:

    V_x,i = v_x - r y_i,  V_y,i = v_y + r x_i;   v_x,i = V_x,i cos delta_i + V_y,i sin delta_i,
    v_y,i = -V_x,i sin delta_i + V_y,i cos delta_i

The FMU steps the body with RK4 on sub-steps of at most 1 ms and the wheels as the quarter car does
(``quarter_car.wheel_acceleration``: exact where a wheel reaches 0 and sticks); the reference engine
integrates ``derivatives`` with each wheel's lock as a mode (``events``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from .bounds import V0_MAX
from .errors import ParameterError, require_choice, require_range
from .model import MAX_SUBSTEPS, Event, Model
from .presets import CAR_PRESETS, DEFAULT_CAR_PRESET
from .quarter_car import rolling_coefficient, substep_count, wheel_acceleration, wheel_turns

CORNERS = ("fl", "fr", "rl", "rr")
#: the longest RK4 sub-step of ``step`` [s] (the quarter car's)
SUBSTEP = 1e-3
ROLLING_NONE, ROLLING_EQ_4_5 = 0, 1
#: state vector layout: body, path length, four wheel spins, the lagged force sums
VX, VY, R_, X_, Y_, PSI, S, W0, LX, LY = 0, 1, 2, 3, 4, 5, 6, 7, 11, 12
N_STATES = 13


@dataclass(frozen=True)
class CarParams:
    """The car's parameters (SI). l_f, l_r: CG to front and rear axle; t_f, t_r: track widths; phi_f: front
    share of the roll stiffness; J_f, J_r: spin inertia of a front and a rear wheel; Ca: drag F_a = Ca v|v|;
    rolling 0 none / 1 eq. 4.5 (a moment R f(v) F_z on each wheel); lag: load-transfer time constant
    (0: quasi-static); steering_ratio: steering wheel to road wheel; ackermann: 1 full Ackermann, 0 parallel."""

    m: float
    Iz: float
    lf: float
    lr: float
    h_cg: float
    track_f: float
    track_r: float
    roll_share_f: float
    J_f: float
    J_r: float
    R: float
    g: float
    Ca: float
    rolling: int
    f0: float
    fs: float
    K_mph: float
    load_transfer_lag: float
    steering_ratio: float
    ackermann: float

    def validated(self) -> "CarParams":
        for name in ("m", "Iz", "lf", "lr", "track_f", "track_r", "J_f", "J_r", "R", "g", "steering_ratio"):
            require_range(name, getattr(self, name), 0.0, None, lo_open=True)
        require_range("h_cg", self.h_cg, 0.0, None)
        require_range("roll_share_f", self.roll_share_f, 0.0, 1.0)
        require_range("Ca", self.Ca, 0.0, None)
        require_choice("rolling", self.rolling, (ROLLING_NONE, ROLLING_EQ_4_5))
        require_range("load_transfer_lag", self.load_transfer_lag, 0.0, None)
        require_range("ackermann", self.ackermann, 0.0, 1.0)
        return self

    @classmethod
    def from_values(cls, values: dict) -> "CarParams":
        return cls(**{f.name: values[f.name] for f in fields(cls)}).validated()

    @property
    def L(self) -> float:
        """Wheelbase [m]."""
        return self.lf + self.lr

    def corner(self, i: int) -> tuple[float, float]:
        """(x_i, y_i) of corner i (CORNERS order) from the CG [m]."""
        half = 0.5 * (self.track_f if i < 2 else self.track_r)
        return (self.lf if i < 2 else -self.lr), (half if i % 2 == 0 else -half)

    def wheel_inertia(self, i: int) -> float:
        return self.J_f if i < 2 else self.J_r


# ---------------------------------------------------------------- steering
def road_wheel_angle(delta_sw: float, delta_f: float, p: CarParams) -> float:
    """The mean front road-wheel angle delta = delta_f + delta_sw / steering_ratio [rad]."""
    return delta_f + delta_sw / p.steering_ratio


def ackermann_angles(delta: float, p: CarParams) -> tuple[float, float]:
    """(delta_fl, delta_fr): the front wheels' angles for a mean angle delta. Full Ackermann steers both
    about one point on the rear axle's line: tan delta_fl,fr = L tan delta / (L -+ (t_f/2) tan delta) (the
    inner wheel more); ``ackermann`` k blends it with parallel steering, delta_i = delta + k (full_i - delta)."""
    if delta == 0.0 or p.ackermann == 0.0:
        return delta, delta
    t, c = math.tan(delta), 0.5 * p.track_f
    L = p.L
    full_l, full_r = math.atan(L * t / (L - c * t)), math.atan(L * t / (L + c * t))
    k = p.ackermann
    return delta + k * (full_l - delta), delta + k * (full_r - delta)


def ackermann_slopes(delta: float, p: CarParams) -> tuple[float, float]:
    """(d delta_fl / d delta, d delta_fr / d delta) of ``ackermann_angles``."""
    if p.ackermann == 0.0:
        return 1.0, 1.0
    t, c, L = math.tan(delta), 0.5 * p.track_f, p.L
    slopes = []
    for side in (1.0, -1.0):
        den = L - side * c * t
        q = L * t / den
        d_full = (L * L / (den * den)) * (1.0 + t * t) / (1.0 + q * q)  # d atan(q) / d delta
        slopes.append(1.0 + p.ackermann * (d_full - 1.0))
    return slopes[0], slopes[1]


def wheel_angles(u, p: CarParams) -> tuple[float, float, float, float]:
    """The four road-wheel angles [rad] (CORNERS order) at the inputs u."""
    fl, fr = ackermann_angles(road_wheel_angle(u["delta_sw"], u["delta_f"], p), p)
    return fl, fr, 0.0, 0.0


# -------------------------------------------------------------- kinematics
def wheel_velocity(vx: float, vy: float, r: float, i: int, delta_i: float, p: CarParams) -> tuple[float, float]:
    """(v_x,i, v_y,i): the velocity of wheel i's centre in its own (steered) frame [m/s]."""
    x_i, y_i = p.corner(i)
    Vx, Vy = vx - r * y_i, vy + r * x_i
    c, s = math.cos(delta_i), math.sin(delta_i)
    return Vx * c + Vy * s, -Vx * s + Vy * c


def contact_position(X: float, Y: float, psi: float, i: int, p: CarParams) -> tuple[float, float]:
    """(X_i, Y_i): where wheel i touches the road, in the ground frame [m]."""
    x_i, y_i = p.corner(i)
    c, s = math.cos(psi), math.sin(psi)
    return X + x_i * c - y_i * s, Y + x_i * s + y_i * c


# ------------------------------------------------------------------ forces
def body_forces(u, deltas, p: CarParams) -> tuple[float, float, float]:
    """(S_x, S_y, M): the tire forces' sums in the body frame [N] and their yaw moment about the CG with
    the aligning torques [N m]."""
    sx = sy = moment = 0.0
    for i, corner in enumerate(CORNERS):
        fx, fy = u["Fx_" + corner], u["Fy_" + corner]
        c, s = math.cos(deltas[i]), math.sin(deltas[i])
        bx, by = fx * c - fy * s, fx * s + fy * c
        x_i, y_i = p.corner(i)
        sx += bx
        sy += by
        moment += x_i * by - y_i * bx + u["Mz_" + corner]
    return sx, sy, moment


def drag_force(vx: float, p: CarParams) -> float:
    """F_a = Ca v_x |v_x| [N] (eq. 4.6 for the whole car: Ca = rho/2 C_d A_f)."""
    return p.Ca * vx * abs(vx)


def normal_loads(sx: float, sy: float, p: CarParams) -> tuple[float, float, float, float]:
    """F_z of the four wheels [N] (CORNERS order) from the ground forces' sums (module docstring)."""
    L = p.L
    front = p.m * p.g * p.lr / L - p.h_cg * sx / L
    rear = p.m * p.g * p.lf / L + p.h_cg * sx / L
    d_f = p.roll_share_f * p.h_cg * sy / p.track_f
    d_r = (1.0 - p.roll_share_f) * p.h_cg * sy / p.track_r
    return (max(0.5 * front - d_f, 0.0), max(0.5 * front + d_f, 0.0),
            max(0.5 * rear - d_r, 0.0), max(0.5 * rear + d_r, 0.0))


def load_slopes(p: CarParams) -> tuple[tuple[float, float], ...]:
    """(d F_z,i / d S_x, d F_z,i / d S_y) for each wheel while it is on the ground (``normal_loads``)."""
    L = p.L
    kx = 0.5 * p.h_cg / L
    k_f = p.roll_share_f * p.h_cg / p.track_f
    k_r = (1.0 - p.roll_share_f) * p.h_cg / p.track_r
    return ((-kx, -k_f), (-kx, k_f), (kx, -k_r), (kx, k_r))


def rolling_moment(v_wheel: float, Fz: float, p: CarParams) -> float:
    """M_roll = R f(v) F_z on a wheel (eq. 4.5, ``quarter_car.rolling_coefficient``), or 0."""
    if p.rolling == ROLLING_EQ_4_5:
        return p.R * rolling_coefficient(abs(v_wheel), p.f0, p.fs, p.K_mph) * Fz
    return 0.0


# --------------------------------------------------------------- the body
def body_rates(x, sx: float, sy: float, moment: float, p: CarParams) -> tuple[float, ...]:
    """d/dt of (v_x, v_y, r, X, Y, psi, s) at the state x with the force sums held. No stop rule, unlike the
    quarter car's: a spinning car slides sideways and backwards (v_x <= 0 while it still moves), and the
    tires' own speed floor v_eps makes their forces vanish as the car comes to rest, so it does not reverse."""
    vx, vy, r, psi = x[VX], x[VY], x[R_], x[PSI]
    c, s = math.cos(psi), math.sin(psi)
    return ((sx - drag_force(vx, p)) / p.m + r * vy, sy / p.m - r * vx, moment / p.Iz,
            vx * c - vy * s, vx * s + vy * c, r, math.hypot(vx, vy))


@dataclass(frozen=True)
class TwoAxleCar(Model):
    """The four-wheel car: the state of the module docstring (``VX`` ... ``LY``); discrete state d = which
    wheels are locked (a 4-tuple of booleans), for the reference engine's modes."""

    MODEL = "TwoAxleCar"
    ROLE = "vehicle"
    PRESET_TABLE = CAR_PRESETS
    PRESETS = {name: preset.values for name, preset in CAR_PRESETS.items()}
    DEFAULT_PRESET = DEFAULT_CAR_PRESET
    DEFAULTS = {"v0": 20.0, "vy0": 0.0, "yaw_rate0": 0.0, "X0": 0.0, "Y0": 0.0, "psi0": 0.0, "load_transfer_lag": 0.0}
    n = N_STATES
    car: CarParams
    v0: float
    vy0: float
    yaw_rate0: float
    X0: float
    Y0: float
    psi0: float

    @classmethod
    def from_values(cls, values):
        return cls(CarParams.from_values(values), require_range("v0", values["v0"], 0.0, V0_MAX),
                   float(values["vy0"]), float(values["yaw_rate0"]), float(values["X0"]), float(values["Y0"]),
                   float(values["psi0"]))

    def wheel_model(self, corner: str) -> dict:
        """What a model of one wheel needs (a friction estimator's): J, R, eq. 4.5's rolling coefficients (0
        without it), and its load F_z = Fn - load_transfer a_x in straight braking (``normal_loads`` at S_y = 0,
        linear in S_x = m a_x: ``load_slopes``)."""
        p, i = self.car, CORNERS.index(corner)
        rolling = (p.f0, p.fs) if p.rolling == ROLLING_EQ_4_5 else (0.0, 0.0)
        return {"J": p.wheel_inertia(i), "R": p.R, "f0": rolling[0], "fs": rolling[1], "K_mph": p.K_mph,
                "Fn": normal_loads(0.0, 0.0, p)[i], "load_transfer": -load_slopes(p)[i][0] * p.m}

    # ------------------------------------------------------------ start
    def initial(self, u):
        """At v0 (with vy0 and yaw_rate0) at (X0, Y0, psi0), every wheel rolling freely at its centre's
        speed, the lagged loads at the start inputs' (no transient from the lag)."""
        p = self.car
        x = [0.0] * N_STATES
        x[VX], x[VY], x[R_], x[X_], x[Y_], x[PSI] = self.v0, self.vy0, self.yaw_rate0, self.X0, self.Y0, self.psi0
        deltas = wheel_angles(u, p)
        for i in range(4):
            x[W0 + i] = max(wheel_velocity(self.v0, self.vy0, self.yaw_rate0, i, deltas[i], p)[0], 0.0) / p.R
        x[LX], x[LY], _ = body_forces(u, deltas, p)
        return x

    def initial_discrete(self, u):
        x = self.initial(u)
        loads, deltas = self._loads(x, u)[:2]
        return tuple(x[W0 + i] == 0.0 and not wheel_turns(0.0, *self._wheel_torques(x, u, loads, deltas, i))
                     for i in range(4))

    # ------------------------------------------------------------ outputs
    def _loads(self, x, u):
        """(the four F_z, the wheel angles, S_x, S_y, M) at state x and inputs u."""
        p = self.car
        deltas = wheel_angles(u, p)
        sx, sy, moment = body_forces(u, deltas, p)
        if p.load_transfer_lag > 0.0:
            loads = normal_loads(x[LX], x[LY], p)
        else:
            loads = normal_loads(sx, sy, p)
        return loads, deltas, sx, sy, moment

    def outputs(self, t, x, u, d=None):
        p = self.car
        loads, deltas, sx, sy, _ = self._loads(x, u)
        vx, vy, r, X, Y, psi = x[VX], x[VY], x[R_], x[X_], x[Y_], x[PSI]
        out = {"v": math.hypot(vx, vy), "vx": vx, "vy": vy, "r": r, "X": X, "Y": Y, "psi": psi,
               "ax": (sx - drag_force(vx, p)) / p.m, "ay": sy / p.m,
               "beta": math.atan2(vy, vx) if (vx or vy) else 0.0, "distance": x[S]}
        for i, corner in enumerate(CORNERS):
            wx, wy = wheel_velocity(vx, vy, r, i, deltas[i], p)
            cx, cy = contact_position(X, Y, psi, i, p)
            out["vx_" + corner], out["vy_" + corner] = wx, wy
            out["omega_" + corner] = max(x[W0 + i], 0.0)
            out["Fz_" + corner] = loads[i]
            out["X_" + corner], out["Y_" + corner] = cx, cy
            out["delta_" + corner] = deltas[i]
        return out

    def partials(self, t, x, u, d=None, outputs=None):
        """The slopes of the outputs that read inputs directly: F_z,i and a_x, a_y in the tire forces and
        the steering (through each force's rotation into the body frame), the front wheels' v_x,i, v_y,i
        and delta_i in the steering; every other output is a state (or, at the rear, unsteered)."""
        p = self.car
        delta = road_wheel_angle(u["delta_sw"], u["delta_f"], p)
        slopes_delta = (*ackermann_slopes(delta, p), 0.0, 0.0)  # d delta_i / d delta
        deltas = wheel_angles(u, p)
        loads = [outputs["Fz_" + c] for c in CORNERS] if outputs is not None else self._loads(x, u)[0]
        d_sums = {}  # input -> (d S_x / d input, d S_y / d input)
        dsx_delta = dsy_delta = 0.0
        for j, corner in enumerate(CORNERS):
            c, s = math.cos(deltas[j]), math.sin(deltas[j])
            fx, fy = u["Fx_" + corner], u["Fy_" + corner]
            d_sums["Fx_" + corner] = (c, s)
            d_sums["Fy_" + corner] = (-s, c)
            # d/d delta_j of (F_x c - F_y s, F_x s + F_y c) = (-F_by,j, F_bx,j)
            dsx_delta -= (fx * s + fy * c) * slopes_delta[j]
            dsy_delta += (fx * c - fy * s) * slopes_delta[j]
        d_sums["delta_f"] = (dsx_delta, dsy_delta)
        d_sums["delta_sw"] = (dsx_delta / p.steering_ratio, dsy_delta / p.steering_ratio)
        result = {"ax": {k: v[0] / p.m for k, v in d_sums.items()}, "ay": {k: v[1] / p.m for k, v in d_sums.items()}}
        quasi_static = p.load_transfer_lag == 0.0
        for i, (kx, ky) in enumerate(load_slopes(p)):
            moves = quasi_static and loads[i] > 0.0  # a lifted wheel's load stays at 0; a lagged one is a state
            result["Fz_" + CORNERS[i]] = {k: (kx * v[0] + ky * v[1]) if moves else 0.0 for k, v in d_sums.items()}
        for i, corner in enumerate(CORNERS[:2]):
            wx, wy = wheel_velocity(x[VX], x[VY], x[R_], i, deltas[i], p)
            k = slopes_delta[i]
            # d/d delta_i of (V_x c + V_y s, -V_x s + V_y c) = (v_y,i, -v_x,i)
            for name, slope in (("vx_", wy * k), ("vy_", -wx * k), ("delta_", k)):
                result[name + corner] = {"delta_f": slope, "delta_sw": slope / p.steering_ratio}
        return result

    # -------------------------------------------------------------- wheels
    def _wheel_torques(self, x, u, loads, deltas, i: int) -> tuple[float, float]:
        """(tire torque -R F_x, resisting torque T_b + M_roll) on wheel i, with the body's velocities from
        x (v_x, v_y, r first), the loads and wheel angles of ``_loads``."""
        p = self.car
        corner = CORNERS[i]
        v_wheel = wheel_velocity(x[VX], x[VY], x[R_], i, deltas[i], p)[0]
        return -p.R * u["Fx_" + corner], u["Tb_" + corner] + rolling_moment(v_wheel, loads[i], p)

    # ------------------------------------------------------------ dynamics
    def derivatives(self, t, x, u, d=None):
        p = self.car
        loads, deltas, sx, sy, moment = self._loads(x, u)
        dx = [0.0] * N_STATES
        dx[VX:S + 1] = body_rates(x, sx, sy, moment, p)
        for i in range(4):
            if d is not None and d[i]:
                continue
            tire, resist = self._wheel_torques(x, u, loads, deltas, i)
            dx[W0 + i] = (tire - resist) / p.wheel_inertia(i)
        if p.load_transfer_lag > 0.0:
            dx[LX] = (sx - x[LX]) / p.load_transfer_lag
            dx[LY] = (sy - x[LY]) / p.load_transfer_lag
        return dx

    def substeps(self, h):
        return substep_count(h)

    def step(self, t, h, x, u, d=None):
        """RK4 for the body on sub-steps of at most 1 ms with the inputs held (the loads, and so the rolling
        moments, at each sub-step's state); each wheel as the quarter car's (its rolling moment at the
        sub-step's mid-point, ``quarter_car.wheel_acceleration``); the lagged sums by the exact solution of
        their linear lag."""
        n = substep_count(h)
        if n > MAX_SUBSTEPS:
            raise ParameterError("communicationStepSize", h, f"(0, {MAX_SUBSTEPS * SUBSTEP:g}] s",
                                 f"{n:.3g} sub-steps of {SUBSTEP:g} s: at most {MAX_SUBSTEPS} per step")
        n = int(n)
        dt = h / n
        p = self.car
        x = list(x)
        loads, deltas, sx, sy, moment = self._loads(x, u)
        for _ in range(n):
            body = _rk4_body(x, sx, sy, moment, dt, p)
            mid = [0.5 * (a + b) for a, b in zip(x[:3], body[:3])]  # v_x, v_y, r halfway through
            for i in range(4):
                tire, resist = self._wheel_torques(mid, u, loads, deltas, i)
                w = x[W0 + i]
                x[W0 + i] = max(w + dt * wheel_acceleration(w, tire, resist, p.wheel_inertia(i)), 0.0)
            x[VX:S + 1] = body
        if p.load_transfer_lag > 0.0:
            keep = math.exp(-h / p.load_transfer_lag)
            x[LX] = sx + (x[LX] - sx) * keep
            x[LY] = sy + (x[LY] - sy) * keep
        return x

    def events(self):
        """Wheel i locks where omega_i falls to 0 and the brake holds it; it turns again where the tire
        torque outgrows the brake's (the quarter car's two rules, per wheel)."""
        events = []
        for i, corner in enumerate(CORNERS):
            def lock(t, x, u, d, i=i):
                return 1.0 if d[i] else x[W0 + i]

            def on_lock(t, x, u, d, i=i):
                x = list(x)
                x[W0 + i] = 0.0
                loads, deltas = self._loads(x, u)[:2]
                held = not wheel_turns(0.0, *self._wheel_torques(x, u, loads, deltas, i))
                return x, d[:i] + (held,) + d[i + 1:]

            def unlock(t, x, u, d, i=i):
                if not d[i]:
                    return -1.0
                tire, resist = self._wheel_torques(x, u, *self._loads(x, u)[:2], i)
                return tire - resist

            def on_unlock(t, x, u, d, i=i):
                return x, d[:i] + (False,) + d[i + 1:]

            events += [Event(f"wheel {corner} locks", lock, -1, on_lock),
                       Event(f"wheel {corner} turns", unlock, 1, on_unlock)]
        return events


def _rk4_body(x, sx: float, sy: float, moment: float, dt: float, p: CarParams) -> list[float]:
    """(v_x, v_y, r, X, Y, psi, s) after dt by RK4 with the force sums held."""
    base = list(x[VX:S + 1])

    def rates(state):
        full = list(x)
        full[VX:S + 1] = state
        return body_rates(full, sx, sy, moment, p)

    k1 = rates(base)
    k2 = rates([b + 0.5 * dt * k for b, k in zip(base, k1)])
    k3 = rates([b + 0.5 * dt * k for b, k in zip(base, k2)])
    k4 = rates([b + dt * k for b, k in zip(base, k3)])
    return [b + dt * (a1 + 2.0 * a2 + 2.0 * a3 + a4) / 6.0 for b, a1, a2, a3, a4 in zip(base, k1, k2, k3, k4)]


#: the lag a fresh TwoAxleCarLagged has [s]: about the pitch and roll modes' settling of a passenger car
#: (body modes near 1.5 Hz, damped ~0.3: a time constant of the order of 0.05 s)
DEFAULT_LAG = 0.05


@dataclass(frozen=True)
class TwoAxleCarLagged(TwoAxleCar):
    """TwoAxleCar whose loads follow the tire forces through the first-order lag only (load_transfer_lag > 0):
    its FMU declares no feedthrough from the forces to the loads, so the tires and the car form no algebraic
    loop. The same equations; the lag must be > 0."""

    MODEL = "TwoAxleCarLagged"
    DEFAULTS = {**TwoAxleCar.DEFAULTS, "load_transfer_lag": DEFAULT_LAG}

    @classmethod
    def from_values(cls, values):
        require_range("load_transfer_lag", values["load_transfer_lag"], 0.0, None, lo_open=True,
                      why="TwoAxleCarLagged's loads are the lag's state; TwoAxleCar has the quasi-static ones")
        return super().from_values(values)
