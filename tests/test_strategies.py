"""ABS strategies on the four-wheel car (issue 14): a BrakeCoordinator between the four PI controllers and
the brakes, or one controller per axle, judged on the car's runs."""

import pytest

from abs_cosim import simulate
from abs_cosim.analysis.car_controllers import COORDINATOR, STRATEGY_CHOICES, with_strategy
from abs_cosim.analysis.controllers import with_controller
from abs_cosim.system.assembly import build_system
from abs_cosim.system.loading import load
from abs_cosim.system.scenario import ScenarioError


def _run(name, strategy=None, ymb=False):
    sc = with_controller(load(name), "pi")
    return simulate(sc if strategy is None else with_strategy(sc, strategy, ymb)).metrics


def test_on_a_uniform_road_every_strategy_stops_as_individual_control(built_fmus):
    """Both wheels of an axle ask the same on a uniform road, so no strategy, nor the delay, nor one
    controller per axle changes anything: the stop equals the coordinator-free run's to the last bit
    (the issue asks 1e-6)."""
    alone = _run("car-straight-dry")
    for strategy in STRATEGY_CHOICES:
        m = _run("car-straight-dry", strategy, ymb=strategy == "individual-front-select-low-rear")
        assert m["stopping_distance_m"] == alone["stopping_distance_m"], strategy
        assert m["stop_time_s"] == alone["stop_time_s"], strategy


def test_on_the_mu_split_select_low_trades_the_stop_for_the_yaw(built_fmus):
    """car-split-mu with PI at every wheel (dry left, ice right, theta 1 and 8, split by the road's y):
    - individual control stops in 69.2 m but yaws at 205 deg/s and turns through 446 deg (a spin);
    - select-low on both axles brakes every wheel as the icy one allows: 13 deg/s of yaw, no heading
      change to speak of, and the car has not stopped after 10 s (185 m);
    - the production mix (individual front, select-low rear) lies between them in yaw (38 deg/s) and
      holds the heading (-0.2 deg). Its stop (66.7 m) is the shortest of the three, not between them as
      the issue expected, because the car drifts across the split line onto the dry side (all four
      wheels on dry for 2.6 of its 4.1 s) and the spinning car of individual control slides sideways
      through much of its stop; car-split-mu-sides, below, keeps each wheel on its side."""
    individual = _run("car-split-mu", "individual")
    low = _run("car-split-mu", "select-low")
    mix = _run("car-split-mu", "individual-front-select-low-rear")
    assert low["yaw_rate_peak_dps"] < mix["yaw_rate_peak_dps"] < individual["yaw_rate_peak_dps"]
    assert low["yaw_rate_peak_dps"] == pytest.approx(13.4, abs=0.5)
    assert individual["yaw_rate_peak_dps"] > 150.0 and abs(individual["heading_change_deg"]) > 360.0
    assert abs(mix["heading_change_deg"]) < 5.0 and abs(low["heading_change_deg"]) < 1.0
    assert individual["stopped"] and mix["stopped"] and not low["stopped"]
    assert low["stopping_distance_m"] > 2 * individual["stopping_distance_m"]  # to the end: still moving
    assert mix["stopping_distance_m"] < individual["stopping_distance_m"]


def test_with_each_wheel_on_its_side_the_mix_lies_between(built_fmus):
    """car-split-mu-sides: the same mu-split, but every wheel keeps its side's road wherever the car goes.
    The trade-off is then the one the issue expects: select-low stops longest with the least yaw,
    individual control shortest with the most, and the mix lies between them in both (PI: 105.3 < 115.1
    < 203.0 m; 99.6 > 45.1 > 8.7 deg/s)."""
    individual = _run("car-split-mu-sides", "individual")
    low = _run("car-split-mu-sides", "select-low")
    mix = _run("car-split-mu-sides", "individual-front-select-low-rear")
    assert individual["stopping_distance_m"] < mix["stopping_distance_m"] < low["stopping_distance_m"]
    assert individual["yaw_rate_peak_dps"] > mix["yaw_rate_peak_dps"] > low["yaw_rate_peak_dps"]
    assert individual["stopped"] and mix["stopped"] and not low["stopped"]
    assert individual["stopping_distance_m"] == pytest.approx(105.3, abs=0.1)
    assert mix["stopping_distance_m"] == pytest.approx(115.1, abs=0.1)
    assert low["yaw_rate_peak_dps"] == pytest.approx(8.7, abs=0.1)


def test_per_axle_wiring_reads_the_worse_wheel_and_brakes_both(built_fmus):
    sc = with_strategy(with_controller(load("car-split-mu"), "pi"), "per-axle")
    wires = {str(c) for c in sc.connections}
    assert {"abs_front", "abs_rear", COORDINATOR} <= set(sc.components)
    assert not {"abs_fl", "abs_fr", "abs_rl", "abs_rr"} & set(sc.components)
    assert {f"{COORDINATOR}.omega_front -> abs_front.omega", f"{COORDINATOR}.v_rear -> abs_rear.v",
            "abs_front.Tb_cmd -> act_fl.Tb_cmd", "abs_front.Tb_cmd -> act_fr.Tb_cmd",
            "abs_rear.Tb_cmd -> act_rl.Tb_cmd", "abs_rear.Tb_cmd -> act_rr.Tb_cmd",
            "car.omega_fr -> coord.omega_fr", "car.vx_rl -> coord.v_rl"} <= wires
    build_system(sc).close()  # every input fed or declared


def test_a_strategy_needs_a_controller_at_every_wheel(built_fmus):
    with pytest.raises(ScenarioError, match="no controller at every wheel"):
        with_strategy(load("car-split-mu"), "select-low")


def test_run_with_a_strategy_and_without_a_controller(built_fmus, tmp_path, capsys):
    import json

    from abs_cosim.apps.cli import main

    assert main(["run", "car-split-mu", "--strategy", "select-low", "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "give --controller NAME too" in err
    assert main(["run", "car-straight-dry", "--controller", "pi", "--strategy", "select-low", "--ymb",
                 "--stop-time", "0.5", "--no-plots", "--json", "--out", str(tmp_path / "y")]) == 0
    said = json.loads(capsys.readouterr().out)
    assert said["scenario"] == "car-straight-dry+pi+select-low+ymb" and said["t_end_s"] == pytest.approx(0.5)


def test_compare_runs_every_controller_with_every_strategy(built_fmus, tmp_path, capsys):
    """compare --strategies on the car: the shipped run once, then each controller with each strategy, the
    rows named controller+strategy and equal to the same run made alone."""
    import json

    from abs_cosim.apps.cli import main

    out = tmp_path / "cmp"
    assert main(["compare", "car-straight-dry", "--controllers", "scenario", "pi", "--strategies", "individual",
                 "select-low", "--v0", "15", "--out", str(out), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["controller"] for r in rows] == ["scenario", "pi+individual", "pi+select-low"]
    assert rows[1]["label"].endswith(", individual") and rows[2]["label"].endswith(", select-low")
    alone = simulate(with_strategy(with_controller(load("car-straight-dry"), "pi"), "select-low"), v0=15.0).metrics
    assert rows[2]["stopping_distance_m"] == alone["stopping_distance_m"]
    assert rows[1]["stopping_distance_m"] == rows[2]["stopping_distance_m"]  # a uniform road
    assert (out / "comparison_wheels.png").stat().st_size > 30_000
    assert main(["compare", "car-straight-dry", "--strategies", "select-lowest"]) == 2
    assert "strategies = 'select-lowest'" in capsys.readouterr().err
