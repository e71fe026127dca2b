"""Magic Formula of Appendix B against a hand evaluation at the quarter-car load."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from abs_physics import magic_formula as mf
from abs_physics.peak import peak
from abs_physics.presets import MAGIC_FORMULA_PRESETS, QUARTER_CAR_LOAD

C = mf.coefficients(MAGIC_FORMULA_PRESETS["table-b.5"].values)


def hand_evaluation(Fz_newton):
    """Table B.2 with Table B.5's F_x row, written out: F_z in kN, slip in percent."""
    fz = Fz_newton / 1000.0
    D = -21.3 * fz**2 + 1144 * fz
    Cs = 1.65
    B = (49.6 * fz**2 + 226 * fz) / (Cs * D * math.exp(0.069 * fz))
    E = -0.006 * fz**2 + 0.056 * fz + 0.486
    # The peak of D sin(C atan(B phi)) is D, reached where C atan(B phi) = pi/2.
    phi_star = math.tan(math.pi / (2 * Cs)) / B
    s_star = brentq(lambda s: (1 - E) * s + (E / B) * math.atan(B * s) - phi_star, 0.0, 100.0, xtol=1e-14)
    return D / Fz_newton, s_star / 100.0, (B, D, E)


def test_peak_at_quarter_car_load_matches_hand_evaluation():
    mu_hand, slip_hand, (B, D, E) = hand_evaluation(QUARTER_CAR_LOAD)
    # the numbers themselves, for the reader: 4.071 kN -> D = 4304 N, mu_peak = 1.057 at 10.3 % slip
    assert D == pytest.approx(4304.36, abs=0.01)
    assert mu_hand == pytest.approx(1.0573, abs=1e-4)
    assert slip_hand == pytest.approx(0.1030, abs=1e-4)
    slip, mu = peak(lambda s, v: mf.braking_mu(s + 0 * v, QUARTER_CAR_LOAD, 1.0, C), 20.0)
    assert mu == pytest.approx(mu_hand, abs=1e-12)
    assert slip == pytest.approx(slip_hand, abs=1e-7)


def test_factors_match_hand_evaluation_at_other_loads():
    for load in (2000.0, 6000.0):
        _, _, (B, D, E) = hand_evaluation(load)
        b, c, d, e = mf.factors(load, C)
        assert (b, c, d, e) == pytest.approx((B, 1.65, D, E), rel=1e-14)


def test_iso_sign_and_symmetry():
    kappa = np.linspace(-1, 1, 41)
    fx = np.array([mf.longitudinal_force(k, QUARTER_CAR_LOAD, 1.0, C) for k in kappa])
    assert np.allclose(fx, -fx[::-1])
    assert np.all(fx[kappa < 0] < 0)  # braking force is negative (ISO 8855)
    assert mf.longitudinal_force(0.0, QUARTER_CAR_LOAD, 1.0, C) == 0.0


def test_theta_scales_the_force():
    assert mf.mu(-0.2, QUARTER_CAR_LOAD, 2.0, C) == pytest.approx(0.5 * mf.mu(-0.2, QUARTER_CAR_LOAD, 1.0, C))


def test_zero_load_takes_the_light_load_limit():
    """At F_z = 0 the formula is 0/0; mu takes its limit, the value at vanishing load."""
    at_zero = mf.mu(-0.1, 0.0, 1.0, C)
    assert at_zero == pytest.approx(mf.mu(-0.1, 1.0, 1.0, C), rel=1e-3)
    B0, E0, s = 226 / (1.65 * 1144), 0.486, 10.0  # F_z -> 0: D/F_z -> a2, B -> a4/(C a2), E -> a8
    phi = (1 - E0) * s + E0 / B0 * np.arctan(B0 * s)
    assert at_zero == pytest.approx(-1.144 * np.sin(1.65 * np.arctan(B0 * phi)), rel=1e-5)


# ------------------------------------------------------------ the lateral channel (issue 13)
TIRE = mf.MagicFormulaTire.from_values(mf.MagicFormulaTire.default_values())
CY, CZ = TIRE.side_force, TIRE.aligning_torque


def side_force_by_hand(alpha_deg, Fz_newton, gamma_deg=0.0):
    """Table B.4 with Tables B.5-B.6's F_y row, written out: F_z in kN, angles in degrees."""
    fz = Fz_newton / 1000.0
    D = -22.1 * fz**2 + 1011 * fz
    C_ = 1.30
    B = 1078 * math.sin(1.82 * math.atan(0.208 * fz)) / (C_ * D) * (1 - 0.022 * abs(gamma_deg))
    E = 0.000 * fz**2 - 0.354 * fz + 0.707
    a = alpha_deg + 0.028 * gamma_deg
    phi = (1 - E) * a + (E / B) * math.atan(B * a)
    return D * math.sin(C_ * math.atan(B * phi)) + (0.000 * fz**2 + 14.8 * fz) * gamma_deg


