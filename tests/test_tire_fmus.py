"""The tire FMUs driven through FMPy: steady states, FMU state save/restore, presets, feedthrough."""

import subprocess
import sys

import fmpy
import numpy as np
import pytest

from abs_physics import lugre_distributed, lugre_lumped, lugre_steady, magic_formula, slip
from abs_physics.presets import (LUGRE_PRESETS, MAGIC_FORMULA_PRESETS, QUARTER_CAR_LOAD, WHEEL_RADIUS,
                                 lugre_params)

from conftest import TIRE_MODELS

P = lugre_params(LUGRE_PRESETS["table-4.2"].values)
MF = magic_formula.coefficients(MAGIC_FORMULA_PRESETS["table-b.5"].values)


def physics_steady_mu(model, v, omega, Fz, theta, n_cells=50):
    v_r = float(slip.relative_velocity(v, omega, WHEEL_RADIUS))
    rim = WHEEL_RADIUS * omega
    if model == "LuGreLumpedTire":
        return float(lugre_lumped.steady_mu(v_r, theta, P))
    if model == "LuGreDistributedTire":
        grid = lugre_distributed.patch_grid(n_cells, P.L, 2)
        return lugre_distributed.mu(lugre_distributed.steady_field(v_r, rim, theta, P, grid), v_r, theta, P, grid)
    if model == "LuGreSteadyTire":
        return float(lugre_steady.steady_mu(v_r, rim, theta, P, 2))
    return float(magic_formula.mu(slip.iso_slip(v, omega, WHEEL_RADIUS, 0.1), Fz, theta, MF))


def run(inst, inputs, t_end=0.3, h=1e-3, outputs=("Fx", "mu", "kappa", "z")):
    inst.initialize(**inputs)
    t = 0.0
    for _ in range(int(round(t_end / h))):
        inst.step(t, h)
        t += h
    return dict(zip(outputs, inst.get(*outputs)))


@pytest.mark.parametrize("model", TIRE_MODELS)
@pytest.mark.parametrize("lam, theta", [(0.1, 1.0), (0.35, 0.8), (1.0, 1.5)])
def test_settles_to_the_physics_steady_state(instance, model, lam, theta):
    v, Fz = 20.0, 3500.0
    omega = (1 - lam) * v / WHEEL_RADIUS
    out = run(instance(model), dict(v=v, omega=omega, Fz=Fz, theta=theta))
    expected = physics_steady_mu(model, v, omega, Fz, theta)
    assert out["mu"] == pytest.approx(expected, abs=1e-6)
    assert out["Fx"] == pytest.approx(expected * Fz, abs=1e-6 * Fz)
    assert out["kappa"] == pytest.approx(-lam, abs=1e-12)
    assert out["mu"] < 0  # braking force is negative (ISO 8855)


@pytest.mark.parametrize("model", TIRE_MODELS)
def test_state_save_continue_restore_reproduces(instance, model):
    inst = instance(model)
    inst.initialize(v=25.0, omega=70.0)
    outputs = ("Fx", "mu", "kappa", "z")
    t, h = 0.0, 2e-4
    for _ in range(25):
        inst.step(t, h)
        t += h
    saved = inst.get_state()
    blob = inst.serialize_state(saved)

    def continue_run(target, t0):
        rows, t = [], t0
        for k in range(30):
            target.set(omega=60.0 - k, v=25.0 - 0.01 * k)  # a wheel decelerating into slip
            target.step(t, h)
            t += h
            rows.append(target.get(*outputs))
        return np.array(rows)

    first = continue_run(inst, t)
    inst.set_state(saved)
    again = continue_run(inst, t)
    assert np.array_equal(first, again)
    other = instance(model, "copy")  # a serialised state moves to another instance exactly
    other.initialize()
    other.set_state(other.deserialize_state(blob))
    assert np.array_equal(first, continue_run(other, t))
    inst.free_state(saved)
    if model in ("LuGreLumpedTire", "LuGreDistributedTire"):
        assert np.ptp(first[:, 3]) > 0  # the bristle state really moved


