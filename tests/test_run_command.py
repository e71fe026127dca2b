"""abs-cosim run and scenarios: the files, the figure set, JSON metrics, errors and partial results."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from abs_cosim.build.builder import build_model
from abs_cosim.apps.cli import main
from abs_cosim.system.results import read_csv

HERE = Path(__file__).resolve().parent
METRIC_KEYS = {"stopping_distance_m", "stop_time_s", "peak_torque_Nm", "max_decel_g", "mean_decel_g",
               "mu_utilization", "slip_rms_error", "locked_time_s", "v_end_mps", "t_end_s"}
FIGURES = {"speed", "wheel_speed", "slip", "torque", "distance", "deceleration", "overview"}


def test_run_writes_results_metrics_and_figures(built_fmus, tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", "thesis-open-loop-ch5", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "stopping distance" in text and "did not stop" in text
    t, signals = read_csv(out / "results.csv")
    assert t[-1] == pytest.approx(2.5) and {"car.v", "car.omega", "tire.Fx", "car.Tb"} <= set(signals)
    metrics = json.loads((out / "metrics.json").read_text())
    assert METRIC_KEYS <= set(metrics)
    assert {p.stem for p in out.glob("*.png")} == FIGURES


def test_run_json_and_reference_engine(built_fmus, tmp_path, capsys):
    code = main(["run", "thesis-open-loop", "--engine", "reference", "--json", "--no-plots",
                 "--out", str(tmp_path / "ref")])
    metrics = json.loads(capsys.readouterr().out)
    assert code == 0 and metrics["engine"] == "reference"
    assert METRIC_KEYS <= set(metrics)
    assert metrics["v_end_mps"] == pytest.approx(7.8908, abs=1e-3)
    assert not list((tmp_path / "ref").glob("*.png"))


def test_v0_and_step_options(built_fmus, tmp_path, capsys):
    code = main(["run", "thesis-open-loop", "--v0", "25", "--step", "2e-3", "--stop-time", "0.5", "--json",
                 "--no-plots", "--out", str(tmp_path / "x")])
    metrics = json.loads(capsys.readouterr().out)
    assert code == 0 and metrics["step_s"] == 2e-3 and metrics["t_end_s"] == pytest.approx(0.5)
    t, signals = read_csv(tmp_path / "x" / "results.csv")
    assert signals["car.v"][0] == 25.0 and len(t) == 251


@pytest.mark.parametrize("args, message", [
    (["run", "no-such-scenario"], "scenario = 'no-such-scenario' is not a known scenario"),
    (["run", "thesis-open-loop", "--engine", "euler"], "engine = 'euler' is not a known value"),
    (["run", "thesis-open-loop", "--v0", "-3"], "v0 = -3 is out of range: allowed (0, inf)"),
    (["run", "thesis-open-loop", "--step", "0"], "step = 0 is out of range"),
    (["run", "thesis-open-loop", "--algorithm", "newton"], "algorithm = 'newton' is not a known value"),
])
def test_mistakes_exit_2_with_one_line(built_fmus, capsys, args, message):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err


def test_a_failing_run_exits_1_and_keeps_partial_results(built_fmus, tmp_path):
    faulty = build_model("FaultyDriver", tmp_path / "dist", src=HERE / "fmus")
    scenario = tmp_path / "faulty.toml"
    scenario.write_text(
        "name = 'faulty'\nextends = 'thesis-open-loop'\n"
        f"[components.driver]\nfmu = '{faulty.path}'\nparameters = {{ fail_at = 0.3 }}\n")
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, "-m", "abs_cosim", "run", str(scenario), "--out", str(out)],
                          capture_output=True, text=True)
    assert done.returncode == 1
    assert done.stderr.count("\n") == 1 and "simulated sensor fault" in done.stderr
    assert "Traceback" not in done.stderr and str(out / "results.csv") in done.stderr
    t, _ = read_csv(out / "results.csv")
    assert t[-1] == pytest.approx(0.3, abs=1.5e-3)


def test_a_failing_compare_exits_1_with_one_line(built_fmus, tmp_path):
    """compare (and demo) let SimulationError through to a traceback; now one line and exit 1."""
    faulty = build_model("FaultyDriver", tmp_path / "dist", src=HERE / "fmus")
    scenario = tmp_path / "faulty.toml"
    scenario.write_text("name = 'faulty'\nextends = 'panic-dry'\n"
                        f"[components.driver]\nfmu = '{faulty.path}'\nparameters = {{ fail_at = 0.3 }}\n")
    done = subprocess.run([sys.executable, "-m", "abs_cosim", "compare", str(scenario), "--controllers", "none",
                           "--out", str(tmp_path / "out")], capture_output=True, text=True, timeout=300)
    assert done.returncode == 1, done.stderr
    assert "Traceback" not in done.stderr
    last = done.stderr.strip().splitlines()[-1]
    assert last.startswith("abs-cosim: error: run failed: driver: fmi2DoStep") and "simulated sensor fault" in last


def test_a_failing_demo_exits_1_with_one_line(built_fmus, tmp_path, monkeypatch, capsys):
    """demo opened a progress bar it never closed and let SimulationError through to a traceback."""
    from abs_cosim.apps import demo

    faulty = build_model("FaultyDriver", tmp_path / "dist", src=HERE / "fmus")
    scenario = tmp_path / "faulty.toml"
    scenario.write_text("name = 'faulty'\nextends = 'panic-dry'\n"
                        f"[components.driver]\nfmu = '{faulty.path}'\nparameters = {{ fail_at = 0.3 }}\n")
    monkeypatch.setattr(demo, "RUNS", ((str(scenario), None, "A stop whose driver faults"),))
    assert main(["demo", "--out", str(tmp_path / "demo")]) == 1
    err = capsys.readouterr().err
    assert "Traceback" not in err
    errors = [line for line in err.splitlines() if line.startswith("abs-cosim:")]
    assert len(errors) == 1 and errors[0] == err.rstrip("\n").splitlines()[-1]
    assert errors[0].startswith("abs-cosim: error: run failed: driver: fmi2DoStep")
    assert "simulated sensor fault" in errors[0]


def test_scenarios_listing(capsys):
    assert main(["scenarios", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert {"thesis-open-loop", "thesis-open-loop-ch5"} <= {r["name"] for r in rows}
    assert all(r["description"] for r in rows)