def aligning_torque_by_hand(alpha_deg, Fz_newton, gamma_deg=0.0):
    """Table B.3 with the M_z row (E over 1 - a13 |gamma|: the erratum ``aligning_torque_factors`` states)."""
    fz = Fz_newton / 1000.0
    D = -2.72 * fz**2 - 2.28 * fz
    C_ = 2.40
    B = (-1.86 * fz**2 - 2.73 * fz) / (C_ * D * math.exp(0.110 * fz)) * (1 - 0.030 * abs(gamma_deg))
    E = (-0.01070 * fz**2 + 0.643 * fz - 4.04) / (1 - 0.070 * abs(gamma_deg))
    a = alpha_deg + 0.015 * gamma_deg
    phi = (1 - E) * a + (E / B) * math.atan(B * a)
    return D * math.sin(C_ * math.atan(B * phi)) + (-0.066 * fz**2 + 0.945 * fz) * gamma_deg


def forces(kappa, alpha, Fz=4000.0, theta=1.0, gamma=0.0):
    return mf.combined(kappa, alpha, Fz, theta, gamma, C, CY, CZ)


@pytest.mark.parametrize("Fz", [1500.0, QUARTER_CAR_LOAD, 6500.0])
def test_pure_slip_is_tables_b2_b3_b4_exactly(Fz):
    for kappa in np.linspace(-1.0, 0.4, 57):
        assert forces(kappa, 0.0, Fz) == (mf.longitudinal_force(kappa, Fz, 1.0, C), 0.0, 0.0)
    for alpha in np.radians(np.linspace(-25.0, 25.0, 51)):
        fx, fy, mz = forces(0.0, alpha, Fz)
        assert fx == 0.0
        assert fy == pytest.approx(side_force_by_hand(math.degrees(alpha), Fz), rel=1e-13, abs=1e-9)
        assert mz == pytest.approx(aligning_torque_by_hand(math.degrees(alpha), Fz), rel=1e-13, abs=1e-9)


def test_camber_shifts_follow_tables_b3_b4():
    """Camber thrust and the camber torque at zero slip angle, and the shifted curves, to the hand values."""
    for gamma_deg in (-4.0, 2.0, 5.0):
        for alpha_deg in (-6.0, 0.0, 3.0):
            fx, fy, mz = forces(0.0, math.radians(alpha_deg), 3500.0, gamma=math.radians(gamma_deg))
            assert fy == pytest.approx(side_force_by_hand(alpha_deg, 3500.0, gamma_deg), rel=1e-12)
            assert mz == pytest.approx(aligning_torque_by_hand(alpha_deg, 3500.0, gamma_deg), rel=1e-12)


def test_cornering_stiffness_is_bcd_of_table_b4():
    """dF_y/dalpha at alpha = 0 is BCD = a3 sin(a4 arctan(a5 F_z)): 1027.3 N/deg at 4 kN; dM_z/dalpha is
    the torque's BCD = (a3 F_z^2 + a4 F_z) e^(-a5 F_z): -26.2 N m/deg (restoring, ISO 8855)."""
    h = 1e-7
    for Fz in (2000.0, 4000.0, 6000.0):
        fz = Fz / 1000
        slope_y = (forces(0.0, h, Fz)[1] - forces(0.0, -h, Fz)[1]) / (2 * h)
        slope_z = (forces(0.0, h, Fz)[2] - forces(0.0, -h, Fz)[2]) / (2 * h)
        assert slope_y == pytest.approx(1078 * math.sin(1.82 * math.atan(0.208 * fz)) * 180 / math.pi, rel=1e-6)
        assert slope_z == pytest.approx((-1.86 * fz**2 - 2.73 * fz) * math.exp(-0.110 * fz) * 180 / math.pi,
                                        rel=1e-6)
    assert 1078 * math.sin(1.82 * math.atan(0.208 * 4)) == pytest.approx(1027.33, abs=0.01)


def test_combined_slip_stays_within_the_friction_limit_and_keeps_the_signs():
    """|F| <= max(D_x, D_y) / theta on a dense grid; braking takes side force away and cornering brake
    force; F_x even and F_y odd in alpha; both shrink as the other slip grows (the friction ellipse)."""
    worst = 0.0
    for Fz in (1000.0, 4000.0, 8000.0):
        D_x, D_y = mf.factors(Fz, C)[2], mf.side_force_factors(Fz, 0.0, CY)[2]
        for theta in (1.0, 4.0):
            for kappa in np.linspace(-1.0, 0.5, 31):
                for alpha in np.radians(np.linspace(-30, 30, 31)):
                    fx, fy, _ = forces(kappa, alpha, Fz, theta)
                    worst = max(worst, math.hypot(fx, fy) / (max(D_x, D_y) / theta))
                    fx2, fy2, _ = forces(kappa, -alpha, Fz, theta)
                    assert fx2 == pytest.approx(fx, rel=1e-12, abs=1e-9) and fy2 == pytest.approx(-fy, rel=1e-12, abs=1e-9)
    assert 0.99 < worst <= 1.0 + 1e-12
    a = math.radians(4.0)
    side = [forces(k, a)[1] for k in (0.0, -0.02, -0.05, -0.1, -0.3, -1.0)]
    brake = [forces(-0.1, math.radians(d))[0] for d in (0.0, 2.0, 5.0, 10.0, 20.0)]
    assert all(b < a_ for a_, b in zip(side, side[1:])) and side[-1] > 0
    assert all(b > a_ for a_, b in zip(brake, brake[1:])) and brake[-1] < 0