@pytest.mark.parametrize("model", TIRE_MODELS)
def test_default_experiment_is_a_braking_slip_result(built_fmus, model):
    """`fmpy simulate X.fmu` with no argument: 15 % braking slip at 20 m/s under the quarter-car load."""
    result = fmpy.simulate_fmu(str(built_fmus[model]))
    last = result[-1]
    omega = 0.85 * 20.0 / WHEEL_RADIUS
    assert result["time"][-1] == pytest.approx(0.2)
    assert last["kappa"] == pytest.approx(-0.15, abs=1e-12)
    assert last["mu"] == pytest.approx(physics_steady_mu(model, 20.0, omega, QUARTER_CAR_LOAD, 1.0), abs=1e-6)
    assert last["Fx"] < -1500.0


def test_fmpy_command_line_simulates_with_no_argument(built_fmus, tmp_path):
    out = tmp_path / "result.csv"
    done = subprocess.run([sys.executable, "-m", "fmpy", "simulate", str(built_fmus["LuGreLumpedTire"]),
                           "--output-file", str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    rows = out.read_text().splitlines()
    assert rows[0].replace('"', "").split(",")[:5] == ["time", "Fx", "mu", "kappa", "z"]
    assert len(rows) == 202


def test_preset_selects_appendix_c_curve(instance):
    inst = instance("LuGreSteadyTire")
    v, omega = 30.0, 0.84 * 30.0 / WHEEL_RADIUS
    inst.initialize(preset="appendix-c-as-coded", v=v, omega=omega)
    assert inst.get("patch_edges") == 1 and inst.get("preset") == "appendix-c-as-coded"
    v_r = float(slip.relative_velocity(v, omega, WHEEL_RADIUS))
    assert inst.get("mu") == pytest.approx(float(lugre_steady.steady_mu(v_r, WHEEL_RADIUS * omega, 1.0, P, 1)),
                                           rel=1e-14)


def test_parameter_set_by_user_wins_over_preset(instance):
    inst = instance("LuGreSteadyTire")
    inst.initialize(preset="table-3.1-corrected", sigma1=0.9)
    corrected = LUGRE_PRESETS["table-3.1-corrected"].values
    assert inst.get("sigma0") == corrected["sigma0"]   # left at default: the preset's
    assert inst.get("sigma1") == 0.9                   # changed by the user: kept


def test_outputs_feed_through_within_a_step(instance):
    """Fx depends directly on v and omega (declared in ModelStructure): no doStep needed to see it."""
    inst = instance("LuGreLumpedTire")
    inst.initialize(start_in_steady_state=True)
    before = inst.get("Fx")
    inst.set(omega=40.0)
    after = inst.get("Fx")
    z = inst.get("z")
    v_r = float(slip.relative_velocity(20.0, 40.0, WHEEL_RADIUS))
    assert after != before
    assert after == pytest.approx(float(lugre_lumped.mu(z, v_r, 1.0, P)) * QUARTER_CAR_LOAD, rel=1e-12)


def test_reset_restores_the_start(instance):
    inst = instance("LuGreDistributedTire")
    first = run(inst, dict(omega=40.0), t_end=0.02)
    inst.reset()
    again = run(inst, dict(omega=40.0), t_end=0.02)
    assert first == again


def test_two_instances_are_independent(instance):
    a, b = instance("LuGreLumpedTire", "a"), instance("LuGreLumpedTire", "b")
    a.initialize(omega=10.0, start_in_steady_state=False)  # both from undeflected bristles
    b.initialize(omega=60.0, start_in_steady_state=False)
    for k in range(10):
        a.step(k * 1e-3, 1e-3)
        b.step(k * 1e-3, 1e-3)
    assert a.get("z") < b.get("z") < 0
