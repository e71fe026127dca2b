"""Sweeps: a Dask LocalCluster gives the same metrics as the cases run one by one; an interrupted
sweep resumes with only the missing cases; a bad case is recorded and the others complete."""

import json
import signal
import subprocess
import sys
import time

import pytest

from abs_cosim.analysis.controllers import with_controller
from abs_cosim import simulate
from abs_cosim.system.loading import load
from abs_cosim.system.scenario import ScenarioError
from abs_cosim.sweep.run import METRICS, read_table, run_sweep
from abs_cosim.sweep.grid import from_dict, load as load_grid

SMALL = {
    "name": "small",
    "scenario": "panic-dry",
    "grid": {"controller": ["pi", "none"], "car.v0": [6.0, 8.0], "actuator.tau": [0.005, 0.02]},
}


def _rows(out):
    return {r["case_id"]: r for r in read_table(out).to_pylist()}


def _errors(rows):
    """The failed cases' messages, for an assertion that must say why."""
    return "; ".join(f"{r['case_id']}: {r['error']}" for r in rows.values() if r["status"] != "ok")


def test_dask_sweep_equals_the_cases_run_one_by_one(built_fmus, tmp_path):
    grid = from_dict(SMALL)
    summary = run_sweep(grid, tmp_path / "sweep", workers=2)
    rows = _rows(tmp_path / "sweep")
    assert (summary.total, summary.ran, summary.failed, summary.skipped) == (8, 8, 0, 0), _errors(rows)
    assert len(rows) == 8 and len({r["worker"] for r in rows.values()}) == 2  # both workers took cases
    for case in grid.cases():
        alone = simulate(with_controller(load("panic-dry"), case.values["controller"]),
                         start_values={"car": {"v0": case.values["car.v0"]},
                                       "actuator": {"tau": case.values["actuator.tau"]}}).metrics
        row = rows[case.id]
        assert row["status"] == "ok" and row["controller"] == case.values["controller"]
        for m in METRICS:
            if alone.get(m) is not None:
                assert row[m] == pytest.approx(alone[m], rel=1e-12, abs=1e-12), (case.values, m)
    assert [f.name for f in summary.figures] == ["distance_vs_car_v0.png", "distance_vs_actuator_tau.png",
                                                "heatmap_car_v0_actuator_tau.png"]


def test_an_invalid_case_is_recorded_and_the_others_complete(built_fmus, tmp_path):
    grid = from_dict({"name": "bad", "scenario": "panic-dry",
                      "grid": {"car.v0": [6.0], "actuator.tau": [0.01, -0.01, 0.02]}})
    summary = run_sweep(grid, tmp_path / "bad", workers=1)
    rows = sorted(_rows(tmp_path / "bad").values(), key=lambda r: r["index"])
    assert (summary.ran, summary.failed) == (3, 1), _errors({r["case_id"]: r for r in rows})
    assert [r["status"] for r in rows] == ["ok", "failed", "ok"]
    assert "tau = -0.01 is out of range" in rows[1]["error"] and rows[1]["stopping_distance_m"] is None
    assert rows[0]["stopping_distance_m"] > 0 and rows[2]["stopping_distance_m"] > rows[0]["stopping_distance_m"]


def test_interrupted_sweep_resumes_with_only_the_missing_cases(built_fmus, tmp_path):
    grid_file = tmp_path / "resume.toml"
    grid_file.write_text('name = "resume"\nscenario = "panic-dry"\n[grid]\n"car.v0" = [5.0, 6.0, 7.0, 8.0]\n'
                         '"actuator.tau" = [0.005, 0.01, 0.02]\n')
    out = tmp_path / "out"
    command = [sys.executable, "-m", "abs_cosim", "sweep", str(grid_file), "--workers", "1", "--out", str(out)]
    # a job started in the background (nohup, '&') inherits SIGINT ignored, and so would the sweep:
    # give it the default disposition, as a terminal's Ctrl-C meets it
    first = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and len(list((out / "cases.parquet").glob("part-*.parquet"))) < 3:
        time.sleep(0.2)
    first.send_signal(signal.SIGINT)
    _, err = first.communicate(timeout=120)
    assert first.returncode == 130, err
    assert "sweep interrupted" in err and "run the same command again to resume" in err
    recorded = read_table(out).num_rows
    assert 3 <= recorded < 12
    again = subprocess.run(command + ["--json"], capture_output=True, text=True, timeout=600)
    summary = json.loads(again.stdout)
    assert (summary["skipped"], summary["ran"], summary["total"]) == (recorded, 12 - recorded, 12)
    ids = read_table(out).column("case_id").to_pylist()
    assert len(ids) == len(set(ids)) == 12