def test_the_fmu_reads_its_slip_angle_from_vy(instance):
    """vy = -v tan(alpha): the FMU's F_y and M_z are ``combined``'s at that slip angle; unfed, vy = 0."""
    inst = instance("MagicFormulaTire")
    inst.setup(0.0)
    inst.enter_initialization()
    inst.exit_initialization()
    v, alpha = 20.0, math.radians(3.0)
    omega = 0.92 * v / TIRE.R
    inst.set(v=v, omega=omega, Fz=4000.0, theta=1.25)
    assert list(inst.get("Fy", "Mz", "alpha")) == [0.0, 0.0, 0.0]
    inst.set(vy=-v * math.tan(alpha))
    fx, fy, mz = mf.combined(TIRE.R * omega / v - 1.0, alpha, 4000.0, 1.25, 0.0, C, CY, CZ)
    got = inst.get("Fx", "Fy", "Mz", "alpha")
    assert got == pytest.approx([fx, fy, mz, alpha], rel=1e-12)
    assert got[1] > 0 and got[2] < 0  # ISO 8855: side force to the left, torque restoring


def _five_point(f, x, h):
    """f'(x) by the fourth-order central difference (truncation h^4 f^(5) / 30)."""
    return (-f(x + 2 * h) + 8 * f(x + h) - 8 * f(x - h) + f(x - 2 * h)) / (12 * h)


@pytest.mark.parametrize("camber_deg", [0.0, 2.0])
def test_the_tires_partials_equal_differences_of_its_outputs(camber_deg):
    """``MagicFormulaTire.partials`` (analytic, ``magic_formula_slopes``) against fourth-order central
    differences of its own outputs in every input, on a grid that crosses both zero-slip lines, a speed
    below v_eps, reversing, loads under the 1 mN floor and up to 9 kN, and two road factors: within 1e-6
    of the slope plus the rounding of the outputs (64 ulps over the step)."""
    values = mf.MagicFormulaTire.default_values()
    values["camber"] = math.radians(camber_deg)
    tire = mf.MagicFormulaTire.from_values(values)
    checked = 0
    for v in (20.0, 0.05, -3.0):
        for vy in (0.0, 0.7, -2.0):
            for slip in (0.0, 0.03, 0.2, 1.0):
                for Fz in (0.0005, 800.0, 4071.0, 9000.0):
                    for theta in (1.0, 3.0):
                        u = {"v": v, "vy": vy, "omega": (1 - slip) * v / tire.R, "Fz": Fz, "theta": theta}
                        partials = tire.partials(0.0, [], u)
                        for name in u:
                            h = 1e-7 * max(1.0, abs(u[name]))  # the camber kink of M_z is 1e-4 m/s away in vy
                            if name == "Fz" and Fz < 1e-3:
                                h = 1e-8  # the floor's kink is at 1 mN
                            for out in ("Fx", "Fy", "Mz", "mu", "kappa", "alpha"):
                                def y(s):
                                    return tire.outputs(0.0, [], {**u, name: s})[out]
                                quotient = _five_point(y, u[name], h)
                                allowed = 1e-6 * abs(quotient) + 64 * np.finfo(float).eps * max(1.0, abs(y(u[name]))) / h
                                assert abs(partials[out].get(name, 0.0) - quotient) <= allowed, (out, name, u)
                                checked += 1
    assert checked == 3 * 3 * 4 * 4 * 2 * 5 * 6


def test_the_load_slopes_are_the_factors_slopes():
    """dF_x/dF_z of pure braking by hand from Table B.2: dD/dF_z = (2 a1 f_z + a2) / 1000 is the whole slope
    at the peak (there dF_x/dB = dF_x/dE = 0: the curve is flat in its own slip), so the load slope at the
    peak slip is the peak's: -(2 (-21.3) 4.071 + 1144) / 1000 = -0.97 (braking, ISO sign)."""
    from abs_physics.magic_formula_slopes import combined_slopes

    fz = QUARTER_CAR_LOAD
    B, C_, D, E = mf.factors(fz, C)
    s_peak = mf.peak_slip(B, C_, E) / 100.0
    d_load = combined_slopes(-s_peak, 0.0, fz, 0.0, C, CY, CZ)[2]
    assert d_load[0] == pytest.approx(-(2 * -21.3 * fz / 1000 + 1144) / 1000, rel=1e-9)
    assert d_load[1:] == (0.0, 0.0)  # pure braking: no side force or torque to move
