"""Hostile time and step arguments (issue 11, the hang and non-finite rows): fmi2Error with a message, no hang.

Each FMU's cases run in a child process with a timeout (the reproducers of
docs/dev/issue-11-repro/cases.py, through our own FMPy layer), so a hang fails that FMU's test and
not the suite. Every case uses a fresh instance; a refused call must leave the instance usable.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from abs_physics.registry import MODELS

from conftest import ALL_MODELS

FMI2_ERROR = 3
CHILD_TIMEOUT = 120  # s for all of one FMU's cases; a hang used to be for ever
SAMPLED = ("PIController", "SlidingModeController", "RuleBasedABS", "BangBangABS")
#: the models whose work per doStep grows with h: QuarterCar's 1 ms sub-steps, the controllers' samples
SUBSTEPPING = ("QuarterCar", *SAMPLED)

# The child: runs the named cases on one FMU and prints one JSON line per case as it finishes.
CHILD = r'''
import json, math, sys
from abs_cosim.fmi.fmu import Fmu, FmuError

path, cases = sys.argv[1], json.loads(sys.argv[2])
fmu = Fmu(path)
outputs = [v.name for v in fmu.variables.values() if v.causality == "output"]

def attempt(f):
    try:
        f()
        return {"status": 0, "messages": []}
    except FmuError as err:
        return {"status": err.status, "function": err.function, "messages": err.messages}

for name, case in cases.items():
    inst = fmu.instantiate("robust")
    if case["kind"] == "step":
        r = attempt(lambda: inst.initialize(**case.get("values", {})))
        if r["status"] == 0:
            r = attempt(lambda: inst.step(case["t"], case["h"]))
    elif case["kind"] == "start":
        r = attempt(lambda: inst.setup(case["t0"]))
    elif case["kind"] == "init":
        r = attempt(lambda: inst.initialize(**case["values"]))
    elif case["kind"] == "unchanged":  # the same run with and without refused calls in between
        h = case["h"]
        clean = fmu.instantiate("clean")
        rows = {"bad": [], "clean": []}
        refused = []
        for which, i in (("bad", inst), ("clean", clean)):
            if which == "bad" and case.get("bad_start"):
                refused.append(attempt(lambda: i.setup(math.nan)))
            i.initialize(**case.get("values", {}))
            for k in range(6):
                if which == "bad" and k == 3:
                    for t, hh in case["bad_steps"]:
                        refused.append(attempt(lambda: i.step(t, hh)))
                        rows["bad"].append(i.get(*outputs))  # a refused step changed nothing
                i.step(k * h, h)
                rows[which].append(i.get(*outputs))
        clean.free()
        r = {"rows": rows, "refused": refused, "outputs": outputs}
    inst.free()
    print(json.dumps({"case": name, **r}), flush=True)
'''


def run_cases(path, cases: dict) -> dict:
    """{case name: result} of the cases run in one child; a child that hangs or dies fails the test."""
    try:
        done = subprocess.run([sys.executable, "-c", CHILD, str(path), json.dumps(cases)],
                              capture_output=True, text=True, timeout=CHILD_TIMEOUT)
    except subprocess.TimeoutExpired as err:
        out = err.stdout.decode() if isinstance(err.stdout, bytes) else (err.stdout or "")
        finished = [json.loads(line)["case"] for line in out.splitlines() if line.startswith("{")]
        pending = [c for c in cases if c not in finished]
        pytest.fail(f"{path.name}: hung (> {CHILD_TIMEOUT} s) in case {pending[0]!r}")
    assert done.returncode == 0, f"{path.name}: child exit {done.returncode}: {done.stderr[-2000:]}"
    results = {}
    for line in done.stdout.splitlines():
        if line.startswith("{"):
            r = json.loads(line)
            results[r.pop("case")] = r
    assert set(results) == set(cases), done.stderr[-2000:]
    return results


def refused(result, function, message):
    assert result["status"] == FMI2_ERROR, result
    assert result["function"] == function, result
    assert any(message in m for m in result["messages"]), result["messages"]
    assert all("\n" not in m and "Traceback" not in m for m in result["messages"])


def bad_step_cases(model):
    cases = {
        "t=nan": dict(kind="step", t=math.nan, h=1e-3),
        "t=inf": dict(kind="step", t=math.inf, h=1e-3),
        "t=-1": dict(kind="step", t=-1.0, h=1e-3),
        "t=0.5 (not where the last step ended)": dict(kind="step", t=0.5, h=1e-3),
        "h=nan": dict(kind="step", t=0.0, h=math.nan),
        "h=0": dict(kind="step", t=0.0, h=0.0),
        "h=-1e-3": dict(kind="step", t=0.0, h=-1e-3),
        "startTime=nan": dict(kind="start", t0=math.nan),
        "startTime=inf": dict(kind="start", t0=math.inf),
    }
    if model in SUBSTEPPING:
        cases |= {"h=1e300": dict(kind="step", t=0.0, h=1e300), "h=1e6": dict(kind="step", t=0.0, h=1e6)}
    if model in SAMPLED:
        cases |= {"Ts=1e-300": dict(kind="init", values={"Ts": 1e-300}),
                  "Ts=nan": dict(kind="init", values={"Ts": math.nan})}
    if model == "QuarterCar":
        cases |= {"v0=1e300": dict(kind="init", values={"v0": 1e300})}
    if model == "RuleBasedABS":
        cases |= {"A_plus=nan": dict(kind="init", values={"A_plus": math.nan})}
    return cases


EXPECTED = {  # case -> (the FMI function that returns fmi2Error, what its message says)
    "t=nan": ("fmi2DoStep", "currentCommunicationPoint = nan is out of range: allowed [0, inf)"),
    "t=inf": ("fmi2DoStep", "currentCommunicationPoint = inf is out of range: allowed [0, inf)"),
    "t=-1": ("fmi2DoStep", "currentCommunicationPoint = -1 is out of range: allowed [0, inf)"),
    "t=0.5 (not where the last step ended)": (
        "fmi2DoStep", "currentCommunicationPoint = 0.5 is not where the previous step ended (or startTime): "
                      "allowed 0 within 1e-09"),
    "h=nan": ("fmi2DoStep", "communicationStepSize = nan is out of range: allowed (0, inf)"),
    "h=0": ("fmi2DoStep", "communicationStepSize = 0 is out of range: allowed (0, inf)"),
    "h=-1e-3": ("fmi2DoStep", "communicationStepSize = -0.001 is out of range: allowed (0, inf)"),
    "startTime=nan": ("fmi2SetupExperiment", "fmi2SetupExperiment refused: startTime = nan is out of range: "
                                             "allowed [0, inf)"),
    "startTime=inf": ("fmi2SetupExperiment", "startTime = inf is out of range"),
    # parameters are range-checked when set (the set call fails, the old value stays)
    "Ts=1e-300": ("fmi2SetReal", "Ts = 1e-300 is out of range: allowed [1e-06, 1]"),
    "Ts=nan": ("fmi2SetReal", "Ts = nan is out of range: allowed [1e-06, 1]"),
    "v0=1e300": ("fmi2SetReal", "v0 = 1e+300 is out of range: allowed [0, 100]"),
    "A_plus=nan": ("fmi2SetReal", "A_plus = nan is out of range: allowed (0, 1000] (not a finite number)"),
}


def expected_work_message(model, h):
    """The sub-step budget's message: h in (0, 1e6 internal steps] per doStep (1 ms sub-steps, or samples)."""
    each = 1e-3 if model == "QuarterCar" else _defaults(model)["Ts"]
    return (f"communicationStepSize = {h:g} is out of range: allowed (0, {1e6 * each:g}] s here (it needs "
            f"{h / each:.3g} internal steps of {each:g} s: at most 1000000 per fmi2DoStep)")


