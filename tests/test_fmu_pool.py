"""The shim's instance pool (issue 11, row 9): fmi2FreeInstance resets pythonfmu's component and keeps it,
the next fmi2Instantiate takes it, so pythonfmu's per-instantiate leak happens once per slot.

A reused instance behaves exactly like a fresh one (parameters of a previous life do not survive, the
outputs are bit-identical, messages carry the new instance's name); two threads cycling instances of
one FMU at once share the pool safely; and memory stays flat. Each case runs in a child process
(tests/fmu_pool_child.py, FMPy's low-level calls on a binary loaded once) with a timeout.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ALL_MODELS

CHILD = Path(__file__).with_name("fmu_pool_child.py")


def run_case(case: str, fmu: Path, pool: bool = True, timeout: float = 180) -> dict:
    env = dict(os.environ)
    env.pop("ABS_FMU_NO_POOL", None)
    if not pool:
        env["ABS_FMU_NO_POOL"] = "1"
    done = subprocess.run([sys.executable, str(CHILD), case, str(fmu)], capture_output=True, text=True,
                          timeout=timeout, env=env, cwd=CHILD.parent)
    assert done.returncode == 0, f"{case} on {fmu.name}: exit {done.returncode}\n{done.stderr[-3000:]}"
    return json.loads(done.stdout.splitlines()[-1])


@pytest.mark.parametrize("model", ALL_MODELS)
def test_a_reused_instance_is_a_fresh_one(built_fmus, model):
    r = run_case("reuse", built_fmus[model])
    if r["parameters"]:  # the middle life really was different (NoABS has no parameter)
        assert r["accepted_changes"] > 0 and r["changed_differs"], r
    assert r["same_parameters"], "parameters of a previous life leaked into the reused instance"
    assert r["same_rows"], "a reused instance's outputs differ from a fresh one's"
    assert r["new_classes"] == 0, "pythonfmu instantiated again instead of reusing the pooled component"
    assert r["log_names"] == ["named"], r["log_names"]


def test_without_the_pool_every_instantiate_makes_a_new_class(built_fmus):
    """The contrast that shows what the pool test measures (ABS_FMU_NO_POOL=1 turns reuse off)."""
    r = run_case("reuse", built_fmus["QuarterCar"], pool=False)
    assert r["new_classes"] == 3 and r["same_rows"] and r["same_parameters"], r


@pytest.mark.parametrize("model", ["QuarterCar", "PIController"])
def test_two_threads_cycling_one_fmu_share_the_pool(built_fmus, model):
    r = run_case("threads", built_fmus[model])
    assert r["errors"] == [] and r["lives"] == 80 and r["distinct"] == 1, r


def test_memory_is_flat_over_1000_instantiate_free_cycles(built_fmus):
    """Before the pool about 14 kB a cycle (14 MB over 1000); the bound is 2 MiB."""
    pooled = run_case("memory", built_fmus["QuarterCar"])
    unpooled = run_case("memory", built_fmus["QuarterCar"], pool=False)
    assert pooled["growth_kib"] < 2048, pooled
    assert unpooled["growth_kib"] > 8 * 1024, unpooled  # the leak the pool removes is still there without it
