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
