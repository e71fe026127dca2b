"""Each FMU simulates with no argument, and its default experiment shows what the model is for, not a
start-up artefact."""

import fmpy
import numpy as np
import pytest

from abs_physics.presets import WHEEL_RADIUS

from conftest import ALL_MODELS

LUGRE = ("LuGreLumpedTire", "LuGreDistributedTire")


@pytest.mark.parametrize("model", LUGRE)
def test_lugre_default_experiment_starts_in_steady_state(built_fmus, model):
    """`fmpy simulate X.fmu`: 15 % braking slip at 20 m/s held, so the force is steady from t = 0
    (it used to start at mu = -2.13, sigma1 dz/dt of a slip step onto undeflected bristles)."""
    result = fmpy.simulate_fmu(str(built_fmus[model]))
    mu = result["mu"]
    assert mu[0] == pytest.approx(mu[-1], abs=1e-9)  # the end is the steady state (test_tire_fmus)
    assert -1.0 < mu[0] < -0.4


@pytest.mark.parametrize("model", LUGRE)
@pytest.mark.parametrize("v0", [20.0, 25.0, 26.0])
def test_a_rolling_start_is_undeflected(instance, model, v0):
    """omega0 = v0 / R misses rolling by an ulp for some v0 (25, 26 m/s): still z = 0, not the full
    steady deflection sgn(v_r) g / sigma0 of the smallest slip."""
    inst = instance(model)
    inst.initialize(v=v0, omega=v0 / WHEEL_RADIUS)
    assert inst.get("z") == 0.0
    assert abs(inst.get("mu")) < 1e-12


@pytest.mark.parametrize("model", ALL_MODELS)
def test_every_fmu_simulates_with_no_argument(built_fmus, model):
    result = fmpy.simulate_fmu(str(built_fmus[model]))
    assert len(result) > 10
    assert all(np.all(np.isfinite(result[name])) for name in result.dtype.names)
