"""The thesis's own Matlab programs, ported (studies/thesis_code.py), against the thesis and against
abs-cosim's as-coded FMU scenarios: the as-coded presets do what the code did."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "studies"))

import thesis_code  # noqa: E402
from helpers import run  # noqa: E402


@pytest.mark.parametrize("v0, thesis", [(30.0, (63.0, 4.55, 1975.0)), (20.0, (32.0, 3.3, 1840.0))])
def test_appendix_c_gives_the_thesis_numbers_and_ours_agree(built_fmus, v0, thesis):
    port = thesis_code.pi_stop(v0)
    assert (port["stopping_distance_m"], port["stop_time_s"], port["peak_torque_Nm"]) == \
        pytest.approx(thesis, rel=0.01)
    ours = run("thesis-pi", v0).metrics
    assert ours["stopping_distance_m"] == pytest.approx(port["stopping_distance_m"], rel=5e-3)
    assert ours["peak_torque_Nm"] == pytest.approx(port["peak_torque_Nm"], rel=5e-3)
    # the port stops at the end of the 5 ms interval in which v fell below 0.5; ours interpolates
    assert 0.0 <= port["stop_time_s"] - ours["stop_time_s"] < 0.0051


@pytest.mark.parametrize("v0, thesis", [(30.0, 58.0), (20.0, 26.0)])
def test_appendix_d_gives_the_thesis_numbers_and_ours_agree(built_fmus, v0, thesis):
    port = thesis_code.smc_stop(v0)
    assert port["stopping_distance_m"] == pytest.approx(thesis, rel=0.02)
    assert port["median_pressure"] == pytest.approx(1100.0, rel=0.05)  # "steady pressure about 1100"
    ours = run("thesis-smc", v0).metrics
    assert ours["stopping_distance_m"] == pytest.approx(port["stopping_distance_m"], rel=5e-3)


def test_the_missing_divisor_of_appendix_d_does_not_matter():
    """sat2 = sliding*beta2/?; (erratum 11): the result is the same for any divisor, it saturates."""
    distances = [thesis_code.smc_stop(20.0, phi2)["stopping_distance_m"] for phi2 in (1.0, 1e3, 1e6)]
    assert max(distances) - min(distances) < 1e-2
