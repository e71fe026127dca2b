"""The numbers of record: every shipped scenario's co-simulation metrics, the demo's comparison rows and 65
evenly spaced values of every signal both runs record, equal to the golden ones to 1e-9 relative; the time
grid bit for bit; the reference engine within its solver tolerance. tests/golden/make.py wrote the file (see
its doc).

Issue 10 held them bit for bit (a move of code). Issue 12 rewrites the scalar physics on `math` floats and
solves the algebraic loop by Newton from the previous step: the same equations, evaluated in another order,
move last digits, so the issue holds every stopping distance to 1e-9 relative. A metric that is zero in the
golden file (an error, a count of 0.0) is held to 1e-12 absolute: relative means nothing there.

Two kinds of number are worse conditioned than 1e-9, and are held to their measured sensitivity instead
(ILL_CONDITIONED, END_SPEED below); the evidence is the same code run with the loop tolerance at 1e-14
instead of 1e-12, which moves them as far as the issue-12 changes do."""

import json
from pathlib import Path

import pytest

from golden.make import DEMO, REFERENCE, cosim, demo_rows  # tests/golden/ is a plain folder, no test module
from abs_cosim.system import scenario
from abs_cosim import simulate

GOLDEN = json.loads((Path(__file__).parent / "golden" / "metrics.json").read_text())


def test_the_golden_file_covers_every_shipped_scenario_and_the_demo():
    assert sorted(GOLDEN["cosim"]) == sorted(scenario.available())
    assert sorted(GOLDEN["demo"]) == sorted(name for name, _ in DEMO)
    assert sorted(GOLDEN["reference"]) == sorted(REFERENCE)


RTOL = 1e-9  # issue 12: every stopping distance (and every other number of record) to 1e-9 relative
ATOL = 1e-12  # where the golden value is 0

#: metrics conditioned worse than RTOL, held to their measured sensitivity (relative):
ILL_CONDITIONED = {
    # lambda*(v) along the run (metrics._peaks -> peak()) is the argmax of a smooth curve, found by a
    # golden-section search: determined to about sqrt(eps) of the slip, it moves 2e-8 when v moves 1e-14.
    # Measured: 1e-7 (panic-ice) between the finite-difference and the Newton loop solution; 6.9e-8
    # (dry-to-ice) between loop tolerances 1e-12 and 1e-14 of the same code.
    "slip_rms_error": 1e-6,
    # read at the end of the stop, where the car is below END_SPEED (see there): 3.6e-8 (v_end, panic-ice)
    # and 1.2e-9 (stop time, mean deceleration); 1.6e-8 (v_end) between loop tolerances.
    "v_end_mps": 1e-6, "stop_time_s": 1e-7, "mean_decel_g": 1e-7,
}
#: Below this car speed [m/s] the closed loop is ill conditioned: the slip (omega R - v) / v divides by a
#: vanishing v, so a controller's gain on the slip error grows like 1/v and a difference of 1e-8 at 1 m/s
#: grows to 1e-3 by the end of the run at 0.5 m/s. Signal samples there are held to END_TOL of the
#: signal's size. Measured: at most 2.5e-3 (panic-ice abs.Tb_cmd, last sample) with the issue-12 changes;
#: the same code with the loop tolerance 1e-14 instead of 1e-12 moves dry-to-ice's last Tb_cmd by 2.4 %.
END_SPEED = 2.0
END_TOL = 5e-2


def assert_metrics_equal(got: dict, want: dict, where: str) -> None:
    """Floats to RTOL (ATOL at 0; ILL_CONDITIONED's to theirs); everything else (booleans, counts, names,
    None) exactly."""
    assert got.keys() == want.keys(), where
    for key, value in want.items():
        if isinstance(value, float):
            assert isinstance(got[key], float), f"{where}: {key}"
            rel = ILL_CONDITIONED.get(key, RTOL)
            assert got[key] == pytest.approx(value, rel=rel, abs=ATOL), f"{where}: {key}"
        else:
            assert got[key] == value, f"{where}: {key}"


def test_the_tolerance_would_catch_a_change_in_the_tenth_digit():
    want = GOLDEN["cosim"]["panic-dry"]["metrics"]
    key = next(k for k, v in want.items() if isinstance(v, float) and abs(v) > 1)
    moved = dict(want, **{key: want[key] * (1 + 3 * RTOL)})
    with pytest.raises(AssertionError):
        assert_metrics_equal(moved, want, "panic-dry")
    assert_metrics_equal(dict(want, **{key: want[key] * (1 + RTOL / 3)}), want, "panic-dry")
    assert key not in ILL_CONDITIONED and "stopping_distance_m" not in ILL_CONDITIONED  # the 1e-9


def test_only_the_slow_end_of_a_stop_is_held_loosely():
    """END_SPEED leaves only the end of each stop to END_TOL: a tail of the samples, at most 8 of 65 (the
    last 2 m/s take up to an eighth of a stop's time, on ice), none in the open-loop runs."""
    for name, run in GOLDEN["cosim"].items():
        speed = run["samples"].get("car.v")
        if speed is not None:
            slow = [i for i, v in enumerate(speed) if abs(v) < END_SPEED]
            assert len(slow) <= 8 and slow == list(range(len(speed) - len(slow), len(speed))), (name, slow)
    assert all(v >= END_SPEED for v in GOLDEN["cosim"]["thesis-open-loop"]["samples"]["car.v"])


@pytest.mark.parametrize("name", sorted(GOLDEN["cosim"]))
def test_cosim_is_unchanged(built_fmus, name):
    got, want = cosim(name), GOLDEN["cosim"][name]
    assert_metrics_equal(got["metrics"], want["metrics"], name)
    assert got["time"] == want["time"]  # the communication grid is the master's, not arithmetic
    missing = set(want["samples"]) - set(got["samples"])  # the recorded columns may grow, never shrink
    assert not missing, f"{name}: signals no longer recorded: {sorted(missing)}"
    speed = want["samples"].get("car.v")
    for signal, values in want["samples"].items():
        scale = max(abs(v) for v in values)  # a signal through zero: relative to its own size
        for i, (g, w) in enumerate(zip(got["samples"][signal], values)):
            slow = speed is not None and abs(speed[i]) < END_SPEED
            tol = (END_TOL if slow else RTOL) * scale + ATOL
            assert abs(g - w) <= tol, f"{name}: {signal}[{i}] = {g!r}, golden {w!r} (|d| > {tol:.3g}" \
                                      f"{', the slow end of the stop' if slow else ''})"


@pytest.mark.parametrize("name, v0", DEMO)
def test_the_demo_comparisons_are_unchanged(built_fmus, name, v0):
    got, want = demo_rows(name, v0), GOLDEN["demo"][name]
    assert got.keys() == want.keys()
    for row in want:
        assert_metrics_equal(got[row], want[row], f"{name} {row}")


@pytest.mark.parametrize("name", REFERENCE)
def test_the_reference_is_within_its_tolerance(built_fmus, name):
    got, want = simulate(name, engine="reference").metrics, GOLDEN["reference"][name]
    assert got.keys() == want.keys()
    for key, value in want.items():  # rtol 1e-9 in the solver: 1e-6 on a metric is its noise, not a change
        if isinstance(value, float) and not isinstance(value, bool):
            assert got[key] == pytest.approx(value, rel=1e-6, abs=1e-9), key
        else:
            assert got[key] == value, key
