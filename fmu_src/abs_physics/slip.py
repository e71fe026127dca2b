"""Wheel kinematics shared by every tire: relative velocity and slip (DESIGN section 3).

ISO 8855 signs: x forward, v_r = R omega - v < 0 and kappa < 0 when braking.
The thesis speaks braking slip lambda = (v - R omega) / v = -kappa.

Plain arithmetic: these take single numbers (the FMUs, the reference engine); ``relative_velocity``
and ``braking_kinematics`` take arrays too (the steady curves), ``iso_slip_array`` is ``iso_slip``'s
twin for arrays of results.
"""

from __future__ import annotations


def relative_velocity(v, omega, R):
    """v_r = R omega - v [m/s], the contact's slip velocity (eq. 3.2.1); numbers or arrays."""
    return R * omega - v


#: |v_r| within this share of the speeds is the round-off of a rolling wheel
ROLLING_TOLERANCE = 1e-12


def start_relative_velocity(v, omega, R) -> float:
    """v_r to start a bristle state in steady state from: 0 for a wheel that rolls to round-off.

    The lumped bristles' steady state z_ss = sgn(v_r) g / (theta sigma0) (eq. 3.1.2) jumps at
    v_r = 0, and a rolling start omega0 = v0 / R gives R omega0 - v0 = 1 ulp for some v0 (25 m/s
    at R = 0.326 m): that wheel starts undeflected, as a rolling wheel is, not fully deflected.
    """
    v, omega = float(v), float(omega)
    v_r = R * omega - v
    return 0.0 if abs(v_r) <= ROLLING_TOLERANCE * max(abs(v), abs(R * omega)) else v_r


def braking_kinematics(slip, v):
    """(v_r, rim speed) of a wheel braking at slip lambda and speed v: v_r = -lambda v, R|omega| = (1 - lambda) v.

    The steady curves mu(lambda, v) evaluate the tire laws of v_r and the rim speed here (Table 4.3);
    numbers or arrays.
    """
    return -slip * v, (1.0 - slip) * v


def iso_slip(v: float, omega: float, R: float, v_eps: float) -> float:
    """kappa = (R omega - v) / max(|v|, v_eps) [1].

    v_eps keeps kappa finite at standstill; above it this is the ISO slip and
    kappa = -lambda of the thesis.
    """
    return (R * omega - v) / max(abs(v), v_eps)


def braking_slip(v: float, omega: float, R: float, v_eps: float) -> float:
    """lambda = (v - R omega) / max(|v|, v_eps): 0 free rolling, 1 locked (section 3.4)."""
    return -((R * omega - v) / max(abs(v), v_eps))


def measured_braking_slip(v: float, omega: float, R: float, v_eps: float) -> float:
    """The braking slip an ABS measures: (|v| - R|omega|) / max(|v|, v_eps).

    A wheel-speed sensor counts teeth and a reference speed is a speed: neither has a sign. A wheel of a
    spinning car that slides backwards (v < 0) locked reads 1, as it is, not ``braking_slip``'s -1, which
    a controller would take as a wheel far below its slip and brake harder. Equal to ``braking_slip`` for
    v, omega >= 0 (every quarter-car run).
    """
    return braking_slip(abs(v), abs(omega), R, v_eps)


def braking_slip_array(v, omega, R, v_eps):
    """``braking_slip`` on arrays of v and omega (a recorded run's panel in the FMU documentation)."""
    import numpy as np  # only recorded time series are arrays; the FMUs' single values do not import numpy

    return -((R * np.asarray(omega) - np.asarray(v)) / np.maximum(np.abs(v), v_eps))