@pytest.mark.parametrize("model", ALL_MODELS)
def test_hostile_time_and_step_give_fmi2error_not_a_hang(built_fmus, model):
    results = run_cases(built_fmus[model], bad_step_cases(model))
    for case, result in results.items():
        if case in EXPECTED:
            refused(result, *EXPECTED[case])
        else:
            h = float(case.split("=")[1])
            refused(result, "fmi2DoStep", expected_work_message(model, h))
            assert "at most 1000000 per fmi2DoStep" in result["messages"][-1]


@pytest.mark.parametrize("model", ALL_MODELS)
def test_a_refused_call_changes_nothing(built_fmus, model):
    """Refused setupExperiment and doSteps leave the instance as it was: the run goes on exactly as an
    untouched instance's, output for output, to the last bit."""
    h = 1e-3
    bad = [[math.nan, h], [math.inf, h], [3 * h, -h], [3 * h, math.nan], [0.5, h], [2 * h, h]]
    if model in SUBSTEPPING:
        bad += [[3 * h, 1e300], [3 * h, 1e6]]
    values = {"v": 30.0, "omega": 90.0, "Tb_driver": 1500.0} if model in SAMPLED else {}
    r = run_cases(built_fmus[model], {"unchanged": dict(kind="unchanged", h=h, bad_steps=bad, bad_start=True,
                                                        values=values)})["unchanged"]
    assert [x["status"] for x in r["refused"]] == [FMI2_ERROR] * (len(bad) + 1), r["refused"]
    rows, clean = r["rows"]["bad"], r["rows"]["clean"]
    # during the refused steps the outputs stay those after the third step; then both runs agree
    assert rows[3:3 + len(bad)] == [clean[2]] * len(bad)
    assert rows[:3] + rows[3 + len(bad):] == clean


