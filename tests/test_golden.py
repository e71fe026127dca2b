"""The numbers of record: every shipped scenario's co-simulation metrics, the demo's comparison rows and 65
evenly spaced values of every signal both runs record, equal to the golden ones to 1e-9 relative; the time
grid bit for bit; the reference engine within its solver tolerance. tests/golden/make.py wrote the file (see
its doc).

Issue 10 held them bit for bit (a move of code). Issue 12 rewrites the scalar physics on `math` floats and
solves the algebraic loop by Newton from the previous step: the same equations, evaluated in another order,
move last digits, so the issue holds every stopping distance to 1e-9 relative. A metric that is zero in the
golden file (an error, a count of 0.0) is held to 1e-12 absolute: relative means nothing there."""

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


def assert_metrics_equal(got: dict, want: dict, where: str) -> None:
    """Floats to RTOL (ATOL at 0); everything else (booleans, counts, names, None) exactly."""
    assert got.keys() == want.keys(), where
    for key, value in want.items():
        if isinstance(value, float):
            assert isinstance(got[key], float), f"{where}: {key}"
            assert got[key] == pytest.approx(value, rel=RTOL, abs=ATOL), f"{where}: {key}"
        else:
            assert got[key] == value, f"{where}: {key}"


def test_the_tolerance_would_catch_a_change_in_the_tenth_digit():
    want = GOLDEN["cosim"]["panic-dry"]["metrics"]
    key = next(k for k, v in want.items() if isinstance(v, float) and abs(v) > 1)
    moved = dict(want, **{key: want[key] * (1 + 3 * RTOL)})
    with pytest.raises(AssertionError):
        assert_metrics_equal(moved, want, "panic-dry")
    assert_metrics_equal(dict(want, **{key: want[key] * (1 + RTOL / 3)}), want, "panic-dry")


@pytest.mark.parametrize("name", sorted(GOLDEN["cosim"]))
def test_cosim_is_unchanged(built_fmus, name):
    got, want = cosim(name), GOLDEN["cosim"][name]
    assert_metrics_equal(got["metrics"], want["metrics"], name)
    assert got["time"] == want["time"]  # the communication grid is the master's, not arithmetic
    missing = set(want["samples"]) - set(got["samples"])  # the recorded columns may grow, never shrink
    assert not missing, f"{name}: signals no longer recorded: {sorted(missing)}"
    for signal, values in want["samples"].items():
        scale = max(abs(v) for v in values)  # a signal through zero: relative to its own size
        assert got["samples"][signal] == pytest.approx(values, rel=RTOL, abs=RTOL * scale + ATOL), \
            f"{name}: {signal}"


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
