"""Metrics of a four-wheel car's run (issue 13 item 6; DESIGN section 8), from a Result and its System.

The car is recognised by its ports (``roles``: a "car" has Fx_fl ... Tb_rr in and v, X, Y, psi out), its
tires by the wires into the car's Fx_<corner>, the driver by its Tb_driver output.

    stopping_distance_m, stop_time_s  path length and time from the start of the run to the stop
                                      condition on the car's v (default v <= 0.5 m/s), interpolated
                                      between samples as the quarter car's
    mfdd_mps2                         mean fully developed deceleration, UN ECE R13-H Annex 4:
                                      (v_b^2 - v_e^2) / (2 (s_e - s_b)), v_b = 0.8 v0, v_e = 0.1 v0 and
                                      s_b, s_e the distances where the speed passes them
    yaw_rate_peak_dps                 largest |r| [deg/s]
    heading_change_deg                psi at the stop minus psi at the start [deg]
    lateral_deviation_m               largest |lateral distance| from the driver's path (its path_error
                                      output), or from the line of the start heading without one
    sideslip_peak_deg                 largest |beta| [deg]
    steering_wheel_peak_deg           largest |delta_sw| [deg] (0 without a steering input)
    steering_correction_2s_deg        largest |delta_sw| in the first 2 s of braking (from the first
                                      sample where the driver's Tb_driver > 0)
    locked_time_s                     the longest time any one wheel spends with lambda > 0.95
    lock_above_15kmh_s                the longest unbroken lock of a wheel above 15 km/h (R13-H;
                                      ``approval.longest_lock_above``)
    braking_rate_z                    R13-H's braking rate between 40 and 20 km/h [1] (None if the run
                                      does not pass both)
    lane_excursion_m                  the body's largest distance from the straight line the car started on
                                      (the mu-split's 3.5 m lane: ``approval.lane_excursion``)
    slip_rms_error_<corner>           RMS of lambda - lambda*(v, theta) per wheel, lambda* the peak of
                                      that wheel's tire curve at its road and static load
"""

from __future__ import annotations

import math

import numpy as np

from . import approval
from .stops import Metric, crossing as _crossing, peaks as _peaks, stop_point
from ..system.roles import CORNERS, LOCKED_SLIP, find

#: every number ``compute`` gives for a car, in the order ``abs-cosim run`` shows them
#: the body beyond the axles [m] (front and rear overhang) and beyond the wheels' centres (half a tire): the
#: outline the top view draws and the lane criterion measures (``approval.in_lane``)
OVERHANG, SIDE = 0.85, 0.15

METRICS = (
    Metric("stopping_distance_m", "stopping distance", "distance", "m", ".2f"),
    Metric("stop_time_s", "stop time", "time", "s", ".3f"),
    Metric("mfdd_mps2", "MFDD (ECE R13-H)", "MFDD", "m/s2", ".3f"),
    Metric("yaw_rate_peak_dps", "peak yaw rate", "yaw rate", "deg/s", ".2f"),
    Metric("heading_change_deg", "heading change", "heading", "deg", ".2f"),
    Metric("lateral_deviation_m", "lateral deviation from path", "deviation", "m", ".3f"),
    Metric("sideslip_peak_deg", "peak side slip", "side slip", "deg", ".2f"),
    Metric("steering_wheel_peak_deg", "peak steering wheel angle", "steering", "deg", ".1f"),
    Metric("steering_correction_2s_deg", "steering in first 2 s of braking", "steer 2 s", "deg", ".1f"),
    Metric("locked_time_s", "longest wheel lock (lambda > 0.95)", "locked", "s", ".3f"),
    Metric("lock_above_15kmh_s", "longest wheel lock above 15 km/h (R13-H)", "lock >15", "s", ".3f"),
    Metric("braking_rate_z", "braking rate z, 40 -> 20 km/h (R13-H)", "z", "1", ".3f"),
    Metric("lane_excursion_m", "body's largest distance from the lane centre", "lane", "m", ".3f"),
    *(Metric(f"slip_rms_error_{c}", f"slip RMS error to lambda*, {c}", f"slip RMS {c}", "", ".4f", ".3f")
      for c in CORNERS),
    Metric("v_end_mps", "speed at the end", "end speed", "m/s", ".3f"),
    Metric("t_end_s", "end of run", "end", "s", ".3f"),
)
#: how long after the brake onset the steering correction is taken [s] (ISO 14512's 2 s)
CORRECTION_WINDOW = 2.0


def tires_of(system, car) -> dict:
    """corner -> the component whose Fx feeds the car's Fx_<corner> (its tire), where one does."""
    feeds = {(c.dst, c.input): c.src for c in system.scenario.connections}
    return {corner: system.components[feeds[(car.name, f"Fx_{corner}")]]
            for corner in CORNERS if (car.name, f"Fx_{corner}") in feeds}


def driver_of(system):
    """The component with a Tb_driver output (a brake driver, or a steering driver), or None."""
    for comp in system.components.values():
        var = comp.fmu.variables.get("Tb_driver")
        if var is not None and var.causality == "output":
            return comp
    return None


def _path_error(system):
    """``comp.path_error`` of the steering driver, if one has it."""
    for comp in system.components.values():
        var = comp.fmu.variables.get("path_error")
        if var is not None and var.causality == "output":
            return f"{comp.name}.path_error"
    return None


def steering_of(system, car) -> str | None:
    """The signal that feeds the car's delta_sw, if anything does."""
    for c in system.scenario.connections:
        if c.dst == car.name and c.input == "delta_sw":
            return f"{c.src}.{c.output}"
    return None