@pytest.mark.parametrize("model", ["PIController", "SlidingModeController"])
def test_a_refused_nan_start_time_keeps_the_controller_commanding(built_fmus, model):
    """Before: setupExperiment(NaN) returned OK and the command stayed 0 for ever (no sample was ever due).
    Now it is refused, and after a legal setupExperiment the controller commands what an untouched one does."""
    values = {"v": 30.0, "omega": 90.0, "Tb_driver": 1500.0}
    r = run_cases(built_fmus[model], {"unchanged": dict(kind="unchanged", h=1e-3, bad_steps=[], bad_start=True,
                                                        values=values)})["unchanged"]
    refused(r["refused"][0], "fmi2SetupExperiment", "startTime = nan is out of range")
    assert r["rows"]["bad"] == r["rows"]["clean"]
    commands = [row[r["outputs"].index("Tb_cmd")] for row in r["rows"]["clean"]]
    assert min(commands) > 500.0, commands  # it commands from the first sample on (used to stay 0)


def test_the_physics_refuses_loop_count_parameters():
    """The bounds live in from_values, so the reference engine refuses them too (and the quarter car's
    step, which the FMU runs, refuses an h beyond its sub-step budget itself)."""
    from abs_physics.errors import ParameterError
    from abs_physics.model import MAX_SUBSTEPS
    from abs_physics.quarter_car import CarState, step

    for model in SAMPLED:
        for Ts in (1e-300, 0.0, math.nan, math.inf, 1e300, 9.9e-7, 1.01):
            with pytest.raises(ParameterError, match=r"Ts = .* is out of range: allowed \[1e-06, 1\]"):
                MODELS[model].from_values(_defaults(model, Ts=Ts))
        for Ts in (1e-6, 1.0):
            assert MODELS[model].from_values(_defaults(model, Ts=Ts)).sample_period == Ts
    for v0 in (1e300, math.inf, 100.001):
        with pytest.raises(ParameterError, match="v0 = .* is out of range: allowed \\[0, 100\\]"):
            MODELS["QuarterCar"].from_values(_defaults("QuarterCar", v0=v0))
    with pytest.raises(ParameterError, match="A_plus = nan"):
        MODELS["RuleBasedABS"].from_values(_defaults("RuleBasedABS", A_plus=math.nan))
    car = MODELS["QuarterCar"].from_values(_defaults("QuarterCar")).car
    with pytest.raises(ParameterError, match="at most 1000000 per step"):
        step(CarState(20.0, 60.0, 0.0), -1000.0, 0.0, 4000.0, 1e300, car)
    assert MAX_SUBSTEPS == 1_000_000


def _defaults(model, **changes):
    from abs_cosim.build.builder import load_slave_class
    from abs_physics.presets import apply_preset

    slave = load_slave_class(model)
    values = {v.name: v.start for v in slave.VARIABLES if v.kind == "parameter"} | changes
    return apply_preset(values, slave.PRESETS, slave.DEFAULT_PRESET) if slave.PRESETS else values
