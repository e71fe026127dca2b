"""The Magic Formula tire's partial derivatives, analytic (``magic_formula``'s formulas differentiated).

A car's quasi-static load transfer makes an algebraic loop of its four loads with the tires' forces; the
master solves it by Newton's method, which needs dF_x/dF_z and dF_y/dF_z of every tire. Differencing them
costs one loop evaluation per unknown (twelve on a car), so the tire gives them itself, with the slopes in
its other inputs for any host that asks (``MagicFormulaTire.partials``).

The chain, every link by hand:

* ``shape_slopes``: y = D sin(C arctan(B phi)), phi = (1 - E) x + (E / B) arctan(B x) in x, B, D, E;
* ``*_factor_slopes``: B, D, E, S_v of Tables B.2-B.4 in F_z (F_z in kN inside, slopes per N out);
* ``peak_slip_slopes``: the peak slip x_m of B phi(x_m) = tan(pi / (2 C)) by the implicit function
  theorem (no iteration of its own);
* ``combined_slopes``: the normalised-slip combination of ``magic_formula.combined`` in (kappa, alpha,
  F_z), with the limits where a slip is zero taken from the same formulas (the combination is smooth
  there at zero camber; its value on those lines is Tables B.2 and B.4 exactly).

Tested against central differences of ``combined`` on a grid that crosses both zero-slip lines, with
camber and without (tests/test_magic_formula.py).
"""

from __future__ import annotations

import math

from .magic_formula import (LateralCoefficients, MagicFormulaCoefficients, aligning_torque_factors, factors, peak_slip,
                            side_force_factors)

_DEG = 180.0 / math.pi  # d(alpha in degrees) / d(alpha in rad): Tables B.3-B.4 take degrees
_KN = 1e-3  # d(F_z in kN) / d(F_z in N)


def shape_slopes(x: float, B: float, C: float, D: float, E: float) -> tuple[float, float, float, float, float]:
    """(y, dy/dx, dy/dB, dy/dD, dy/dE) of ``magic_formula.shape`` (C is a constant of each formula)."""
    bx = B * x
    at = math.atan(bx)
    r = 1.0 / (1.0 + bx * bx)
    phi = (1.0 - E) * x + (E / B) * at
    t = B * phi
    c_q = C * math.atan(t)
    k = D * math.cos(c_q) * C / (1.0 + t * t)  # dy / d(B phi)
    phi_x = (1.0 - E) + E * r
    phi_b = -E / (B * B) * at + E / B * x * r
    return D * math.sin(c_q), k * B * phi_x, k * (phi + B * phi_b), math.sin(c_q), k * B * (at / B - x)


def longitudinal_factor_slopes(Fz: float, c) -> tuple[float, float, float, float]:
    """(dB, dD, dE, dS_v) / dF_z [per N] of Table B.2's factors (``magic_formula.factors``), and the
    same form of Table B.3's (``c`` a ``LateralCoefficients`` of the M_z row) without its camber terms:
    those are constants in F_z the caller scales by."""
    fz = Fz * _KN
    d = c.a1 * fz * fz + c.a2 * fz
    e5 = math.exp(c.a5 * fz)
    b = (c.a3 * fz * fz + c.a4 * fz) / (c.C * d * e5)
    d_d = 2.0 * c.a1 * fz + c.a2
    d_b = (2.0 * c.a3 * fz + c.a4) / (c.C * d * e5) - b * (d_d / d + c.a5)
    d_e = 2.0 * c.a6 * fz + c.a7
    return d_b * _KN, d_d * _KN, d_e * _KN, 0.0