def signals_needed(system) -> list[str]:
    car = find(system, "car")
    if car is None:
        return []
    names = [f"{car.name}.{v}" for v in ("v", "vx", "X", "Y", "psi", "r", "beta", "distance")]
    names += [f"{car.name}.{v}_{c}" for c in CORNERS for v in ("vx", "omega", "Fz")]
    for corner, tire in tires_of(system, car).items():
        if "theta" in tire.fmu.variables:
            names.append(f"{tire.name}.theta")
    for name in (_path_error(system), steering_of(system, car)):
        if name:
            names.append(name)
    driver = driver_of(system)
    if driver is not None:
        names.append(f"{driver.name}.Tb_driver")
    return names


def mfdd(v, s, v0: float) -> float | None:
    """Mean fully developed deceleration (UN ECE R13-H, Annex 4, 1.1.1): (v_b^2 - v_e^2) / (2 (s_e - s_b))
    with v_b = 0.8 v0 and v_e = 0.1 v0 [m/s^2], the distances s_b, s_e interpolated where the speed falls
    through v_b and v_e; None if the run never slows to v_e."""
    points = []
    for target in (0.8 * v0, 0.1 * v0):
        crossing = _crossing(np.arange(len(v), dtype=float), v, target)
        if crossing is None:
            return None
        i, where, frac = crossing
        points.append(float(s[0]) if i == 0 else float(s[i - 1] + frac * (s[i] - s[i - 1])))
    s_b, s_e = points
    return ((0.8 * v0) ** 2 - (0.1 * v0) ** 2) / (2.0 * (s_e - s_b)) if s_e > s_b else None


def compute(result, system) -> dict:
    """The car run's metrics (module docstring); {} if the system has no car."""
    car = find(system, "car")
    if car is None or len(result.time) == 0:
        return {}
    t = result.time
    col = lambda name: result[f"{car.name}.{name}"]  # noqa: E731 -- a short reader of the car's columns
    v, s = col("v"), col("distance")
    end, t_stop, s_stop, stopped, _ = stop_point(t, v, s, system.scenario, car.name)
    w = slice(0, end)
    X, Y, psi = col("X")[w], col("Y")[w], col("psi")[w]
    out = {"stopping_distance_m": s_stop - float(s[0]), "stop_time_s": t_stop - float(t[0]), "stopped": stopped,
           "v_end_mps": float(v[-1]), "t_end_s": float(t[-1]),
           "mfdd_mps2": mfdd(v[w], s[w], float(v[0])),
           "yaw_rate_peak_dps": math.degrees(float(np.max(np.abs(col("r")[w])))),
           "heading_change_deg": math.degrees(float(psi[-1] - psi[0])),
           "sideslip_peak_deg": math.degrees(float(np.max(np.abs(col("beta")[w]))))}
    path_error = _path_error(system)
    if path_error and path_error in result:
        out["lateral_deviation_m"] = float(np.max(np.abs(result[path_error][w])))
    else:  # the distance from the line through the start along the start heading
        lateral = -(X - X[0]) * math.sin(psi[0]) + (Y - Y[0]) * math.cos(psi[0])
        out["lateral_deviation_m"] = float(np.max(np.abs(lateral)))
    steering = steering_of(system, car)
    delta_sw = result[steering][w] if steering and steering in result else np.zeros(end)
    out["steering_wheel_peak_deg"] = math.degrees(float(np.max(np.abs(delta_sw))))
    driver = driver_of(system)
    if driver is not None and f"{driver.name}.Tb_driver" in result:
        braking = np.nonzero(result[f"{driver.name}.Tb_driver"][w] > 0.0)[0]
        onset = float(t[braking[0]]) if braking.size else None
    else:
        onset = float(t[0])
    if onset is not None:
        window = (t[w] >= onset) & (t[w] <= onset + CORRECTION_WINDOW)
        out["steering_correction_2s_deg"] = math.degrees(float(np.max(np.abs(delta_sw[window]), initial=0.0)))
    R = float(car.effective_parameters()["R"])
    dt = np.diff(t[w], prepend=t[0])
    locked, slips = 0.0, {}
    tires = tires_of(system, car)
    for corner in CORNERS:
        vx, omega = col(f"vx_{corner}")[w], col(f"omega_{corner}")[w]
        lam = (vx - R * omega) / np.maximum(np.abs(vx), 0.1)  # braking slip, the tires' v_eps floor
        slips[corner] = lam
        locked = max(locked, float(np.sum(dt[lam > LOCKED_SLIP])))
        tire = tires.get(corner)
        if tire is not None and f"{tire.name}.theta" in result:
            try:
                lam_star, _ = _peaks(tire, vx, result[f"{tire.name}.theta"][w], col(f"Fz_{corner}")[0])
            except (ValueError, NotImplementedError):  # a tire with no steady braking curve has no lambda*
                continue
            out[f"slip_rms_error_{corner}"] = float(np.sqrt(np.mean((lam - lam_star) ** 2)))
    out["locked_time_s"] = locked
    out["lock_above_15kmh_s"] = approval.longest_lock_above(t[w], v[w], slips)
    out["braking_rate_z"] = approval.braking_rate(t, v)
    p = car.effective_parameters()  # the lane of the straight line the car started on (the mu-split's criterion)
    half = 0.5 * max(p["track_f"], p["track_r"]) + SIDE
    out["lane_excursion_m"] = approval.lane_excursion(X, Y, psi, p["lf"] + OVERHANG, p["lr"] + OVERHANG, half,
                                                      (float(X[0]), float(Y[0]), float(psi[0])))
    return out
