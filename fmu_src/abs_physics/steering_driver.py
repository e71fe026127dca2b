"""SteeringDriver: the driver's brake demand (``driver``'s profiles, reused) and a steering wheel angle.

Signs and frames are ISO 8855 (DESIGN section 8): earth X forward, Y left; yaw psi and the steering wheel
angle delta_sw positive turning left. The car's reference point (X, Y) is its centre of gravity.

Steering (``steering_mode``):

* open loop, a steering robot (ISO 7401-style inputs), exact at every t, no lag:
  ``constant`` delta_sw = A; ``step`` 0 before t0, a linear rise over ``sw_rise_time`` to A (0: a jump);
  ``sine`` delta_sw = A sin(2 pi f (t - t0)) for t0 <= t < t0 + n/f (``sw_periods`` n; 0: endless), else 0.
* closed loop (``path``): a single-point preview driver with the kinematic feed-forward of the path's
  curvature and a first-order neuromuscular lag (``steering_demand``, ``lag_step``).

The paths (``path``): a straight line, a circle of radius R (left for R > 0) starting tangentially at
the path's start pose, and the ISO 3888-1 double lane change (``dlc_lateral``), all anchored at the start
pose (``path_X0``, ``path_Y0``, ``path_psi0``). ``path_error`` is the signed distance of the car's reference
point from the path (left of the path positive), what the car metric ``lateral_deviation_m`` reads.

Brake demand: ``driver.breakpoints`` (step, ramp, Fig. 4.2, table), on the time (``brake_trigger = time``) or
on a brake clock that starts when the car's X first reaches ``X_brake`` (``position``): then every time of
the profile (t_start, the table's) counts from that instant.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from . import driver
from .errors import require_choice, require_range
from .model import Event, Model
from .tables import evaluate

STEERING_MODES = ("constant", "step", "sine", "path")
#: [s] the brake clock once the reference engine's event has seen X reach X_brake (a latch, see ``events``)
CLOCK_LATCH = 1e-12
PATHS = ("line", "circle", "iso3888-1")
BRAKE_TRIGGERS = ("time", "position")

# ---------------------------------------------------------------------------------------- open loop


def step_angle(t: float, amplitude: float, t_start: float, rise_time: float) -> float:
    """Step steer (ISO 7401:2011's step input): 0 before ``t_start``, then a linear rise over
    ``rise_time`` to ``amplitude`` (rise_time = 0: a jump, right-continuous)."""
    if t < t_start:
        return 0.0
    if rise_time > 0.0 and t < t_start + rise_time:
        return amplitude * (t - t_start) / rise_time
    return amplitude


def sine_angle(t: float, amplitude: float, frequency: float, t_start: float, periods: float) -> float:
    """Sinusoidal steer (ISO 7401:2011's sinusoidal input): A sin(2 pi f (t - t0)) from t0 on, for
    ``periods`` full periods (0: endless), 0 before and after."""
    if t < t_start:
        return 0.0
    phase = frequency * (t - t_start)
    if periods > 0.0 and phase >= periods:
        return 0.0
    return amplitude * math.sin(2.0 * math.pi * phase)


# ---------------------------------------------------------------------------------------- the paths

#: ISO 3888-1:2018 (double lane change) section lengths [m]: entry lane, transition, side lane,
#: transition, exit lane (the standard's exit lane is at least 15 m; the path runs straight on after it)
ISO3888_SECTIONS = (15.0, 30.0, 25.0, 25.0, 15.0)
#: ISO 3888-1's lateral offset [m] of the side lane's centreline from the entry lane's (left first)
ISO3888_OFFSET = 3.5
#: max |S''(u)| of the quintic smoothstep S (at u = (3 - sqrt 3)/6): the centreline's curvature bound
SMOOTHSTEP_MAX_CURVATURE = 10.0 / math.sqrt(3.0)


def smoothstep(u: float) -> tuple[float, float, float]:
    """The quintic smoothstep S(u) = 10u^3 - 15u^4 + 6u^5 on [0, 1] (clamped outside) with S' and S''.

    The lowest-degree polynomial with S(0) = 0, S(1) = 1 and S', S'' zero at both ends: a transition
    made of it joins the straight lanes with continuous heading and curvature (curvature 0 at every
    section boundary); |S''| <= 10/sqrt(3) bounds the curvature (``SMOOTHSTEP_MAX_CURVATURE``)."""
    if u <= 0.0:
        return 0.0, 0.0, 0.0
    if u >= 1.0:
        return 1.0, 0.0, 0.0
    return (u * u * u * (10.0 + u * (-15.0 + 6.0 * u)), 30.0 * u * u * (1.0 - u) ** 2,
            60.0 * u * (1.0 - u) * (1.0 - 2.0 * u))


def dlc_lateral(x: float, offset: float = ISO3888_OFFSET, sections=ISO3888_SECTIONS) -> tuple[float, float, float]:
    """The double lane change's smoothed centreline y(x) with dy/dx and d2y/dx2, x from the entry lane's
    start along the path's heading (ISO 3888-1 section lengths; the lanes are straight, each transition is
    the quintic ``smoothstep`` from one lane's centreline to the next). Straight at y = 0 before and after."""
    entry, up, side, down, _ = sections
    a, b = entry, entry + up
    c, e = b + side, b + side + down
    if x <= a or x >= e:
        return 0.0, 0.0, 0.0
    if x < b:
        s, s1, s2 = smoothstep((x - a) / up)
        return offset * s, offset * s1 / up, offset * s2 / (up * up)
    if x <= c:
        return offset, 0.0, 0.0
    s, s1, s2 = smoothstep((x - c) / down)
    return offset * (1.0 - s), -offset * s1 / down, -offset * s2 / (down * down)


def dlc_curvature_bound(offset: float = ISO3888_OFFSET, sections=ISO3888_SECTIONS) -> float:
    """The largest |curvature| of ``dlc_lateral``: |y''| / (1 + y'^2)^1.5 <= |y''| <= |A| 10/sqrt(3) / l^2
    over the shorter transition length l (25 m for ISO 3888-1: 0.0323 1/m, a 31 m radius)."""
    return abs(offset) * SMOOTHSTEP_MAX_CURVATURE / min(sections[1], sections[3]) ** 2


def iso3888_lanes(vehicle_width: float, offset: float = ISO3888_OFFSET, sections=ISO3888_SECTIONS):
    """The coned lanes of ISO 3888-1 as (x_from, x_to, centre y, width) in the path frame: entry lane
    1.1 b + 0.25, side lane 1.2 b + 0.25, exit lane 1.3 b + 0.25 wide (b the vehicle width), each centred
    on the centreline ``dlc_lateral`` follows."""
    b = vehicle_width
    entry, up, side, down, out = sections
    x2 = entry + up
    x4 = x2 + side + down
    return ((0.0, entry, 0.0, 1.1 * b + 0.25), (x2, x2 + side, offset, 1.2 * b + 0.25),
            (x4, x4 + out, 0.0, 1.3 * b + 0.25))


def _graph_closest(px: float, py: float, f) -> float:
    """x of the point of the graph y = f(x) (f gives y, y', y'') nearest to (px, py): Newton on
    g(x) = (x - px) + (f(x) - py) f'(x) = 0 from x = px (the path's slope is small; g' > 0 while the point
    is nearer than the radius of curvature)."""
    x = px
    for _ in range(30):
        y, y1, y2 = f(x)
        g = (x - px) + (y - py) * y1
        dg = 1.0 + y1 * y1 + (y - py) * y2
        if dg <= 0.0:
            break
        dx = g / dg
        x -= dx
        if abs(dx) < 1e-12:
            break
    return x


@dataclass(frozen=True)
class Path:
    """A path anchored at its start pose (X0, Y0, psi0): ``kind`` one of PATHS; ``radius`` the circle's
    (signed: > 0 turns left); ``offset`` the lane change's lateral offset (> 0: to the left first)."""

    kind: str
    X0: float
    Y0: float
    psi0: float
    radius: float
    offset: float

    def locate(self, X: float, Y: float, ahead: float = 0.0) -> tuple[float, float, float]:
        """(e, psi_p, kappa): the signed distance of (X, Y) from the path (left positive), the path's
        heading at the nearest point and the path's curvature ``ahead`` metres beyond that point (the
        straight lanes' and the circle's curvature is constant; ``ahead`` matters on the lane change)."""
        c, s = math.cos(self.psi0), math.sin(self.psi0)
        dX, dY = X - self.X0, Y - self.Y0
        if self.kind == "line":
            return -dX * s + dY * c, self.psi0, 0.0
        if self.kind == "circle":
            R = self.radius
            cx, cy = -R * s, R * c  # the centre, relative to the start: to the left of it for R > 0
            wx, wy = dX - cx, dY - cy
            rho = math.hypot(wx, wy)
            side = 1.0 if R > 0 else -1.0
            # at the centre every direction is nearest: take the start's
            phi = math.atan2(wy, wx) if rho > 0.0 else math.atan2(-cy, -cx)
            return side * (abs(R) - rho), phi + side * 0.5 * math.pi, 1.0 / R
        # the lane change, a graph y(x) in the path frame
        px, py = dX * c + dY * s, -dX * s + dY * c
        f = lambda x: dlc_lateral(x, self.offset)  # noqa: E731
        x = _graph_closest(px, py, f)
        y, y1, y2 = f(x)
        norm = math.sqrt(1.0 + y1 * y1)
        e = ((py - y) - (px - x) * y1) / norm  # along the unit left normal (-y', 1) / norm
        if ahead:  # the arc length ahead, to first order along the tangent
            _, y1_ahead, y2 = f(x + ahead / norm)
        else:
            y1_ahead = y1
        return e, self.psi0 + math.atan(y1), y2 / (1.0 + y1_ahead * y1_ahead) ** 1.5

    def error_gradient(self, X: float, Y: float) -> tuple[float, float]:
        """(d e/d X, d e/d Y): a signed distance's gradient is the unit left normal of the path at the
        nearest point, (-sin psi_p, cos psi_p)."""
        _, psi_p, _ = self.locate(X, Y)
        return -math.sin(psi_p), math.cos(psi_p)


# ---------------------------------------------------------------------------------------- closed loop


def wrap_angle(a: float) -> float:
    """a in (-pi, pi]."""
    return math.atan2(math.sin(a), math.cos(a))


def preview_distance(v: float, preview_time: float, preview_min: float) -> float:
    """L_p = max(|v| T_p, L_min): the point the driver looks at, T_p ahead, and never nearer than L_min
    (a standing car still looks ahead; MacAdam 1981's preview interval, single point)."""
    return max(abs(v) * preview_time, preview_min)


def road_wheel_demand(e: float, heading_error: float, kappa: float, L_p: float, wheelbase: float,
                      gain: float) -> float:
    """The road wheel angle the driver asks for [rad], a single-point preview law:

        delta = atan(l kappa) - G (2 l / L_p^2) y_p,      y_p = e + L_p sin(psi - psi_p)

    y_p is the car's lateral distance from the path at the preview point L_p ahead along its heading (the
    look-ahead error e1 + d_s e2 of Rajamani, Vehicle Dynamics and Control, 2nd ed. 2012, ch. 3); the
    gain 2 l / L_p^2 is the pure-pursuit steer that would bring the car onto the path at the preview point
    on a circular arc (Coulter 1992, CMU-RI-TR-92-01: curvature 2 y / L_p^2 at small angles), scaled by G;
    atan(l kappa) is the kinematic (Ackermann) steer of the path's curvature (feed-forward). On a straight
    path, for a kinematic bicycle referenced at its rear axle, the error obeys
    e'' + (2 G / T_p) e' + (2 G / T_p^2) e = 0 (L_p = v T_p): damping ratio sqrt(G / 2), critical at G = 2,
    independent of the speed; the lag tau adds the pole that keeps it stable only for tau < T_p (Routh).
    ``heading_error`` is psi - psi_p, or (psi + beta) - psi_p when the driver sees the car's velocity: with
    the body axis a car whose reference point slips by beta settles at e = L_p sin(beta) off the path."""
    y_p = e + L_p * math.sin(heading_error)
    return math.atan(wheelbase * kappa) - gain * 2.0 * wheelbase * y_p / (L_p * L_p)


def lag_step(x: float, target: float, h: float, tau: float) -> float:
    """The first-order lag tau x' = target - x over h with the target held: exact,
    x(h) = target + (x - target) exp(-h / tau) (the neuromuscular lag of the driver's arms, tau ~ 0.1-0.2 s:
    McRuer and Krendel's crossover model, 1974; MacAdam 2003, Vehicle System Dynamics 40, sec. 3)."""
    return target + (x - target) * math.exp(-h / tau)


def lag_rate(x: float, target: float, tau: float) -> float:
    """dx/dt of the lag (for the reference engine)."""
    return (target - x) / tau


# ---------------------------------------------------------------------------------------- the model


@dataclass(frozen=True)
class SteeringParams:
    """Steering and path parameters (the FMU's names); ``from_values`` checks every one of them."""

    steering_mode: str
    sw_angle: float
    sw_t_start: float
    sw_rise_time: float
    sw_frequency: float
    sw_periods: float
    path: str
    path_X0: float
    path_Y0: float
    path_psi0: float
    path_radius: float
    dlc_offset: float
    preview_time: float
    preview_min: float
    preview_gain: float
    tau_nm: float
    steering_ratio: float
    wheelbase: float
    delta_sw_max: float

    @classmethod
    def from_values(cls, values: dict) -> "SteeringParams":
        p = cls(**{name: values[name] for name in cls.__dataclass_fields__})
        require_choice("steering_mode", p.steering_mode, STEERING_MODES)
        require_choice("path", p.path, PATHS)
        require_range("sw_t_start", p.sw_t_start, 0.0, None)
        require_range("sw_rise_time", p.sw_rise_time, 0.0, None)
        require_range("sw_frequency", p.sw_frequency, 0.0, None, lo_open=True)
        require_range("sw_periods", p.sw_periods, 0.0, None)
        if p.path == "circle":
            require_range("path_radius", abs(p.path_radius), 1.0, None,
                          why="|path_radius| >= 1 m: a circle the car can drive, its sign the side")
        require_range("preview_time", p.preview_time, 0.0, None)
        require_range("preview_min", p.preview_min, 0.0, None, lo_open=True)
        require_range("preview_gain", p.preview_gain, 0.0, None)
        require_range("tau_nm", p.tau_nm, 0.0, None, lo_open=True)
        require_range("steering_ratio", p.steering_ratio, 0.0, None, lo_open=True)
        require_range("wheelbase", p.wheelbase, 0.0, None, lo_open=True)
        require_range("delta_sw_max", p.delta_sw_max, 0.0, None, lo_open=True)
        return p


@dataclass(frozen=True)
class SteeringDriver(Model):
    """delta_sw and Tb_driver; state: the lag's delta_sw (closed loop), the brake clock (position trigger)."""

    MODEL = "SteeringDriver"
    ROLE = "driver"
    p: SteeringParams
    route: Path
    times: tuple[float, ...]
    torques: tuple[float, ...]
    X_brake: float | None  # None: the demand runs on the time

    @classmethod
    def from_values(cls, values):
        p = SteeringParams.from_values(values)
        times, torques = driver.breakpoints(values["profile"], **{k: values[k] for k in driver.PROFILE_PARAMETERS})
        trigger = require_choice("brake_trigger", values["brake_trigger"], BRAKE_TRIGGERS)
        X_brake = require_range("X_brake", values["X_brake"]) if trigger == "position" else None
        route = Path(p.path, p.path_X0, p.path_Y0, p.path_psi0, p.path_radius, p.dlc_offset)
        return cls(p, route, times, torques, X_brake)

    def coned_lanes(self, vehicle_width: float) -> list[tuple[float, float, float, float]]:
        """The ISO 3888-1 track's coned lanes (x_from, x_to, centre y, width) in its path frame
        (``iso3888_lanes`` with this driver's offset) if it follows that track in closed loop, else []."""
        if not self.closed_loop or self.route.kind != "iso3888-1":
            return []
        return list(iso3888_lanes(vehicle_width, self.route.offset))

    # the state layout: [delta_sw] in closed loop, then [brake clock] with a position trigger
    @property
    def closed_loop(self) -> bool:
        return self.p.steering_mode == "path"

    @property
    def n(self) -> int:
        return int(self.closed_loop) + int(self.X_brake is not None)

    @property
    def _clock(self) -> int:
        return int(self.closed_loop)

    def demand(self, u) -> float:
        """The steering wheel angle the driver asks for (closed loop) from the car's X, Y, psi, v."""
        p = self.p
        L_p = preview_distance(u["v"], p.preview_time, p.preview_min)
        e, psi_p, kappa = self.route.locate(u["X"], u["Y"], ahead=abs(u["v"]) * p.tau_nm)
        # the driver looks along the car's velocity when its side slip is connected (beta = 0: the body axis)
        course = u["psi"] + u.get("beta", 0.0)
        delta = road_wheel_demand(e, wrap_angle(course - psi_p), kappa, L_p, p.wheelbase, p.preview_gain)
        return min(max(p.steering_ratio * delta, -p.delta_sw_max), p.delta_sw_max)

    def open_loop(self, t: float) -> float:
        p = self.p
        if p.steering_mode == "constant":
            return p.sw_angle
        if p.steering_mode == "step":
            return step_angle(t, p.sw_angle, p.sw_t_start, p.sw_rise_time)
        return sine_angle(t, p.sw_angle, p.sw_frequency, p.sw_t_start, p.sw_periods)

    def triggered(self, x, u) -> bool:
        return x[self._clock] > 0.0 or u["X"] >= self.X_brake

    def initial(self, u):
        # the driver already steers as he wants at the start (a car started on a circle stays on it)
        return ([self.demand(u)] if self.closed_loop else []) + ([0.0] if self.X_brake is not None else [])

    def outputs(self, t, x, u, d=None):
        clock = t if self.X_brake is None else x[self._clock]
        e, _, _ = self.route.locate(u["X"], u["Y"])
        return {"delta_sw": x[0] if self.closed_loop else self.open_loop(t),
                "Tb_driver": evaluate(clock, self.times, self.torques),
                "path_error": e}

    def step(self, t, h, x, u, d=None):
        out = [lag_step(x[0], self.demand(u), h, self.p.tau_nm)] if self.closed_loop else []
        if self.X_brake is not None:
            # the inputs are held over the step: the clock runs over all of it once X has reached X_brake
            out.append(x[self._clock] + h if self.triggered(x, u) else 0.0)
        return out

    def derivatives(self, t, x, u, d=None):
        out = [lag_rate(x[0], self.demand(u), self.p.tau_nm)] if self.closed_loop else []
        if self.X_brake is not None:
            out.append(1.0 if self.triggered(x, u) else 0.0)
        return out

    # no ``partials`` hook: path_error, the one output with direct dependencies, feeds no algebraic loop (it is
    # read by the metrics); ``Path.error_gradient`` has its partials should one be needed

    def events(self):
        """The position trigger: X reaching X_brake starts the brake clock. The event latches it (the clock
        set to CLOCK_LATCH > 0), and a latched clock makes the event function +1, so that the restarted
        integration cannot find the same crossing again (its function is ~0 at the located root, and may be
        a rounding below it). The profile's kinks on the clock are left to the solver's step control."""
        if self.X_brake is None:
            return []
        k = self._clock

        def reached(t, x, u, d):
            return 1.0 if x[k] > 0.0 else u["X"] - self.X_brake

        def latch(t, x, u, d):
            x = [float(v) for v in x]
            x[k] = max(x[k], CLOCK_LATCH)
            return x, d

        return [Event(f"X = {self.X_brake:g} m", reached, 1, latch)]

    def breakpoints(self):
        p = self.p
        kinks = [] if self.X_brake is not None else list(self.times)
        if p.steering_mode == "step":
            kinks += [p.sw_t_start, p.sw_t_start + p.sw_rise_time]
        elif p.steering_mode == "sine":
            kinks.append(p.sw_t_start)
            if p.sw_periods > 0.0:
                kinks.append(p.sw_t_start + p.sw_periods / p.sw_frequency)
        return sorted(set(kinks))
