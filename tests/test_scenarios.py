"""Scenarios and systems: what is shipped loads, and every mistake is one clear error before any run."""

import textwrap

import pytest

from abs_cosim.system import scenario as scenarios
from abs_cosim.system.loading import load
from abs_cosim.system.scenario import ScenarioError, from_dict
from abs_cosim.system.assembly import build_system
from abs_cosim.system.graph import LoopGroup
from abs_physics.errors import ParameterError

BASE = {
    "connections": ["driver.Tb_driver -> car.Tb", "car.v -> tire.v", "car.omega -> tire.omega",
                    "car.Fz -> tire.Fz", "tire.Fx -> car.Fx"],
    "simulation": {"step": 1e-3, "stop_time": 1.0, "open_inputs": ["tire.theta"]},  # no road: theta = 1
    "components": {"driver": {"fmu": "Driver"}, "car": {"fmu": "QuarterCar"}, "tire": {"fmu": "LuGreSteadyTire"}},
}


def variant(**changes):
    data = {k: (dict(v) if isinstance(v, dict) else list(v)) for k, v in BASE.items()}
    data["components"] = {k: dict(v) for k, v in BASE["components"].items()}
    for key, value in changes.items():
        if key == "connections":
            data["connections"] = value
        elif key in data["components"] or key in ("actuator",):
            data["components"][key] = {**data["components"].get(key, {}), **value}
        else:
            data["simulation"][key] = value
    return from_dict(data, "test")


def test_every_shipped_scenario_builds(built_fmus):
    names = scenarios.available()
    assert {"thesis-open-loop", "thesis-open-loop-ch5"} <= set(names)
    for name in names:
        system = build_system(load(name))
        system.close()


def test_analysis_finds_the_load_transfer_loop_and_the_order(built_fmus):
    system = build_system(variant())
    try:
        assert system.stepping_order == ["driver", "car", "tire"]
        loops = system.loops()
        assert len(loops) == 1 and set(loops[0].outputs) == {("car", "Fz"), ("tire", "Fx")}
        first_loop = next(i for i, p in enumerate(system.propagation) if isinstance(p, LoopGroup))
        assert system.propagation.index(("car", "v")) < first_loop  # the tire's v, omega are set first
    finally:
        system.close()


@pytest.mark.parametrize("changes, message", [
    (dict(connections=BASE["connections"] + ["brake.Tb -> car.Tb"]), "unknown component 'brake'"),
    (dict(connections=["car.speed -> tire.v"]), "QuarterCar) has no variable 'speed'; it has: Fx, Tb, v"),
    (dict(connections=["tire.v -> car.Tb"]), "tire.v is an input, not an output"),
    (dict(connections=["car.v -> tire.Fx"]), "tire.Fx is an output, not an input"),
    (dict(connections=["car.v -> tire.Fz"]), "unit m/s does not match N"),
    (dict(connections=["driver.Tb_driver -> car.Tb", "driver.Tb_driver -> car.Tb"]), "car.Tb is fed twice"),
    (dict(car={"parameters": {"mass": 400.0}}), "QuarterCar) has no variable 'mass'"),
    (dict(car={"parameters": {"J": "heavy"}}), "J = 'heavy' is not a Real"),
    (dict(car={"parameters": {"v": 20.0}}), "v is an output, not a parameter"),
    (dict(driver={"step": 2.5e-3}), "step = 0.0025 s is not a whole multiple of the base step 0.001 s"),
    (dict(connections=["car.v tire.v"]), "is not of the form 'component.output -> component.input'"),
    (dict(stop_when="car.v below 0.5"), "is not of the form 'component.variable <= number'"),
    (dict(stop_when="car.speed <= 0.5"), "has no variable 'speed'"),
    (dict(record=["tire.zz"]), "has no variable 'zz'"),
    (dict(algorithm="newton"), "algorithm = 'newton' is not a known value: allowed one of 'gauss-seidel', 'jacobi'"),
    (dict(step=-1e-3), "step = -0.001 is out of range: allowed (0, inf)"),
    (dict(tire={"fmu": "Pacejka2002"}), "fmu = 'Pacejka2002' is not a known model"),
    (dict(tire={"parameters": {"preset": "appendix-c-as-coded", "patch_edges": 2}}),
     "patch_edges = 2 is the default preset's value, which the FMU reads as 'not set', so preset "
     "appendix-c-as-coded would replace it by 1"),
])
def test_mistakes_are_refused_before_running(built_fmus, changes, message):
    with pytest.raises((ScenarioError, ParameterError)) as caught:
        build_system(variant(**changes)).close()
    assert message in str(caught.value)


def test_type_mismatch_is_refused(built_fmus):
    bad = variant(connections=["car.v -> actuator.valve"], actuator={"fmu": "BrakeActuator"})
    with pytest.raises(ScenarioError, match="type Real does not match Integer"):
        build_system(bad).close()


def test_unknown_scenario_and_malformed_files(tmp_path):
    with pytest.raises(ParameterError, match="scenario = 'no-such' is not a known scenario: allowed one of"):
        load("no-such")
    bad = tmp_path / "bad.toml"
    bad.write_text("name = 'x'\nextends = 'nothing-like-it'\n")
    with pytest.raises(ScenarioError, match="extends unknown scenario 'nothing-like-it'"):
        load(str(bad))
    bad.write_text("name = 'x'\n[simulation]\nstpe = 1e-3\n")
    with pytest.raises(ScenarioError, match=r"unknown key\(s\) stpe"):
        load(str(bad))
    bad.write_text("name = [\n")
    with pytest.raises(ScenarioError, match="not valid TOML"):
        load(str(bad))


def test_extends_merges_component_tables(tmp_path):
    child = tmp_path / "child.toml"
    child.write_text(textwrap.dedent("""
        name = "child"
        extends = "thesis-open-loop"
        [components.car]
        parameters = { v0 = 30.0 }
    """))
    sc = load(str(child))
    assert sc.components["car"].parameters == {"preset": "thesis-ch4-as-coded", "v0": 30.0}
    assert sc.components["tire"].fmu == "LuGreSteadyTire" and len(sc.connections) == 5


def test_default_stop_condition_and_python_api(built_fmus):
    from abs_cosim import System, simulate

    components = {"driver": {"fmu": "Driver", "parameters": {"profile": "step", "level": 1200.0}},
                  "car": {"fmu": "QuarterCar", "parameters": {"v0": 10.0}},
                  "tire": {"fmu": "MagicFormulaTire"}}
    with System.from_components(components, BASE["connections"], step=1e-3, stop_time=10.0,
                                open_inputs=["tire.theta"]) as system:
        assert str(system.scenario.stop_when) == "car.v <= 0.5"  # the thesis's, by default
        result = simulate(system)
    assert result.stopped and result["car.v"][-1] <= 0.5 < result["car.v"][-2]
    with System.from_components(components, BASE["connections"], step=1e-3, stop_time=0.2,
                                stop_when="none", open_inputs=["tire.theta"]) as system:
        assert system.scenario.stop_when is None
        assert simulate(system).time[-1] == pytest.approx(0.2)
