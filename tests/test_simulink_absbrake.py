"""simulink-absbrake's run without ABS is MathWorks' (sldemo_absbrake with ctrl = 0).

MathWorks' example text (ModelingAnAntiLockBrakingSystemExample.m): with ctrl = 0 "the wheel locks up
in about seven seconds" and "without ABS, the vehicle skids about an extra 100 feet, taking about
three seconds longer to come to a stop"; with ABS "vehicle speed going to zero in less than 15
seconds". Those are round figures read off the example's plots, so the test holds our run to the
rounding of each: to the nearest second for the times (7 and 3, +-0.5 s) and to the nearest 50 ft for
"about 100 feet" (+-25 ft). We measure 6.83 s, 85.4 ft and 2.81 s; that our runs are the example's
equations (not a look-alike tuned to the round figures) is shown separately, to 0.2 %, against
the equations integrated independently in the example's units (test_compare).
"""

import json

import numpy as np
import pytest

from abs_cosim.apps.cli import main
from abs_cosim.analysis.compare import compare
from abs_cosim.system.roles import LOCKED_SLIP

from helpers import simulink_example_in_its_own_units

FT = 0.3048


@pytest.fixture(scope="module")
def runs(built_fmus):
    entries = {e.name: e for e in compare("simulink-absbrake", ["scenario", "none"]).entries}
    return entries["scenario"], entries["none"]


def slip(result):
    return 1.0 - result["car.omega"] * 0.381 / np.maximum(result["car.v"], 1e-9)


def lock_time(result) -> float:
    return float(result.time[np.argmax(slip(result) > LOCKED_SLIP)])


def test_the_no_abs_run_brakes_through_the_same_hydraulics_with_the_relay_bypassed(runs):
    with_abs, without = runs
    assert "relay bypassed" in without.label and "ctrl = 0" in without.label
    # the same pressure build-up: until the slip first reaches 0.2 (the relay's first switch) both
    # runs are one and the same, where the old baseline (a step to full torque) locked at once
    t, Tb_abs, Tb_off = with_abs.result.time, with_abs.result["car.Tb"], without.result["car.Tb"]
    first_switch = int(np.argmax(slip(with_abs.result) > 0.2))
    assert t[first_switch] > 4.0
    assert np.array_equal(Tb_abs[:first_switch], Tb_off[:first_switch])
    assert not np.array_equal(Tb_abs[:first_switch + 50], Tb_off[:first_switch + 50])
    assert Tb_off[1] == pytest.approx(0.0, abs=0.01)  # the lag: no torque jump at t = 0


def test_mathworks_published_lock_time_and_penalties(runs):
    with_abs, without = runs
    a, b = with_abs.result.metrics, without.result.metrics
    assert a["stop_time_s"] < 15.0  # "vehicle speed going to zero in less than 15 seconds"
    assert lock_time(with_abs.result) > a["stop_time_s"] - 0.5  # with ABS the wheel locks only at the stop
    assert lock_time(without.result) == pytest.approx(7.0, abs=0.5)  # "locks up in about seven seconds"
    extra_ft = (b["stopping_distance_m"] - a["stopping_distance_m"]) / FT
    assert extra_ft == pytest.approx(100.0, abs=25.0)  # "skids about an extra 100 feet"
    assert b["stop_time_s"] - a["stop_time_s"] == pytest.approx(3.0, abs=0.5)  # "about three seconds longer"


def test_the_no_abs_run_matches_the_examples_equations_with_ctrl_0(runs):
    distance, time = simulink_example_in_its_own_units(ctrl=0)
    m = runs[1].result.metrics
    assert m["stopping_distance_m"] == pytest.approx(distance, rel=2e-3)
    assert m["stop_time_s"] == pytest.approx(time, rel=2e-3)


def test_compare_simulink_absbrake_runs_every_controller_that_fits(built_fmus, tmp_path, capsys):
    """It used to stop with 'rule-based drives valves ...': the example has no valve actuator."""
    out = tmp_path / "cmp"
    assert main(["compare", "simulink-absbrake", "--out", str(out)]) == 0
    rows = {r["controller"]: r for r in json.loads((out / "comparison.json").read_text())["controllers"]}
    assert list(rows) == ["scenario", "none", "pi", "smc", "bang-bang"]
    assert rows["none"]["stopping_distance_m"] > rows["scenario"]["stopping_distance_m"] + 20.0
    assert "relay bypassed" in capsys.readouterr().out
