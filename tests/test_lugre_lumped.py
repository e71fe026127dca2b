"""Lumped LuGre (eq. 3.2.1): exact, stable bristle update and its closed-form steady state."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from abs_physics import lugre, lugre_lumped
from abs_physics.presets import LUGRE_PRESETS, lugre_params

P = lugre_params(LUGRE_PRESETS["table-4.2"].values)


def test_stiffness_is_as_large_as_the_issue_says():
    # sigma0 |v_r| / g at |v_r| = 30 m/s: ~8e3 1/s, so an explicit step of 0.1 s would be ~800x unstable.
    assert lugre.bristle_decay_rate(-30.0, 1.0, P) == pytest.approx(7967.3, rel=1e-4)


@pytest.mark.parametrize("z0_factor", [0.0, 2.0, -1.0])
def test_big_step_converges_to_steady_state_without_overshoot(z0_factor):
    """h = 0.1 s at v_r = -30 m/s: every step lands on the steady state's side, monotonically."""
    v_r, h = -30.0, 0.1
    z_ss = float(lugre_lumped.steady_z(v_r, 1.0, P))
    z = z0_factor * z_ss
    history = [z]
    for _ in range(5):
        z = float(lugre_lumped.z_step(z, v_r, h, 1.0, P))
        history.append(z)
    assert history[-1] == pytest.approx(z_ss, rel=1e-14)
    distance = [abs(zi - z_ss) for zi in history]
    assert all(d1 <= d0 for d0, d1 in zip(distance, distance[1:]))
    # no overshoot: never on the far side of z_ss from where it started
    assert all((zi - z_ss) * (history[0] - z_ss) >= -1e-18 for zi in history)


def test_step_is_exact_for_any_subdivision_and_matches_a_stiff_solver():
    v_r, theta, h = -4.0, 0.8, 2e-3
    one = float(lugre_lumped.z_step(0.0, v_r, h, theta, P))
    many = 0.0
    for _ in range(1000):
        many = float(lugre_lumped.z_step(many, v_r, h / 1000, theta, P))
    assert many == pytest.approx(one, rel=1e-12)
    ref = solve_ivp(lambda t, z: [lugre_lumped.z_rate(z[0], v_r, theta, P)], (0, h), [0.0],
                    method="Radau", rtol=1e-12, atol=1e-16)
    assert one == pytest.approx(ref.y[0, -1], rel=1e-8)


@pytest.mark.parametrize("v_r", [-30.0, -3.0, -0.2, 0.7, 12.0])
@pytest.mark.parametrize("theta", [0.6, 1.0, 2.5])
def test_steady_state_equals_closed_form(v_r, theta):
    """After relaxation mu = sgn(v_r) g(v_r)/theta + sigma2 v_r (eq. 3.1.6 with theta)."""
    z = 0.0
    for _ in range(50):
        z = float(lugre_lumped.z_step(z, v_r, 0.05, theta, P))
    g = float(lugre.stribeck(v_r, P))
    closed = np.sign(v_r) * g / theta + P.sigma2 * v_r
    assert float(lugre_lumped.mu(z, v_r, theta, P)) == pytest.approx(closed, rel=1e-12)
    assert float(lugre_lumped.steady_mu(v_r, theta, P)) == pytest.approx(closed, rel=1e-15)


def test_no_slip_keeps_the_bristles():
    assert float(lugre_lumped.z_step(1e-4, 0.0, 0.5, 1.0, P)) == 1e-4
    assert float(lugre_lumped.mu(0.0, 0.0, 1.0, P)) == 0.0


def test_steady_curve_has_no_interior_peak():
    """Erratum 13: on (0, 1] at 20 m/s the largest steady |mu| sits at an end of the interval."""
    slips = np.linspace(1e-4, 1.0, 2000)
    mu = -lugre_lumped.steady_mu_array(-slips * 20.0, 1.0, P)
    i = int(np.argmax(mu))
    assert i in (0, slips.size - 1)
    assert np.all(np.diff(mu[: np.argmin(mu)]) < 0)  # it first falls (Stribeck), then rises (sigma2)
