"""Status names defined once: the FMI 2.0 status of a failed call (fmi.STATUS, read by the FmuError
message and by the master's error record) and a sweep row's status (sweep_worker.OK / FAILED, written by
the worker and counted, filtered and printed by sweep)."""

import pytest

from abs_cosim.fmi.fmu import STATUS, FmuError
from abs_cosim.engines.master import CoSimulation
from abs_cosim.sweep.run import table_text
from abs_cosim.sweep.worker import FAILED, OK, run_case


def test_fmi_status_names_are_the_standards_in_order():
    # fmi2Status: fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending (FMI 2.0, 2.1.3)
    assert STATUS == ("ok", "warning", "discard", "error", "fatal", "pending")


@pytest.mark.parametrize("code", range(len(STATUS)))
def test_the_masters_error_record_names_the_status_as_the_error_message_does(code):
    err = FmuError("car", "fmi2DoStep", code, ["the FMU said so"], time=0.5)
    info = CoSimulation._error_info(err, {"time": 0.5})
    assert info["status"] == STATUS[code]
    assert f"returned fmi2{info['status'].capitalize()} at t = 0.5 s" in str(err)
    assert (info["component"], info["function"], info["message"]) == ("car", "fmi2DoStep", "the FMU said so")


def test_a_status_outside_the_standard_stays_a_number():
    assert CoSimulation._error_info(FmuError("car", "fmi2DoStep", 9, []), {"time": 0.0})["status"] == 9


def test_sweep_rows_carry_ok_or_failed(built_fmus, tmp_path):
    good = run_case({"index": 0, "id": "good", "values": {"car.v0": 6.0}}, "panic-dry", {})
    bad = run_case({"index": 1, "id": "bad", "values": {"car.v0": 6.0, "actuator.tau": -0.01}}, "panic-dry", {})
    assert (good["status"], good["error"]) == (OK, None) and good["stopping_distance_m"] > 0
    assert bad["status"] == FAILED and "tau = -0.01 is out of range" in bad["error"]
    assert (OK, FAILED) == ("ok", "failed")  # the words in results.parquet, which users filter on


def test_the_sweep_table_marks_a_failed_case_with_its_reason(built_fmus, tmp_path):
    from abs_cosim.sweep.run import run_sweep
    from abs_cosim.sweep.grid import from_dict

    grid = from_dict({"name": "two", "scenario": "panic-dry", "grid": {"car.v0": [6.0], "actuator.tau": [0.01, -0.01]}})
    run_sweep(grid, tmp_path / "two", workers=0, figures=False)
    lines = table_text(tmp_path / "two").splitlines()
    assert lines[1].endswith(f"  {OK}") and lines[2].split("  ")[-1].startswith(f"{FAILED}: ")
    assert "tau = -0.01 is out of range" in lines[2]
