"""Type-approval criteria of a four-wheel car's ABS run (issue 14 item 3), each a plain function of the
recorded traces, so that each can be checked on a hand-made trace whose value is known.

UN ECE R13-H Annex 6 (the issue's reading of it):

* adhesion utilisation epsilon = z_AL / k_M: z_AL the braking rate with ABS, k_M the highest braking rate
  reachable without ABS and without a lock (found by a search over constant brake pressures on the same car
  and road). A braking rate is measured between 40 and 20 km/h: z = (v_40 - v_20) / (g t_m), with t_m the
  time between the two crossings (``braking_rate``). Pass at epsilon >= 0.75; epsilon above 1 is possible
  (the ABS beats every constant pressure) and R13-H asks for k to be re-measured then;
* no wheel lock above 15 km/h (``longest_lock_above``): R13-H lets a wheel lock briefly; how briefly is ours
  to choose (``SHORT_LOCK``, stated where it is used);
* on a mu-split: the steering-wheel correction within the first 2 s of braking at most 120 deg and at most
  240 deg overall (``steering_corrections``), and the car within a 3.5 m lane (``lane_excursion``: the
  body's corners' largest distance from the lane's centre line, against half the lane's width).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .stops import crossing

G = 9.81  # m/s2: the braking rate's unit (R13-H: z in g)
#: R13-H's speeds of the braking-rate measurement [m/s]
Z_FROM, Z_TO = 40.0 / 3.6, 20.0 / 3.6
#: adhesion utilisation that passes (R13-H Annex 6)
EPSILON_MIN = 0.75
#: no lock above this speed [m/s] (15 km/h)
LOCK_SPEED = 15.0 / 3.6
#: a lock no longer than this [s] is a brief one R13-H tolerates (our choice: two of a typical ABS's
#: 50 ms control cycles)
SHORT_LOCK = 0.1
#: braking slip above which a wheel counts as locked (as the car metrics' locked_time_s)
LOCKED_SLIP = 0.95
#: mu-split steering limits [deg]: within the first 2 s of braking, and overall
STEER_2S_MAX, STEER_MAX = 120.0, 240.0
STEER_WINDOW = 2.0  # s
#: the lane the car must stay in on a mu-split [m]
LANE_WIDTH = 3.5


class Criterion(NamedTuple):
    name: str
    value: float | None
    limit: float
    unit: str
    passed: bool | None  # None: not measurable on this run (the value says why: None)

    def row(self) -> dict:
        return {"name": self.name, "value": None if self.value is None else float(self.value),
                "limit": float(self.limit), "unit": self.unit,
                "passed": None if self.passed is None else bool(self.passed)}


def braking_rate(t, v, v_from: float = Z_FROM, v_to: float = Z_TO) -> float | None:
    """z = (v_from - v_to) / (g t_m) [1], t_m between the (interpolated) crossings of v_from and v_to;
    None if the run does not pass through both speeds (it started below v_from or did not slow to v_to)."""
    t, v = np.asarray(t, float), np.asarray(v, float)
    if v.size < 2 or v[0] < v_from:
        return None
    first, second = crossing(t, v, v_from), crossing(t, v, v_to)
    if first is None or second is None:
        return None
    t_m = second[1] - first[1]
    return (v_from - v_to) / (G * t_m) if t_m > 0.0 else None


def adhesion_utilisation(z_al: float | None, k_m: float | None) -> Criterion:
    """epsilon = z_AL / k_M against EPSILON_MIN."""
    if z_al is None or not k_m:
        return Criterion("adhesion utilisation", None, EPSILON_MIN, "1", None)
    eps = z_al / k_m
    return Criterion("adhesion utilisation", eps, EPSILON_MIN, "1", eps >= EPSILON_MIN)


def longest_lock_above(t, v, slips: dict, v_min: float = LOCK_SPEED, locked: float = LOCKED_SLIP) -> float:
    """The longest time [s] any wheel stays locked (braking slip > ``locked``) without a break while the car
    is faster than v_min. ``slips``: wheel -> its braking slip trace on the grid t."""
    t, v = np.asarray(t, float), np.asarray(v, float)
    dt = np.diff(t, prepend=t[0])
    longest = 0.0
    for lam in slips.values():
        run = 0.0
        for step, fast, is_locked in zip(dt, v > v_min, np.asarray(lam, float) > locked):
            run = run + step if (fast and is_locked) else 0.0
            longest = max(longest, run)
    return longest


def lock_criterion(longest: float, short: float = SHORT_LOCK) -> Criterion:
    return Criterion("longest wheel lock above 15 km/h", longest, short, "s", longest <= short)


def no_lock(t, v, slips: dict, short: float = SHORT_LOCK) -> Criterion:
    return lock_criterion(longest_lock_above(t, v, slips), short)


def steering_corrections(t, delta_sw, onset: float) -> tuple[float, float]:
    """(largest |delta_sw| [deg] within STEER_WINDOW after the braking onset, largest overall after it)."""
    t, d = np.asarray(t, float), np.degrees(np.abs(np.asarray(delta_sw, float)))
    after = t >= onset
    early = after & (t <= onset + STEER_WINDOW)
    return float(np.max(d[early], initial=0.0)), float(np.max(d[after], initial=0.0))


def steering_criteria(early: float, overall: float) -> list[Criterion]:
    return [Criterion("steering correction in the first 2 s", early, STEER_2S_MAX, "deg", early <= STEER_2S_MAX),
            Criterion("steering correction overall", overall, STEER_MAX, "deg", overall <= STEER_MAX)]


def steering(t, delta_sw, onset: float) -> list[Criterion]:
    return steering_criteria(*steering_corrections(t, delta_sw, onset))


def lane_excursion(X, Y, psi, front: float, rear: float, half_width: float, line=(0.0, 0.0, 0.0)) -> float:
    """The largest distance [m] of the body's four corners (``front`` ahead of and ``rear`` behind the
    reference point, ``half_width`` to each side) from the lane's centre line, the straight line through
    (X0, Y0) at heading psi0 (``line``)."""
    X0, Y0, psi0 = line
    c0, s0 = math.cos(psi0), math.sin(psi0)
    worst = 0.0
    X, Y, psi = (np.asarray(a, float) for a in (X, Y, psi))
    c, s = np.cos(psi), np.sin(psi)
    for ahead, side in ((front, half_width), (front, -half_width), (-rear, half_width), (-rear, -half_width)):
        cx, cy = X + c * ahead - s * side, Y + s * ahead + c * side
        lateral = -(cx - X0) * s0 + (cy - Y0) * c0
        worst = max(worst, float(np.max(np.abs(lateral))))
    return worst


def lane_criterion(excursion: float, width: float = LANE_WIDTH) -> Criterion:
    return Criterion("body's largest distance from the lane centre", excursion, width / 2, "m",
                     excursion <= width / 2)


def in_lane(X, Y, psi, front: float, rear: float, half_width: float, line=(0.0, 0.0, 0.0),
            width: float = LANE_WIDTH) -> Criterion:
    return lane_criterion(lane_excursion(X, Y, psi, front, rear, half_width, line), width)


def scorecard(metrics: dict, k_m: float | None = None, split: bool = False) -> list[Criterion]:
    """Every criterion of a four-wheel car's run from its metrics (``car_metrics.compute`` gives the
    numbers: ``braking_rate_z``, ``lock_above_15kmh_s``, and for a mu-split (``split``) the steering,
    ``steering_correction_2s_deg`` and ``steering_wheel_peak_deg``, and ``lane_excursion_m``); adhesion
    utilisation if k_M is given (``analysis.adhesion``). [] for a run without a car's metrics."""
    if "lock_above_15kmh_s" not in metrics:
        return []
    out = [adhesion_utilisation(metrics.get("braking_rate_z"), k_m), lock_criterion(metrics["lock_above_15kmh_s"])]
    if split:
        out += [*steering_criteria(metrics["steering_correction_2s_deg"], metrics["steering_wheel_peak_deg"]),
                lane_criterion(metrics["lane_excursion_m"])]
    return out
