"""The one entry point ``simulate``: a name, a Scenario and a System give the same run; changes
re-resolve the bindings and are undone afterwards; a failure carries what was computed."""

from pathlib import Path

import pytest

from abs_physics.errors import ParameterError

from abs_cosim import ENGINES, SimulationError, System, simulate
from abs_cosim.build.builder import build_model
from abs_cosim.system.loading import load
from abs_cosim.system.scenario import ScenarioError
from abs_cosim.engines.simulation import prepare

HERE = Path(__file__).parent


def test_a_name_a_scenario_and_a_system_give_the_same_metrics(built_fmus):
    by_name = simulate("thesis-pi", v0=25.0)
    by_scenario = simulate(load("thesis-pi"), v0=25.0)
    with System.load("thesis-pi") as system:
        by_system = simulate(system, v0=25.0)
        assert "v0" not in system.components["car"].parameters or system.components["car"].parameters["v0"] != 25.0
    assert by_name.metrics == by_scenario.metrics == by_system.metrics
    assert by_name["car.v"][0] == 25.0
    assert by_name.metrics["stopping_distance_m"] < simulate("thesis-pi").metrics["stopping_distance_m"]


def test_a_start_value_moves_the_parameters_bound_to_it(built_fmus):
    """thesis-smc's controller takes M = "@car.m": a start value for car.m must reach it (the old
    simulate(system, overrides=) and the sweeps left M at the old mass)."""
    changed = prepare("thesis-smc", stop_time=1.5)
    changed.components["car"].parameters["m"] = 300.0  # in the scenario: the binding follows at build
    expected = simulate(changed)
    with System.load(prepare("thesis-smc", stop_time=1.5)) as system:
        before = dict(system.components["abs"].parameters)
        got = simulate(system, start_values={"car": {"m": 300.0}}, output=["car.m", "abs.M"])
        assert system.components["abs"].parameters == before  # restored: M is the car's old m again
        assert system.components["car"].parameters.get("m") != 300.0
    assert got["abs.M"][0] == 300.0 and got["car.m"][0] == 300.0
    assert got.metrics == expected.metrics
    assert got.metrics != simulate(prepare("thesis-smc", stop_time=1.5), start_values={
        "car": {"m": 300.0}, "abs": {"M": before["M"]}}).metrics  # a stale M would stop elsewhere


def test_an_explicit_start_value_replaces_a_binding(built_fmus):
    with System.load(prepare("thesis-smc", stop_time=0.05)) as system:
        got = simulate(system, start_values={"car": {"m": 300.0}, "abs": {"M": 500.0}}, output=["abs.M"])
        assert system.components["abs"].bindings["M"] == ("car", "m")  # the binding is back after the run
    assert got["abs.M"][0] == 500.0


def test_a_system_with_a_stop_time_or_a_step_runs_a_copy_and_is_left_as_it_was(built_fmus):
    with System.load("thesis-open-loop") as system:
        short = simulate(system, stop_time=0.5)
        coarse = simulate(system, step_size=2e-3, stop_time=0.5)
        assert system.scenario.stop_time != 0.5 and system.scenario.step == 1e-3
    assert short.time[-1] == pytest.approx(0.5) and len(short.time) == 501
    assert coarse.step == 2e-3 and len(coarse.time) == 251


@pytest.mark.parametrize("kwargs, error, message", [
    (dict(engine="euler"), ParameterError, "engine = 'euler' is not a known value: allowed one of 'cosim'"),
    (dict(v0=-3.0), ParameterError, "v0 = -3 is out of range: allowed (0, inf)"),
    (dict(step_size=0.0), ParameterError, "step = 0 is out of range"),
    (dict(algorithm="newton"), ParameterError, "algorithm = 'newton' is not a known value"),
    (dict(start_values={"brake": {"m": 1.0}}), ScenarioError, "start value for unknown component 'brake'"),
    (dict(start_values={"car": {"mass": 1.0}}), ScenarioError, "car (QuarterCar) has no variable 'mass'"),
    (dict(start_values={"car": {"m": "heavy"}}), ScenarioError, "car: m = 'heavy' is not a Real"),
])
def test_mistakes_are_refused_before_anything_runs(built_fmus, kwargs, error, message):
    with pytest.raises(error) as caught:
        simulate("thesis-open-loop", **kwargs)
    assert message in str(caught.value)
    assert ENGINES[0] == "cosim"


def test_a_failing_run_raises_with_what_was_computed(built_fmus, tmp_path):
    faulty = build_model("FaultyDriver", tmp_path / "dist", src=HERE / "fmus")
    sc = load("thesis-open-loop")
    sc.components["driver"].fmu = str(faulty.path)
    sc.components["driver"].parameters = {"fail_at": 0.3}
    with pytest.raises(SimulationError) as caught:
        simulate(sc)
    partial = caught.value.result
    assert "simulated sensor fault" in str(caught.value)
    assert partial.time[-1] == pytest.approx(0.3, abs=1.5e-3) and partial.error["component"] == "driver"


def test_a_reused_co_simulation_gives_the_same_numbers(built_fmus):
    from abs_cosim import CoSimulation

    with System.load(prepare("panic-dry", stop_time=1.0)) as system, CoSimulation(system) as master:
        runs = [simulate(system, start_values={"car": {"v0": v}}, co_simulation=master, validate=False)
                for v in (20.0, 25.0, 20.0)]
        fresh = simulate(system, start_values={"car": {"v0": 25.0}})
    assert runs[0].metrics == runs[2].metrics and runs[1].metrics == fresh.metrics
    with pytest.raises(ValueError, match="co_simulation"):
        simulate("panic-dry", co_simulation=master)


def test_an_ssp_run_by_another_importer_takes_v0(built_fmus, tmp_path):
    """An .ssp given to another importer: the archive's FMU copies start at the system's values, v0 too."""
    from abs_cosim.engines.ssp_export import export_ssp

    with System.load("panic-dry") as system:
        path = export_ssp(system, tmp_path / "panic_dry.ssp")
    as_is = simulate(str(path), engine="fmpy-ssp", stop_time=0.2)
    slower = simulate(str(path), engine="fmpy-ssp", stop_time=0.2, v0=20.0)
    assert as_is["car.v"][0] == 30.0 and slower["car.v"][0] == 20.0
    assert slower.metrics["stopping_distance_m"] < as_is.metrics["stopping_distance_m"]
