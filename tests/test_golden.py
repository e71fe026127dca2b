"""Issue 10 moves code, not numbers: every shipped scenario's co-simulation metrics equal the golden ones
to the last digit, every signal both runs record bit for bit, the demo's comparison rows equal; the
reference engine within its solver tolerance. tests/golden/make.py wrote the file (see its doc)."""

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


@pytest.mark.parametrize("name", sorted(GOLDEN["cosim"]))
def test_cosim_is_unchanged(built_fmus, name):
    got, want = cosim(name), GOLDEN["cosim"][name]
    assert got["metrics"] == want["metrics"]
    assert got["time"] == want["time"]
    common = set(got["signals"]) & set(want["signals"])  # the recorded columns may grow, never shrink
    assert common == set(want["signals"])
    assert {k: got["signals"][k] for k in common} == want["signals"]


@pytest.mark.parametrize("name, v0", DEMO)
def test_the_demo_comparisons_are_unchanged(built_fmus, name, v0):
    assert demo_rows(name, v0) == GOLDEN["demo"][name]


@pytest.mark.parametrize("name", REFERENCE)
def test_the_reference_is_within_its_tolerance(built_fmus, name):
    got, want = simulate(name, engine="reference").metrics, GOLDEN["reference"][name]
    assert got.keys() == want.keys()
    for key, value in want.items():  # rtol 1e-9 in the solver: 1e-6 on a metric is its noise, not a change
        if isinstance(value, float) and not isinstance(value, bool):
            assert got[key] == pytest.approx(value, rel=1e-6, abs=1e-9), key
        else:
            assert got[key] == value, key
