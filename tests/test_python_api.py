"""The Python API of the README: ``simulate(system)`` returns a Result with the run's metrics."""

import json

import pytest

from abs_cosim import System, simulate
from abs_cosim.apps.cli import main
from abs_cosim.system.results import plain


def test_simulate_measures_the_run_as_the_run_command_does(built_fmus, tmp_path, capsys):
    with System.load("thesis-pi") as system:
        result = simulate(system)
    assert main(["run", "thesis-pi", "--no-plots", "--out", str(tmp_path)]) == 0
    written = json.loads((tmp_path / "metrics.json").read_text())  # what `abs-cosim run thesis-pi` writes
    assert {k: written[k] for k in result.metrics} == plain(result.metrics)
    assert simulate("thesis-pi").metrics == result.metrics
    assert result.metrics["stopping_distance_m"] == pytest.approx(63.3, abs=0.05)  # the README's figure
    assert result["car.v"][-1] <= 0.5


def test_simulate_measures_with_the_overrides_it_ran_with(built_fmus):
    with System.load("panic-wet") as system:
        result = simulate(system, start_values={"car": {"v0": 20.0}})
        assert system.components["car"].parameters.get("v0") != 20.0  # the system is left as it was
    assert result.metrics == simulate("panic-wet", v0=20.0).metrics
    assert result["car.v"][0] == pytest.approx(20.0)


def test_readme_example_has_metrics(built_fmus):
    with System.load("thesis-open-loop") as system:
        result = simulate(system)
    assert {"stopping_distance_m", "peak_torque_Nm", "mean_decel_g"} <= set(result.metrics)
