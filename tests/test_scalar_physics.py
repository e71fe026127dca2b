"""The physics on single values is plain ``math`` (issue 12): the same numbers as the numpy code it replaced.

The functions below marked OLD are the numpy versions as they were before issue 12, copied here as the
reference (they are nowhere else: the package has one implementation of each law). Every rewritten
function is compared with its old version on a grid of inputs with the edge cases the models meet: zero
speed, a locked wheel, negative (traction) slip, v_r crossing zero, signed zeros, tiny and huge steps.
The tolerance is the issue's, 1e-12 relative, where a law calls exp, expm1, sin or atan: the C library's
and numpy's may differ in the last bit on some machines (numpy has its own AVX-512 loops; on the
2-core AVX2 development machine every value here was equal to the last bit). Laws of plain arithmetic
(the slip, the table lookups, the PI and rule-based samples) are IEEE-deterministic and must be equal
to the last bit everywhere; those tests assert that.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import replace

import numpy as np
import pytest

from abs_physics import bang_bang, lugre, lugre_lumped, lugre_steady, magic_formula, pi_controller, rule_based
from abs_physics import slip, slip_table, sliding_mode, tables
from abs_physics.lugre_steady import peak_table
from abs_physics.presets import LUGRE_PRESETS, MAGIC_FORMULA_PRESETS, PI_PRESETS, SMC_PRESETS, lugre_params

RTOL = 1e-12

# ----------------------------------------------------------------------------- OLD: the numpy versions


def old_stribeck(v_r, p):
    return p.mu_c + (p.mu_s - p.mu_c) * np.exp(-np.abs(np.asarray(v_r) / p.v_s) ** p.stribeck_exponent)


def old_viscous(v_r, theta, p):
    return (p.sigma2 / theta if p.theta_scales_sigma2 else p.sigma2) * v_r


def old_bristle_decay_rate(v_r, theta, p):
    return theta * p.sigma0 * np.abs(v_r) / old_stribeck(v_r, p)


def old_relax_fraction(rate, h):
    rate = np.asarray(rate, dtype=float)
    x = rate * h
    small = x < 1e-12
    safe = np.where(small, 1.0, rate)
    return np.where(small, h * (1.0 - 0.5 * x), -np.expm1(-x) / safe)


def old_z_rate(z, v_r, theta, p):
    return v_r - old_bristle_decay_rate(v_r, theta, p) * z


def old_z_step(z, v_r, h, theta, p):
    a = old_bristle_decay_rate(v_r, theta, p)
    return z + (v_r - a * z) * old_relax_fraction(a, h)


def old_lumped_mu(z, v_r, theta, p):
    return p.sigma0 * z + p.sigma1 * old_z_rate(z, v_r, theta, p) + old_viscous(v_r, theta, p)


def old_steady_z(v_r, theta, p):
    return np.sign(v_r) * old_stribeck(v_r, p) / (theta * p.sigma0)


def old_lumped_steady_mu(v_r, theta, p):
    return np.sign(v_r) * old_stribeck(v_r, p) / theta + old_viscous(v_r, theta, p)


def old_phi(x):
    x = np.asarray(x, dtype=float)
    small = x < 1e-12
    with np.errstate(invalid="ignore", divide="ignore"):
        value = np.where(np.isinf(x), 0.0, -np.expm1(-x) / np.where(small, 1.0, x))
    return np.where(small, 1.0 - 0.5 * x, value)


def old_steady_mu(v_r, rim_speed, theta, p, edges=2):
    v_r = np.asarray(v_r, dtype=float)
    rim_speed = np.abs(np.asarray(rim_speed, dtype=float))
    g_t = old_stribeck(v_r, p) / theta
    gamma = 1.0 - p.sigma1 * np.abs(v_r) / g_t
    with np.errstate(divide="ignore", invalid="ignore"):
        eta = np.where(v_r == 0.0, 0.0, np.abs(v_r) / rim_speed)
    x = p.sigma0 * (p.L / edges) * eta / g_t
    return np.sign(v_r) * g_t * (1.0 - gamma * old_phi(x)) + old_viscous(v_r, theta, p)


def old_braking_mu_steady(slip_, v, theta, p, edges=2):
    v_r, rim_speed = -np.asarray(slip_, dtype=float) * np.asarray(v, dtype=float), \
        (1.0 - np.asarray(slip_, dtype=float)) * np.asarray(v, dtype=float)
    return -old_steady_mu(v_r, rim_speed, theta, p, edges)


def old_relative_velocity(v, omega, R):
    return R * np.asarray(omega) - np.asarray(v)


def old_iso_slip(v, omega, R, v_eps):
    return old_relative_velocity(v, omega, R) / np.maximum(np.abs(v), v_eps)


def old_braking_slip(v, omega, R, v_eps):
    return -old_iso_slip(v, omega, R, v_eps)


def old_mf_factors(Fz, c):
    fz = np.asarray(Fz, dtype=float) / 1000.0
    D = c.a1 * fz**2 + c.a2 * fz
    B = (c.a3 * fz**2 + c.a4 * fz) / (c.C * D * np.exp(c.a5 * fz))
    E = c.a6 * fz**2 + c.a7 * fz + c.a8
    return B, c.C, D, E


def old_mf_longitudinal_force(kappa, Fz, theta, c):
    B, C, D, E = old_mf_factors(Fz, c)
    s = 100.0 * np.asarray(kappa, dtype=float)
    phi = (1.0 - E) * s + (E / B) * np.arctan(B * s)
    return D * np.sin(C * np.arctan(B * phi)) / theta


def old_mf_mu(kappa, Fz, theta, c):
    fz = np.maximum(np.asarray(Fz, dtype=float), 1e-3)
    return old_mf_longitudinal_force(kappa, fz, theta, c) / fz


def old_mf_braking_mu(slip_, Fz, theta, c):
    return -old_mf_mu(-np.asarray(slip_, dtype=float), Fz, theta, c)


def old_table_mu(kappa, theta, table):
    slips, mus = table
    kappa = np.asarray(kappa, dtype=float)
    return -np.sign(-kappa) * np.interp(np.abs(kappa), slips, mus) / theta


def old_table_braking_mu(slip_, theta, table):
    return -old_table_mu(-np.asarray(slip_, dtype=float), theta, table)


def old_evaluate(x, xs, ys, interpolation=tables.LINEAR):
    xs, ys = np.asarray(xs), np.asarray(ys)
    i = int(np.searchsorted(xs, x, side="right"))
    if i == 0:
        return float(ys[0])
    if i == len(xs) or interpolation == tables.PREVIOUS:
        return float(ys[i - 1])
    x0, x1 = xs[i - 1], xs[i]
    return float(ys[i - 1] + (ys[i] - ys[i - 1]) * (x - x0) / (x1 - x0))


def old_smc_sample(state, z, v, omega, Tb_driver, lam_max, p):
    q = p.lugre
    x1, x2, x3 = z, v, p.R * omega - v
    Cav = p.Ca / p.M
    a = -(p.G + p.M * p.G * p.R**2 / p.J)
    f1 = q.sigma0 * abs(x3) / float(old_stribeck(x3, q)) * x1
    f2 = p.G * (q.sigma0 * x1 + (q.sigma1 + q.sigma2) * x3) - Cav * x2**2
    f3 = a * q.sigma0 * x1 + (a * q.sigma1 - p.G * q.sigma2) * x3 + Cav * x2**2 - p.sigma_omega * (x2 + x3) / p.J
    s = x3 + p.delta * lam_max * x2
    beta1 = -(a * q.sigma1 * f1 + p.delta * p.G * q.sigma1 * f1 * lam_max)
    beta2 = f3 + p.delta * lam_max * f2 + p.delta * x2 * (lam_max - state.lam_prev) / p.Ts
    sat = lambda x: float(np.clip(x, -1.0, 1.0))  # noqa: E731
    Pb = p.Ka * s + beta1 * p.rho1 * sat(s * beta1 / p.phi1) + beta2 * p.rho2 * sat(s * beta2 / p.phi2)
    Pb = min(Pb, p.Pb_max)
    torque = max(p.Kb * Pb, 0.0)
    active = True
    if p.modulating:
        active = torque < Tb_driver
        torque = min(torque, max(Tb_driver, 0.0))
    return sliding_mode.SMCState(lam_max, Pb, torque, p.delta * lam_max, active, s)


def old_pi_sample(state, v, omega, Tb_driver, lam_star, p):
    PIState = pi_controller.PIState
    if abs(v) < p.v_eps:
        if p.modulating:
            cap = max(Tb_driver, 0.0)
            return PIState(cap, cap, state.slip_ref, False)
        return replace(state, active=False)
    # issue 14: the slip from unsigned speeds (slip.measured_braking_slip), the conditional anti-windup below
    measured = float(old_braking_slip(abs(v), abs(omega), p.R, p.v_eps))
    ref = min(lam_star, p.slip_max)
    error = ref - measured
    integral = state.integral + p.Ki * p.Ts * error
    command = p.Kp * error + integral
    cap = max(Tb_driver, 0.0) if p.modulating else p.Tb_max
    if p.modulating and command >= cap:
        return PIState(cap - p.Kp * error, cap, ref, False)
    if p.anti_windup and ((command > cap and error > 0.0) or (command < 0.0 and error < 0.0)):
        integral = state.integral
        command = p.Kp * error + integral
    return replace(state, integral=integral, Tb_cmd=min(max(command, 0.0), cap), slip_ref=ref, active=True)


def old_rule_sample(state, omega, Tb_driver, p):
    rb = rule_based
    rim = p.R * omega
    previous = omega if math.isnan(state.omega_prev) else state.omega_prev
    raw = p.R * (omega - previous) / p.Ts
    weight = p.Ts / (p.tau_f + p.Ts)
    a_w = state.a_wheel + weight * (raw - state.a_wheel)
    time = state.time + p.Ts
    decel, peak_speed, peak_time = state.decel, state.peak_speed, state.peak_time
    if state.a_wheel > 0.0 >= a_w and state.slip < 0.5 * p.slip_1:
        if not math.isnan(peak_time) and time - peak_time > 0.05 and rim < peak_speed:
            decel = min(max((peak_speed - rim) / (time - peak_time), 0.3), p.a_ref)
        peak_speed, peak_time = rim, time
    v_ref = max(rim, state.v_ref - 1.2 * decel * p.Ts)
    slip_ = (v_ref - rim) / v_ref if v_ref > 1e-6 else 0.0
    base = dict(v_ref=v_ref, omega_prev=omega, a_wheel=a_w, decel=decel, peak_speed=peak_speed,
                peak_time=peak_time, time=time, slip=slip_)
    if Tb_driver <= 0.0 or v_ref < p.v_off:
        return replace(state, phase=rb.BUILD, valve=rb.VALVE[rb.BUILD], active=False, **base)
    recovered = a_w > p.a_plus or slip_ < 0.3 * p.slip_1
    spun_up = False if state.phase == rb.DUMP else (state.spun_up or recovered)
    phase = rb._next_phase(state.phase, a_w, slip_, spun_up, p)
    valve = -1 if (phase == rb.HOLD2 and not spun_up and a_w < p.a_plus) else rb.VALVE[phase]
    return replace(state, phase=phase, valve=valve, spun_up=spun_up, active=state.active or phase != rb.BUILD,
                   **base)


# ----------------------------------------------------------------------------- the grid

P = lugre_params(LUGRE_PRESETS["table-4.2"].values)
P_SCALED = replace(lugre_params(LUGRE_PRESETS["table-3.1-corrected"].values), stribeck_exponent=0.8, theta_scales_sigma2=True)
TIRES = (P, P_SCALED)
MF = magic_formula.coefficients(MAGIC_FORMULA_PRESETS["table-b.5"].values)
R = 0.326

# v_r from a locked wheel at 30 m/s to traction, through signed zeros and round-off-sized values
V_R = (-30.0, -12.0, -3.0, -0.2, -1e-9, -5e-324, -0.0, 0.0, 5e-324, 1e-9, 0.7, 12.0, 40.0)
THETA = (0.6, 1.0, 2.5, 8.0)
Z = (-0.01, -1e-5, 0.0, 1e-4, 0.005)
H = (0.0, 1e-9, 1e-6, 1e-3, 0.1, 10.0)
# (v, omega): standstill, rolling, braking, locked, spinning, reversing
WHEELS = tuple((v, w) for v in (0.0, 0.05, 0.1, 1.0, 20.0, 30.0, -5.0)
               for w in (0.0, v / R, 0.9 * v / R, 1.1 * v / R + 1.0, -3.0, 1e-12))
SLIPS = (-1.0, -0.3, -0.05, -1e-12, 0.0, 1e-12, 0.01, 0.1, 0.2, 0.5, 1.0, 1.7)
RIMS = (0.0, 1e-9, 0.5, 18.0, 30.0)


def same(new, old) -> bool:
    """Equal to RTOL relative (exact at zero), of the same type family: a Python float, not a numpy one."""
    old = float(old)
    if not isinstance(new, float) or isinstance(new, np.floating):
        return False
    if math.isnan(old):
        return math.isnan(new)
    return new == old or abs(new - old) <= RTOL * abs(old)


def check(pairs, exact: bool = False) -> None:
    """Assert every (inputs, new, old) agrees to RTOL, or to the last bit if ``exact``."""
    bad = [(args, new, float(old)) for args, new, old in pairs if not same(new, old)
           or (exact and new != float(old) and not math.isnan(new))]
    assert not bad, f"{len(bad)} of {len(pairs)} differ, e.g. {bad[:3]}"


# ----------------------------------------------------------------------------- the laws


def test_stribeck_decay_rate_and_relax_fraction():
    pairs = []
    for p, v_r in itertools.product(TIRES, V_R):
        pairs.append(((v_r,), lugre.stribeck(v_r, p), old_stribeck(v_r, p)))
        for theta in THETA:
            pairs.append(((v_r, theta), lugre.bristle_decay_rate(v_r, theta, p), old_bristle_decay_rate(v_r, theta, p)))
    for rate, h in itertools.product((0.0, 1e-12, 1e-3, 1.0, 7967.3, 1e8), H):
        pairs.append(((rate, h), lugre.relax_fraction(rate, h), old_relax_fraction(rate, h)))
    check(pairs)


def test_sign_is_numpys_on_one_value():
    for x in (-2.0, -5e-324, -0.0, 0.0, 5e-324, 3.0, math.inf, -math.inf):
        assert lugre.sign(x) == float(np.sign(x))


def test_lumped_tire_step_rate_mu_and_steady_state():
    pairs = []
    for p, v_r, theta in itertools.product(TIRES, V_R, THETA):
        pairs.append(((v_r, theta), lugre_lumped.steady_z(v_r, theta, p), old_steady_z(v_r, theta, p)))
        pairs.append(((v_r, theta), lugre_lumped.steady_mu(v_r, theta, p), old_lumped_steady_mu(v_r, theta, p)))
        for z in Z:
            pairs.append(((z, v_r, theta), lugre_lumped.z_rate(z, v_r, theta, p), old_z_rate(z, v_r, theta, p)))
            pairs.append(((z, v_r, theta), lugre_lumped.mu(z, v_r, theta, p), old_lumped_mu(z, v_r, theta, p)))
            for h in H:
                pairs.append(((z, v_r, h, theta), lugre_lumped.z_step(z, v_r, h, theta, p),
                              old_z_step(z, v_r, h, theta, p)))
    check(pairs)
    slips = np.linspace(-0.5, 1.0, 301)
    v_r = -slips * 20.0
    assert np.array_equal(lugre_lumped.steady_mu_array(v_r, 0.8, P), old_lumped_steady_mu(v_r, 0.8, P))


def test_steady_lugre_phi_and_mu():
    pairs = [((x,), lugre_steady.phi(x), old_phi(x)) for x in (0.0, 1e-13, 1e-12, 1e-6, 0.5, 3.0, 800.0, math.inf)]
    for p, v_r, rim, theta, edges in itertools.product(TIRES, V_R, RIMS, THETA, (1, 2)):
        pairs.append(((v_r, rim, theta, edges), lugre_steady.steady_mu(v_r, rim, theta, p, edges),
                      old_steady_mu(v_r, rim, theta, p, edges)))
        pairs.append(((v_r, -rim, theta, edges), lugre_steady.steady_mu(v_r, -rim, theta, p, edges),
                      old_steady_mu(v_r, -rim, theta, p, edges)))
    check(pairs)


def test_steady_lugre_curves_on_arrays_are_unchanged():
    """The curves (arrays: the controllers' peak tables come from them) are the old code, bit for bit."""
    s, v = np.linspace(0.0, 1.0, 401)[None, :], np.array([0.05, 1.0, 20.0, 30.0, 80.0])[:, None]
    for p, theta, edges in itertools.product(TIRES, THETA, (1, 2)):
        assert np.array_equal(lugre_steady.braking_mu(s, v, theta, p, edges),
                              old_braking_mu_steady(s, v, theta, p, edges))
        assert np.array_equal(lugre_steady.phi_array(s * 30), old_phi(s * 30))


def test_slip_kinematics():
    pairs = []
    for (v, w), v_eps in itertools.product(WHEELS, (0.1, 1e-3, 0.5)):
        pairs.append(((v, w), slip.relative_velocity(v, w, R), old_relative_velocity(v, w, R)))
        pairs.append(((v, w, v_eps), slip.iso_slip(v, w, R, v_eps), old_iso_slip(v, w, R, v_eps)))
        pairs.append(((v, w, v_eps), slip.braking_slip(v, w, R, v_eps), old_braking_slip(v, w, R, v_eps)))
    check(pairs, exact=True)


def test_magic_formula_factors_force_and_mu():
    pairs = []
    for Fz in (0.0, 1e-6, 1.0, 2000.0, 4071.15, 6000.0):
        for new, old in zip(magic_formula.factors(max(Fz, 1e-3), MF), old_mf_factors(max(Fz, 1e-3), MF)):
            pairs.append(((Fz,), float(new), old))
        for kappa, theta in itertools.product(SLIPS, THETA):
            pairs.append(((kappa, Fz, theta), magic_formula.mu(kappa, Fz, theta, MF), old_mf_mu(kappa, Fz, theta, MF)))
            if Fz > 0.0:
                pairs.append(((kappa, Fz, theta), magic_formula.longitudinal_force(kappa, Fz, theta, MF),
                              old_mf_longitudinal_force(kappa, Fz, theta, MF)))
    check(pairs)
    s = np.linspace(-0.2, 1.0, 241)[None, :] + 0.0 * np.array([5.0, 20.0])[:, None]
    for Fz in (0.0, 4071.15):
        new, old = magic_formula.braking_mu(s, Fz, 0.8, MF), old_mf_braking_mu(s, Fz, 0.8, MF)
        assert np.allclose(new, old, rtol=RTOL, atol=0.0)  # its factors are the scalar ones (math.exp)


def test_slip_table_mu_and_lookup():
    table = slip_table.slip_table(slip_table.SIMULINK_TABLE)
    jumpy = slip_table.slip_table("0 0; 0.1 0.9; 0.1 0.6; 0.3 0.7; 0.3 0.7")
    pairs = []
    for t in (table, jumpy):
        for kappa, theta in itertools.product(SLIPS + (0.1, -0.1, 0.3, 0.05, 0.125), THETA):
            pairs.append(((kappa, theta), slip_table.mu(kappa, theta, t), old_table_mu(kappa, theta, t)))
    check(pairs, exact=True)
    s = np.linspace(-0.5, 1.5, 401)
    assert np.array_equal(slip_table.braking_mu(s, 1.3, jumpy), old_table_braking_mu(s, 1.3, jumpy))


def test_interpolate_is_numpys_interp_and_evaluate_is_unchanged():
    xs, ys = (0.0, 0.5, 0.5, 1.0, 2.5, 2.5, 4.0), (1.0, 2.0, 7.0, -3.0, 0.25, 0.5, 0.5)
    rng = np.random.default_rng(12)
    points = [-1.0, -0.0, 0.0, 0.5, 1.0, 2.5, 4.0, 5.0, math.nextafter(0.5, 0.0), math.nextafter(2.5, 9.0),
              *rng.uniform(-0.5, 4.5, 500).tolist()]
    pairs = []
    for x in points:
        pairs.append(((x,), tables.interpolate(x, xs, ys), np.interp(x, xs, ys)))
        for how in (tables.LINEAR, tables.PREVIOUS):
            pairs.append(((x, how), tables.evaluate(x, xs, ys, how), old_evaluate(x, xs, ys, how)))
    check(pairs, exact=True)
    assert math.isnan(tables.interpolate(math.nan, xs, ys)) and tables.interpolate(0.3, (1.0,), (2.0,)) == 2.0


def test_peak_table_lookup_is_the_interp_it_replaced():
    table = peak_table(P, 2, 1.0)
    speeds, slips_ = np.array(table.speeds), np.array(table.slips)
    for v in (-1.0, 0.0, 0.05, 0.07, 1.0, 12.345, 20.0, 29.99, 80.0, 100.0):
        assert table.slip(v) == float(np.interp(v, speeds, slips_))


# ----------------------------------------------------------------------------- the controllers' samples


def test_sliding_mode_sample():
    values = {**SMC_PRESETS["thesis-as-coded"].values, "modulating": False}
    for modulating in (False, True):
        p = sliding_mode.SMCParams.from_values({**values, "modulating": modulating})
        state = sliding_mode.SMCState(lam_prev=0.12)
        for (v, w), z, Tb in itertools.product(WHEELS, Z, (0.0, 800.0, 5000.0)):
            new = sliding_mode.sample(state, z, v, w, Tb, 0.13, p)
            old = old_smc_sample(state, z, v, w, Tb, 0.13, p)
            assert new.active == old.active, (v, w, z, Tb)
            check([((v, w, z, Tb, name), getattr(new, name), getattr(old, name))
                   for name in ("lam_prev", "Pb", "Tb_cmd", "slip_ref", "surface")])


def test_pi_sample():
    base = {**PI_PRESETS["consistent"].values, "Tb_max": 3000.0, "modulating": False, "R": R}
    for modulating, anti_windup in itertools.product((False, True), (False, True)):
        p = pi_controller.PIParams.from_values({**base, "modulating": modulating, "anti_windup": anti_windup})
        for (v, w), Tb, integral in itertools.product(WHEELS, (0.0, 900.0, 5000.0), (-200.0, 0.0, 1500.0)):
            state = pi_controller.PIState(integral, 700.0, 0.1, True)
            assert pi_controller.sample(state, v, w, Tb, 0.15, p) == old_pi_sample(state, v, w, Tb, 0.15, p)


def test_rule_based_sample_over_a_run():
    values = {"Ts": 0.005, "a_minus": 15.0, "a_plus": 8.0, "A_plus": 40.0, "slip_1": 0.12, "a_ref": 9.0,
              "tau_f": 0.01, "v_off": 1.0, "R": R}
    p = rule_based.RuleParams.from_values(values)
    new = old = rule_based.initial(25.0 / R, p)
    rng = np.random.default_rng(3)
    omega = 25.0 / R
    for k in range(2000):  # a wheel that dips and recovers, with the driver letting go now and then
        omega = max(omega + rng.normal(-0.4, 3.0), 0.0)
        Tb = 0.0 if k % 300 < 10 else 1500.0
        new, old = rule_based.sample(new, omega, Tb, p), old_rule_sample(old, omega, Tb, p)
        assert repr(new) == repr(old)  # repr: NaN fields (no peak yet) compare equal too


def test_bang_bang_sample_measures_the_same_slip():
    p = bang_bang.BangBangParams(0.2, 135.58, 0.01, 2033.7, 1.0, 0.001, True, 0.381)
    for v, w in WHEELS:
        # unsigned speeds (issue 14: slip.measured_braking_slip)
        expected = 1.0 if p.slip_d - float(old_braking_slip(abs(v), abs(w), p.R, p.v_eps)) >= 0.0 else -1.0
        assert bang_bang.sample(bang_bang.BangBangState(), v, w, p).u == expected


# ----------------------------------------------------------------------------- numpy only where arrays are real


@pytest.mark.parametrize("module", ["lugre", "lugre_lumped", "lugre_steady", "magic_formula", "slip_table", "slip",
                                    "tables", "driver", "road", "quarter_car", "actuator", "pi_controller",
                                    "sliding_mode", "rule_based", "bang_bang", "no_abs"])
def test_single_value_modules_do_not_import_numpy(module):
    """Importing the physics of every FMU but the distributed tire imports no numpy (issue 12, item 6)."""
    import subprocess
    import sys

    code = (f"import sys; import abs_physics.{module}; "
            "sys.exit(3 if 'numpy' in sys.modules else 0)")
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0