def side_force_factor_slopes(Fz: float, gamma: float, c: LateralCoefficients) -> tuple[float, float, float, float]:
    """(dB, dD, dE, dS_v) / dF_z [per N] of Table B.4 (``magic_formula.side_force_factors``), gamma in deg."""
    fz = Fz * _KN
    d = c.a1 * fz * fz + c.a2 * fz
    camber = 1.0 - c.a12 * abs(gamma)
    arg = c.a4 * math.atan(c.a5 * fz)
    b = c.a3 * math.sin(arg) / (c.C * d) * camber
    d_d = 2.0 * c.a1 * fz + c.a2
    d_b = c.a3 * math.cos(arg) * c.a4 * c.a5 / (1.0 + (c.a5 * fz) ** 2) / (c.C * d) * camber - b * d_d / d
    d_e = 2.0 * c.a6 * fz + c.a7
    d_sv = (2.0 * c.a10 * fz + c.a11) * gamma
    return d_b * _KN, d_d * _KN, d_e * _KN, d_sv * _KN


def aligning_torque_factor_slopes(Fz: float, gamma: float, c: LateralCoefficients) -> tuple[float, float, float, float]:
    """(dB, dD, dE, dS_v) / dF_z [per N] of Table B.3 (``magic_formula.aligning_torque_factors``)."""
    d_b, d_d, d_e, _ = longitudinal_factor_slopes(Fz, c)
    fz = Fz * _KN
    return (d_b * (1.0 - c.a12 * abs(gamma)), d_d, d_e / (1.0 - c.a13 * abs(gamma)),
            (2.0 * c.a10 * fz + c.a11) * gamma * _KN)


def peak_slip_slopes(B: float, C: float, E: float) -> tuple[float, float, float]:
    """(x_m, dx_m/dB, dx_m/dE) of ``magic_formula.peak_slip``: F(x, b, E) = (1 - E) x + (E / b) arctan(b x)
    - tan(pi / (2 C)) / b = 0 with b = |B|, so dx_m = -(F_b db + F_E dE) / F_x; the curve without an
    interior peak has x_m = 1 / |B|."""
    x = peak_slip(B, C, E)
    sign = 1.0 if B > 0.0 else -1.0
    if C <= 1.0 or E >= 1.0:
        return x, -sign / (B * B), 0.0
    b = abs(B)
    bx = b * x
    at = math.atan(bx)
    r = 1.0 / (1.0 + bx * bx)
    f_x = (1.0 - E) + E * r
    f_b = -E / (b * b) * at + E / b * x * r + math.tan(math.pi / (2.0 * C)) / (b * b)
    f_e = -x + at / b
    return x, -f_b / f_x * sign, -f_e / f_x


def _factor_chain(slopes_of_shape, factor_slopes) -> float:
    """dy/dF_z through the factors: dy/dB dB + dy/dD dD + dy/dE dE (the shape's own x held)."""
    _, _, y_b, y_d, y_e = slopes_of_shape
    d_b, d_d, d_e, _ = factor_slopes
    return y_b * d_b + y_d * d_d + y_e * d_e


