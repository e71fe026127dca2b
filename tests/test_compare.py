"""abs-cosim compare and demo, controller swapping, and the Simulink example against its own equations."""

import json

import pytest

from abs_cosim.apps.cli import main
from abs_cosim.analysis.controllers import with_controller
from abs_cosim.system.loading import load
from abs_cosim.system.assembly import build_system

from helpers import run, simulink_example_in_its_own_units


def test_compare_writes_table_json_and_plots(built_fmus, tmp_path, capsys):
    out = tmp_path / "cmp"
    assert main(["compare", "panic-dry", "--controllers", "none", "pi", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "no ABS (the driver's demand)" in text and "PI, lambda* reference" in text
    rows = json.loads((out / "comparison.json").read_text())["controllers"]
    assert [r["controller"] for r in rows] == ["none", "pi"]
    assert rows[1]["stopping_distance_m"] < rows[0]["stopping_distance_m"]
    assert "| controller |" in (out / "comparison.md").read_text()
    assert (out / "comparison.png").stat().st_size > 30_000


def test_compare_on_the_four_wheel_car_shows_its_course_and_its_four_wheels(built_fmus, tmp_path, capsys):
    """A car scenario compared: the car's columns (MFDD, yaw rate, heading, deviation, steering), the shipped
    run's row equal to the same run made alone, per-wheel PI shorter than no ABS and without a locked wheel,
    and the two overlay figures (course; the four slips)."""
    from abs_cosim import simulate
    from abs_cosim.analysis.compare import CAR_COLUMNS

    out = tmp_path / "cmp"
    assert main(["compare", "car-straight-dry", "--controllers", "scenario", "pi", "--v0", "15",
                 "--out", str(out), "--json"]) == 0
    said = json.loads(capsys.readouterr().out)
    rows = json.loads((out / "comparison.json").read_text())["controllers"]
    assert [r["controller"] for r in rows] == ["scenario", "pi"] and rows[0]["label"] == "as shipped (no ABS)"
    alone = simulate("car-straight-dry", v0=15.0).metrics
    assert rows[0]["stopping_distance_m"] == alone["stopping_distance_m"]
    assert rows[0]["mfdd_mps2"] == alone["mfdd_mps2"]
    assert rows[1]["stopping_distance_m"] < 0.95 * rows[0]["stopping_distance_m"]
    assert rows[0]["locked_time_s"] > 0.3 and rows[1]["locked_time_s"] == 0.0
    table = (out / "comparison.md").read_text()
    assert all(m.heading in table for m in CAR_COLUMNS) and "MFDD" in table
    for name in ("comparison.png", "comparison_wheels.png"):
        assert (out / name).stat().st_size > 30_000
    assert [r["stopping_distance_m"] for r in said] == [r["stopping_distance_m"] for r in rows]


@pytest.mark.parametrize("args, message", [
    (["compare", "panic-dry", "--controllers", "fuzzy"], "controllers = 'fuzzy' is not known"),
    (["compare", "thesis-open-loop"], "has no ABS controller"),
])
def test_compare_mistakes(built_fmus, capsys, args, message):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err


def test_swapping_rewires_each_controller(built_fmus):
    base = load("panic-dry")
    rule = with_controller(base, "rule-based")
    wires = {str(c) for c in rule.connections}
    assert "abs.valve -> actuator.valve" in wires and "car.v -> abs.v" not in wires
    assert rule.components["actuator"].parameters["mode"] == 1
    smc = with_controller(base, "smc")
    assert "tire.z -> abs.z" in {str(c) for c in smc.connections}
    assert smc.components["abs"].parameters["J"] == "@car.J" and smc.components["abs"].parameters["modulating"]
    with build_system(smc) as system:  # bound to the car: its J (1.7, the panic stop's wheel alone)
        assert system.components["abs"].parameters["J"] == 1.7
    assert with_controller(load("thesis-pi"), "pi").components["abs"].parameters["modulating"] is False


def test_how_a_controller_is_wired_in_is_its_physics_class(built_fmus, monkeypatch):
    """R, modulating, the plant bindings and the switch-off come from the model's class attributes
    (abs_physics.controller.Controller), read through the registry: no model list in the harness."""
    from abs_cosim.analysis.controllers import label
    from abs_physics.bang_bang import BangBangABS
    from abs_physics.sliding_mode import SlidingModeController

    base = load("panic-dry")
    smc = with_controller(base, "smc").components["abs"].parameters
    assert {k: smc[k] for k in ("R", "modulating", "M", "J", "Ca", "G")} == {
        "R": "@car.R", "modulating": True, "M": "@car.m", "J": "@car.J", "Ca": "@car.Ca", "G": "@car.g"}
    assert "R" not in with_controller(base, "none").components["abs"].parameters  # NoABS.TAKES_RADIUS is False
    monkeypatch.setattr(SlidingModeController, "BINDS", {"M": "m"})
    monkeypatch.setattr(SlidingModeController, "HAS_MODULATING", False)
    monkeypatch.setattr(SlidingModeController, "TAKES_RADIUS", False)
    smc = with_controller(base, "smc").components["abs"].parameters
    assert smc == {"preset": "thesis-as-coded", "M": "@car.m"}
    simulink = load("simulink-absbrake")
    assert with_controller(simulink, "none").components["abs"].fmu == "BangBangABS"  # relay bypassed
    assert with_controller(simulink, "none").components["abs"].parameters["enabled"] is False
    assert label(simulink, "none") == BangBangABS.SWITCH_OFF_LABEL
    monkeypatch.setattr(BangBangABS, "SWITCH_OFF", {})
    assert with_controller(simulink, "none").components["abs"].fmu == "NoABS"
    assert label(simulink, "none") == "no ABS (the driver's demand)"


def test_simulink_example_rebuilt_from_fmus_matches_its_equations(built_fmus):
    distance, time = simulink_example_in_its_own_units()
    m = run("simulink-absbrake").metrics
    assert m["stopping_distance_m"] == pytest.approx(distance, rel=2e-3)
    assert m["stop_time_s"] == pytest.approx(time, rel=2e-3)
