"""Steady-state LuGre curve (eq. 3.4.11): Table 4.3, Appendix C's form, closed-form limits."""

import numpy as np
import pytest

from abs_physics import lugre, lugre_steady
from abs_physics.peak import peak
from abs_physics.presets import LUGRE_PRESETS, WHEEL_RADIUS, lugre_params

P = lugre_params(LUGRE_PRESETS["table-4.2"].values)

# Table 4.3 of the thesis: v, max mu, lambda at max.
TABLE_4_3 = [
    (30.0, 1.0000, 0.1533),
    (26.0, 0.9199, 0.1619),
    (22.0, 0.8400, 0.1732),
    (18.0, 0.7608, 0.1895),
    (14.0, 0.6827, 0.2134),
    (10.0, 0.6070, 0.2516),
]


def test_table_4_3_reproduced_by_factor_2_form():
    v = np.array([row[0] for row in TABLE_4_3])
    slip, mu = peak(lambda s, vv: lugre_steady.braking_mu(s, vv, 1.0, P, edges=2), v)
    for (speed, mu_thesis, slip_thesis), m, s in zip(TABLE_4_3, mu, slip):
        assert abs(m - mu_thesis) <= 5e-4, (speed, m)
        assert abs(s - slip_thesis) <= 5e-4, (speed, s)


def test_appendix_c_form_does_not_give_table_4_3():
    """Erratum 1: without the factor 2 the peak at 30 m/s is 0.740, not 1.000."""
    slip, mu = peak(lambda s, vv: lugre_steady.braking_mu(s, vv, 1.0, P, edges=1), 30.0)
    assert mu == pytest.approx(0.73979, abs=1e-5)
    assert slip == pytest.approx(0.16325, abs=1e-4)


def thesis_grid_lambda_max(V, edges):
    """Appendix C.2.2 / D.2.2 as coded: scan omega in steps of 0.01 rad/s, keep the largest mu."""
    R, s0, s1, s2, mu_s, mu_c, Vs, L = WHEEL_RADIUS, 100, 0.7, 0.011, 0.5, 0.35, 10.0, 0.25
    omega = np.arange(V / R - 0.01, 0.0, -0.01)
    Vr = R * omega - V
    h = mu_c + (mu_s - mu_c) * np.exp(-np.sqrt(np.abs(Vr / Vs)))
    lam = 1 - (R * omega) / V
    eta = -lam / (1 - lam)
    gamma = 1 - (s1 * np.abs(Vr) / h)
    easy1 = (s0 * L) * np.abs(eta)
    if edges == 2:
        mu = h * (1 + (2 * gamma) * (h / easy1) * (np.exp(-easy1 / (2 * h)) - 1)) - s2 * Vr
    else:
        mu = h * (1 + gamma * (h / easy1) * (np.exp(-easy1 / h) - 1)) - s2 * Vr
    i = np.argmax(mu)
    return lam[i], mu[i]


@pytest.mark.parametrize("edges", [1, 2])
@pytest.mark.parametrize("V", [30.0, 20.0, 12.0])
def test_continuous_peak_agrees_with_thesis_grid_search(V, edges):
    lam_grid, mu_grid = thesis_grid_lambda_max(V, edges)
    slip, mu = peak(lambda s, vv: lugre_steady.braking_mu(s, vv, 1.0, P, edges), V)
    assert abs(slip - lam_grid) <= WHEEL_RADIUS * 0.01 / V  # one omega step of the thesis's scan
    assert mu >= mu_grid - 1e-12  # the continuous optimum is at least as high
    assert mu - mu_grid < 1e-6


def test_locked_wheel_limit_is_sliding_friction():
    v = 20.0
    mu_locked = lugre_steady.braking_mu(1.0, v, 1.0, P)
    assert mu_locked == pytest.approx(float(lugre.stribeck(-v, P)) + P.sigma2 * v, rel=1e-14)


def test_free_rolling_gives_zero_and_small_slip_is_linear():
    assert lugre_steady.braking_mu(0.0, 20.0, 1.0, P) == 0.0
    # Slope at lambda -> 0 from expanding eq. 3.4.11 (phi(x) ~ 1 - x/2, gamma ~ 1):
    # sigma0 L / (2 e) from the bristles (e clamped edges) plus (sigma1 + sigma2) v.
    v = 20.0
    for edges in (1, 2):
        slope = lugre_steady.braking_mu(1e-7, v, 1.0, P, edges) / 1e-7
        assert slope == pytest.approx(P.sigma0 * P.L / (2 * edges) + (P.sigma1 + P.sigma2) * v, rel=1e-4)


def test_sign_is_odd_in_slip_velocity():
    v_r = np.linspace(-5, 5, 11)
    rim = 18.0
    assert np.allclose(lugre_steady.steady_mu_array(-v_r, rim, 1.0, P), -lugre_steady.steady_mu_array(v_r, rim, 1.0, P))
    assert [lugre_steady.steady_mu(-x, rim, 1.0, P) for x in v_r] == [-lugre_steady.steady_mu(x, rim, 1.0, P) for x in v_r]


def test_theta_divides_g():
    """theta enters as g/theta (eq. 3.4.1): the same as scaling mu_c and mu_s by 1/theta."""
    theta = 0.6
    scaled = lugre_params({**P.as_dict(), "mu_c": P.mu_c / theta, "mu_s": P.mu_s / theta})
    slips = np.linspace(0.01, 1.0, 50)
    assert np.allclose(lugre_steady.braking_mu(slips, 25.0, theta, P),
                       lugre_steady.braking_mu(slips, 25.0, 1.0, scaled), rtol=1e-13)
    # theta < 1 raises friction (erratum 9)
    assert lugre_steady.braking_mu(0.2, 25.0, 0.6, P) > lugre_steady.braking_mu(0.2, 25.0, 1.0, P)