def combined_slopes(kappa: float, alpha: float, Fz: float, gamma: float, cx: MagicFormulaCoefficients,
                    cy: LateralCoefficients, cz: LateralCoefficients) -> tuple[tuple[float, float, float], ...]:
    """((dF_x, dF_y, dM_z) / d kappa, / d alpha [per rad], / dF_z [per N]) of ``magic_formula.combined`` at
    theta = 1 (its forces are divided by theta, so are these) and the load Fz >= 1 mN (``combined``'s
    floor is the caller's), camber gamma [rad].

    With s = 100 kappa, a = alpha [deg] + S_h and the peak slips s_m, a_m: n_x = s / s_m, n_y = a / a_m,
    rho = |n|, and F_x = n_x / rho y_x(rho s_m), F_y = n_y / rho y_y(rho a_m) + S_v, M_z = w y_z(a_z / w) + S_v
    with w = |n_y| / rho. Where n_y = 0 (pure braking) the aligning torque's slope in alpha is the limit of
    M_z = n_y / rho y_z(rho a_m), which is M_z itself at zero camber; at rho = 0 every force is its
    linear slope there."""
    g = math.degrees(gamma)
    bx, c_x, dx, ex = factors(Fz, cx)
    by, c_y, dy, ey, shy, _ = side_force_factors(Fz, g, cy)
    bz, c_z, dz, ez, shz, _ = aligning_torque_factors(Fz, g, cz)
    fx_fz, fy_fz, fz_fz = (longitudinal_factor_slopes(Fz, cx), side_force_factor_slopes(Fz, g, cy),
                           aligning_torque_factor_slopes(Fz, g, cz))
    s, a, a_z = 100.0 * kappa, math.degrees(alpha) + shy, math.degrees(alpha) + shz
    s_m, sm_b, sm_e = peak_slip_slopes(bx, c_x, ex)
    a_m, am_b, am_e = peak_slip_slopes(by, c_y, ey)
    sm_f = sm_b * fx_fz[0] + sm_e * fx_fz[2]
    am_f = am_b * fy_fz[0] + am_e * fy_fz[2]
    n_x, n_y = s / s_m, a / a_m
    rho = math.hypot(n_x, n_y)
    if rho == 0.0:  # both slips zero: each force is its own formula's slope at zero
        y_x, y_y, y_z = (shape_slopes(0.0, bx, c_x, dx, ex), shape_slopes(0.0, by, c_y, dy, ey),
                         shape_slopes(a_z, bz, c_z, dz, ez))
        return ((100.0 * y_x[1], 0.0, 0.0), (0.0, _DEG * y_y[1], _DEG * y_z[1]),
                (0.0, fy_fz[3], _factor_chain(y_z, fz_fz) + fz_fz[3]))
    # d/d(kappa, alpha, F_z) of n_x, n_y, rho
    nx_d = (100.0 / s_m, 0.0, -n_x * sm_f / s_m)
    ny_d = (0.0, _DEG / a_m, -n_y * am_f / a_m)
    rho_d = tuple((n_x * p + n_y * q) / rho for p, q in zip(nx_d, ny_d))
    ux, uy = n_x / rho, n_y / rho
    ux_d = tuple((p - ux * r) / rho for p, r in zip(nx_d, rho_d))
    uy_d = tuple((q - uy * r) / rho for q, r in zip(ny_d, rho_d))
    y_x = shape_slopes(rho * s_m, bx, c_x, dx, ex)
    y_y = shape_slopes(rho * a_m, by, c_y, dy, ey)
    load = (0.0, 0.0, 1.0)  # d F_z / d (kappa, alpha, F_z)
    fx = tuple(ux_d[i] * y_x[0] + ux * (y_x[1] * (rho_d[i] * s_m + rho * sm_f * load[i])
                                        + _factor_chain(y_x, fx_fz) * load[i]) for i in range(3))
    fy = tuple(uy_d[i] * y_y[0] + uy * (y_y[1] * (rho_d[i] * a_m + rho * am_f * load[i])
                                        + _factor_chain(y_y, fy_fz) * load[i]) + fy_fz[3] * load[i]
               for i in range(3))
    w = abs(n_y) / rho
    if w > 0.0:
        z = a_z / w
        sign = 1.0 if n_y > 0.0 else -1.0
        w_d = tuple(sign * v for v in uy_d)
        z_d = tuple(((_DEG if i == 1 else 0.0) - z * w_d[i]) / w for i in range(3))
        y_z = shape_slopes(z, bz, c_z, dz, ez)
        mz = tuple(w_d[i] * y_z[0] + w * (y_z[1] * z_d[i] + _factor_chain(y_z, fz_fz) * load[i])
                   + fz_fz[3] * load[i] for i in range(3))
    else:  # pure braking: M_z = n_y / rho y_z(rho a_m) near n_y = 0
        y_z = shape_slopes(rho * a_m, bz, c_z, dz, ez)
        mz = (0.0, ny_d[1] / rho * y_z[0], fz_fz[3])
    return tuple(zip(fx, fy, mz))
