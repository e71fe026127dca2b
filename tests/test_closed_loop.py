"""Closed loops: the thesis's PI and sliding-mode stops reproduced, co-simulation against the reference,
and every ABS against no ABS on a dry panic stop."""

import numpy as np
import pytest

from abs_cosim.analysis.compare import compare
from abs_cosim.analysis.controllers import with_controller
from abs_cosim.system.loading import load

from helpers import run


# Section 4.5 and 5.5 (REFERENCE.md): distance [m], stop time [s], peak torque [N m].
@pytest.mark.parametrize("v0, distance, time, torque", [(30.0, 63.0, 4.55, 1975.0), (20.0, 32.0, 3.3, 1840.0)])
def test_thesis_pi_stop_is_reproduced_within_1_percent(built_fmus, v0, distance, time, torque):
    m = run("thesis-pi", v0).metrics
    assert m["stopped"]
    assert m["stopping_distance_m"] == pytest.approx(distance, rel=0.01)
    assert m["stop_time_s"] == pytest.approx(time, rel=0.01)
    assert m["peak_torque_Nm"] == pytest.approx(torque, rel=0.01)


@pytest.mark.parametrize("v0, distance", [(30.0, 58.0), (20.0, 26.0)])
def test_thesis_smc_stop_is_reproduced_within_2_percent(built_fmus, v0, distance):
    r = run("thesis-smc", v0)
    assert r.metrics["stopping_distance_m"] == pytest.approx(distance, rel=0.02)
    # the steady pressure "about 1100" of section 5.5: the median of P_b = T_b / K_b mid-stop. Ours is
    # 1180: Appendix D's plant drops sigma2 from the wheel equation (erratum 10), so the thesis's wheel
    # needs sigma2 |v_r| F_z R / K_b ~ 60 less pressure; our port of Appendix D itself gives 1124.
    middle = (r.time > 0.25 * r.time[-1]) & (r.time < 0.75 * r.time[-1])
    assert 1100.0 <= np.median(r["car.Tb"][middle]) / 0.9 <= 1200.0


@pytest.mark.parametrize("scenario, controller", [
    ("thesis-pi", None), ("thesis-smc", None), ("thesis-pi-consistent", None), ("thesis-smc-consistent", None),
    ("simulink-absbrake", None), ("panic-dry", None), ("panic-dry", "smc"),
])
def test_cosimulation_agrees_with_the_reference_within_0_2_percent(built_fmus, scenario, controller):
    sc = load(scenario) if controller is None else with_controller(load(scenario), controller)
    cosim, ref = run(sc), run(sc, engine="reference")
    assert cosim.metrics["stopped"] and ref.metrics["stopped"]
    assert cosim.metrics["stopping_distance_m"] == pytest.approx(ref.metrics["stopping_distance_m"], rel=2e-3)


def test_switching_controller_converges_to_the_reference_as_the_step_shrinks(built_fmus):
    """The rule-based ABS decides on thresholds, so the co-simulation's first-order coupling error with a
    light wheel (J = 1.7) changes its decisions: at 1 ms its distance is 5 % off the reference. It
    converges as the step shrinks (documented in docs/benchmarks.md)."""
    sc = with_controller(load("panic-dry"), "rule-based")
    reference = run(sc, engine="reference").metrics["stopping_distance_m"]
    errors = []
    for h in (1e-3, 5e-4, 2.5e-4):
        sc.step = h
        errors.append(abs(run(sc).metrics["stopping_distance_m"] - reference) / reference)
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 0.01


@pytest.fixture(scope="module")
def panic_dry(built_fmus):
    return compare("panic-dry", ["none", "pi", "smc", "rule-based", "bang-bang"])


def test_every_abs_beats_no_abs_on_a_dry_panic_stop(panic_dry):
    entries = {e.name: e for e in panic_dry.entries}
    baseline = entries["none"].result.metrics["stopping_distance_m"]
    assert entries["none"].result.metrics["locked_time_s"] > 2.0  # without ABS the wheel locks
    for name, entry in entries.items():
        if name == "none":
            continue
        assert entry.result.metrics["stopping_distance_m"] < baseline, name


def test_every_abs_keeps_the_wheel_rolling_above_5_mps(panic_dry):
    for entry in panic_dry.entries:
        r = entry.result
        fast = r[f"{entry.car}.v"] > 5.0
        rolling = np.mean(-r[f"{entry.tire}.kappa"][fast] < 0.95)
        if entry.name == "none":
            assert rolling < 0.5
        else:
            assert rolling >= 0.95, (entry.name, rolling)