def test_monte_carlo_is_seeded_and_extensible():
    spec = {"name": "mc", "scenario": "panic-wet",
            "random": {"samples": 5, "seed": 3, "car.v0": {"uniform": [20.0, 30.0]},
                       "abs.preset": {"choice": ["consistent", "thesis-as-coded"]}}}
    first = from_dict(spec).cases()
    again = from_dict(spec).cases()
    assert [c.values for c in first] == [c.values for c in again] and len({c.id for c in first}) == 5
    more = from_dict({**spec, "random": {**spec["random"], "samples": 8}}).cases()
    assert [c.values for c in more[:5]] == [c.values for c in first]  # extending keeps the drawn cases
    assert all(20.0 <= c.values["car.v0"] <= 30.0 for c in more)


def test_zipped_axes_and_grid_size():
    grid = from_dict({"name": "z", "scenario": "panic-dry",
                      "grid": {"car.v0, abs.theta_hat": [[20.0, 1.0], [30.0, 1.33]], "controller": ["pi", "smc"]}})
    assert grid.size() == 4
    assert [c.values for c in grid.cases()][1] == {"car.v0": 20.0, "abs.theta_hat": 1.0, "controller": "smc"}


@pytest.mark.parametrize("spec, message", [
    ({"name": "x"}, "'scenario' is required"),
    ({"scenario": "panic-dry", "grid": {"v0": [1.0]}},
     "'v0' is neither one of controller, scenario, strategy nor 'component.parameter'"),
    ({"scenario": "panic-dry", "random": {"samples": 3, "car.v0": {"gauss": [1, 2]}}}, "give one of"),
    ({"scenario": "panic-dry", "random": {"samples": 3, "car.v0": {"uniform": [3, 2]}}}, "upper bound"),
    ({"scenario": "panic-dry", "grid": {"car.v0": [1.0]}, "random": {"samples": 2, "car.v0": {"uniform": [1, 2]}}},
     "swept twice: car.v0"),
])
def test_grid_mistakes_are_clear(spec, message):
    with pytest.raises(ScenarioError, match=message):
        from_dict(spec)


def test_shipped_grids_load():
    for name in ("theta-controllers", "pi-gains", "pi-monte-carlo", "car-catalogue", "car-yaw-delay"):
        grid = load_grid(name)
        assert grid.size() >= 20 and grid.description
    assert load_grid("car-catalogue").size() == 12 * 4 * 4  # the catalogue x controllers x strategies
    assert load_grid("car-yaw-delay").size() == 3 * 4 * 3  # the splits x the delays x the drivers


def test_a_case_s_value_reaches_the_parameters_bound_to_it(built_fmus):
    """thesis-smc's controller takes M = "@car.m": a case over car.m used to leave M at the old mass."""
    from abs_cosim.engines.simulation import prepare
    from abs_cosim.sweep.worker import _drop, _MASTERS, run_case

    settings = {"stop_time": 1.5}
    try:
        row = run_case({"id": "m300", "index": 0, "values": {"car.m": 300.0}}, "thesis-smc", settings)
        again = run_case({"id": "m300", "index": 1, "values": {"car.m": 300.0}}, "thesis-smc", settings)
    finally:
        for key in list(_MASTERS):
            _drop(key)
    assert row["status"] == "ok", row["error"]
    wanted = simulate(prepare("thesis-smc", stop_time=1.5), start_values={"car": {"m": 300.0}}).metrics
    stale = simulate(prepare("thesis-smc", stop_time=1.5), start_values={"car": {"m": 300.0}, "abs": {"M": 415.0}})
    # (a quarter car's row has no car metrics: .get gives None for both)
    assert {k: row.get(k) for k in METRICS} == {k: wanted.get(k) for k in METRICS} \
        != {k: stale.metrics.get(k) for k in METRICS}
    assert {k: again.get(k) for k in METRICS} == {k: row.get(k) for k in METRICS}  # the cached master, reset


def test_a_car_sweep_over_scenarios_and_strategies_equals_the_runs_made_alone(built_fmus, tmp_path):
    """The scenario and a car's brake strategy as grid keys (issue 14 item 5): each row equals the same run
    made with abs-cosim's own swaps."""
    from abs_cosim.analysis.car_controllers import with_strategy

    grid = from_dict({"name": "car-small", "scenario": "car-straight-dry", "simulation": {"stop_time": 1.5},
                      "grid": {"scenario": ["car-straight-dry", "car-split-mu"], "controller": ["pi"],
                               "strategy": ["individual", "select-low"]}})
    summary = run_sweep(grid, tmp_path / "car", workers=0)
    rows = _rows(tmp_path / "car")
    assert (summary.total, summary.ran, summary.failed) == (4, 4, 0), _errors(rows)
    for case in grid.cases():
        v = case.values
        alone = simulate(with_strategy(with_controller(load(v["scenario"]), "pi"), v["strategy"]),
                         stop_time=1.5).metrics
        row = rows[case.id]
        assert (row["scenario"], row["strategy"]) == (v["scenario"], v["strategy"])
        assert row["yaw_rate_peak_dps"] == pytest.approx(alone["yaw_rate_peak_dps"], rel=1e-12, abs=1e-12)
        assert row["stopping_distance_m"] == pytest.approx(alone["stopping_distance_m"], rel=1e-12)
