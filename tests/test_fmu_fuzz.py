"""The fuzz suite (issue 11, item 5): every row of the issue's table, and seeded random sequences of legal and
illegal calls, on every FMU, in FMPy and in a C host with no Python.

Every script runs in a child process (``abs_cosim.conformance.fuzz``) that answers one line per call, with a
timeout per call; a crash or a hang fails the test at the call it happened in, and the next unit runs in a
new child. What a fixed FMU must answer is ``fuzz_calls.judge``: no crash, no hang, no status 4, no Real
output that is not finite with status OK; an illegal call (the Reference-FMUs state machine), an unknown or
mistyped value reference, a non-UTF-8 string, bytes or a handle that are not this FMU's state: status 3
with a log message (instantiate: NULL with a message), and the state unchanged, so the legal calls after it
must work. More on demand: ``ABS_FUZZ_SEQUENCES=500 ABS_FUZZ_SEED=7 pytest tests/test_fmu_fuzz.py``.
"""

from __future__ import annotations

import math
import os

import pytest

from abs_cosim.conformance import fuzz
from abs_cosim.conformance.fuzz_calls import (MUST_DO, MUST_REFUSE, Call, Judge, Result, Var, judge,
                                              names_call_and_state, real)

from conftest import ALL_MODELS

#: children the minimizer may start for the first failing sequence of an FMU (0: no minimizing)
MINIMIZE_BUDGET = int(os.environ.get("ABS_FUZZ_MINIMIZE", 8))


@pytest.fixture(scope="session")
def targets(built_fmus, tmp_path_factory):
    work = tmp_path_factory.mktemp("fuzz")
    return {t.model: t for t in fuzz.open_targets([built_fmus[m] for m in sorted(built_fmus)], work)}


@pytest.mark.parametrize("host", fuzz.HOSTS)
@pytest.mark.parametrize("model", ALL_MODELS)
def test_every_row_of_issue_11(targets, model, host):
    target = targets[model]
    runs = fuzz.run_units(target, fuzz.rows(target), host)
    assert len(runs) == len(fuzz.rows(target)) >= 30
    failing = [r for r in runs if r.violations]
    assert not failing, (f"{model} in {host}: {len(failing)} of {len(runs)} rows fail\n"
                         + "\n".join(fuzz.describe(r, limit=3) for r in failing))


@pytest.mark.parametrize("host", fuzz.HOSTS)
@pytest.mark.parametrize("model", ALL_MODELS)
def test_random_call_sequences(targets, model, host):
    target = targets[model]
    units = fuzz.random_units(target)
    assert sum(len(u.calls) for u in units) >= 200  # a few hundred calls per FMU and host
    runs = fuzz.run_units(target, units, host)
    failing = [r for r in runs if r.violations]
    if failing:
        smallest = fuzz.minimize(target, failing[0].unit, host, budget=MINIMIZE_BUDGET)
        script = "\n".join(f"    {c.line()}" for c in smallest.calls)
        pytest.fail(f"{model} in {host}, seed {fuzz.SEED} (ABS_FUZZ_SEED): {len(failing)} of {len(runs)} sequences "
                    f"fail\n" + "\n".join(fuzz.describe(r, limit=3) for r in failing[:3])
                    + f"\nsmallest failing sequence found ({len(smallest.calls)} calls, the last one fails):\n{script}")


# ---- the judge itself, on made-up answers: it fails what is wrong and passes what is right
VARS = {0: Var(0, "u", "Real", "input", "continuous", "0.0"), 1: Var(1, "y", "Real", "output", "continuous", None),
        2: Var(2, "k", "Real", "parameter", "fixed", "1.0")}


def _verdicts(lines_and_answers, substepping=False):
    calls = [Call(*c) if isinstance(c, tuple) else c for c, _ in lines_and_answers]
    results = [Result(s, tuple(vals), msgs) for _, (s, vals, msgs) in lines_and_answers]
    return [(v.index, v.kind) for v in judge(calls, results, VARS, substepping)]


INIT = [(fuzz.INSTANTIATE, (0, (), [])), (("setupExperiment", (0, real(0.0), real(0.0), 0, real(0.0))), (0, (), [])),
        (("enterInit",), (0, (), [])), (("exitInit",), (0, (), []))]


def test_the_judge_passes_a_legal_run_and_a_proper_refusal():
    run = INIT + [(("doStep", (real(0.0), real(1e-3))), (0, (), [])),
                  (("doStep", (real(0.0), real(1e-3))),
                   (3, (), [(3, "fmi2DoStep: currentCommunicationPoint = 0 is not where the last step ended")])),
                  (("terminate",), (0, (), [])),
                  (("doStep", (real(1e-3), real(1e-3))), (3, (), [(3, "fmi2DoStep is not allowed in state Terminated")])),
                  (("getReal", ("0", "1")), (0, ("0.0", "2.5"), [])), (("free",), (0, (), []))]
    assert _verdicts(run) == []


def test_the_judge_fails_what_issue_11_reports():
    run = [(fuzz.INSTANTIATE, (0, (), [])),
           (("exitInit",), (0, (), [])),                                          # accepted: no state machine
           (("getReal", ("999999",)), (4, ("0.0",), [(4, "Fatal py exception")])),  # Fatal
           (("enterInit",), (3, (), [])),                   # illegal now (the judge follows the FMU): no message
           (("setReal", ("1", real(2.0))), (3, (), [(3, "y: refused")]))]         # an output: refused, fine
    assert _verdicts(run) == [(1, "accepted"), (2, "fatal"), (3, "no message")]
    refused = INIT + [(("getReal", ("0",)), (3, (), [(3, "no")])), (("terminate",), (0, (), []))]
    assert _verdicts(refused) == [(4, "refused")]
    after = INIT + [(("getReal", ("0", "1")), (0, ("0.0", "nan"), []))]
    assert _verdicts(after) == [(4, "non-finite")]
    named = INIT[:2] + [(("doStep", (real(0.0), real(1e-3))), (3, (), [(3, "state = 'not initialised'")]))]
    assert _verdicts(named) == [(2, "message")]
    assert names_call_and_state("fmi2DoStep is not allowed in state Instantiated", "doStep", {"Instantiated"})


def test_the_judge_follows_the_state_the_fmu_reached():
    j = Judge(VARS, substepping=True)
    for c in (fuzz.INSTANTIATE, fuzz.setup(), Call("enterInit"), Call("exitInit")):
        j.update(c, MUST_DO, 0)
    assert j.expectation(fuzz.step(0.0, 1e6))[0] == MUST_REFUSE          # beyond the sub-step budget
    assert j.expectation(Call("setReal", (2, "1.0")))[0] == MUST_REFUSE   # a fixed parameter after init
    assert j.expectation(Call("setReal", (0, real(math.nan))))[0] == MUST_REFUSE
    j.update(Call("setReal", (0, real(1e300))), MUST_DO, 0)              # accepted: the next step may fail
    assert j.expectation(fuzz.step(0.0))[0] == "may"
    j.update(fuzz.step(0.0), "may", 3)                                    # refused, or failed in the model
    assert j.expectation(fuzz.step(0.0))[0] == "may" and j.expectation(Call("terminate"))[0] == MUST_DO


def test_the_random_sequences_are_seeded(targets):
    target = targets["QuarterCar"]
    a, b = fuzz.random_units(target, seed=3), fuzz.random_units(target, seed=3)
    assert [c.line() for u in a for c in u.calls] == [c.line() for u in b for c in u.calls]
    assert [c.line() for u in a for c in u.calls] != [c.line() for u in fuzz.random_units(target, seed=4)
                                                      for c in u.calls]
    kinds = {c.name for u in a for c in u.calls}
    assert {"instantiate", "doStep", "setReal", "getReal", "getState", "free"} <= kinds


@pytest.mark.parametrize("host", fuzz.HOSTS)
def test_a_crash_is_caught_at_its_call_and_the_next_unit_runs(targets, host):
    """A unit that kills its child (pythonfmu's SIGABRT for a NULL instance name, or a fixed FMU's NULL: either
    way the next unit runs, in a new child if need be, and the legal one passes)."""
    target = targets["NoABS"]
    legal = fuzz.Unit("legal", fuzz.initialized() + fuzz.usable(target))
    runs = fuzz.run_units(target, [fuzz.Unit("null name", [Call("instantiate", ("NULL", "-", "-", 1), MUST_REFUSE)]),
                                   legal], host)
    assert runs[0].end is None or runs[0].end[0] == "crash"
    assert [len(r.results) for r in runs] == [len(runs[0].results), len(legal.calls)]
    assert runs[1].violations == [] and [r.status for r in runs[1].results] == [0] * len(legal.calls)


# ---- the report command
@pytest.mark.parametrize("args, message", [
    (["fuzz", "--hosts", "java"], "--hosts: unknown host java; allowed: fmpy, c"),
    (["fuzz", "--sequences", "-1"], "--sequences = -1: allowed 0 (the rows only) or more"),
    (["fuzz", "missing.fmu"], "FMU not found: missing.fmu"),
    (["fuzz", "--page", "missing.md"], "--page missing.md: no such page"),
])
def test_the_fuzz_command_refuses_bad_input_in_one_line(capsys, args, message):
    from abs_cosim.apps.cli import main

    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("abs-cosim: error: ") and message in err


def test_the_fuzz_command_writes_what_each_fmu_returns_into_the_page(built_fmus, tmp_path, capsys):
    import json

    from abs_cosim.apps.cli import main

    page = tmp_path / "importers.md"
    page.write_text("# Importers\n\n<!-- fuzz:begin -->\nold\n<!-- fuzz:end -->\nafter\n")
    code = main(["fuzz", str(built_fmus["NoABS"]), str(built_fmus["Road"]), "--hosts", "c", "--sequences", "1",
                 "--page", str(page), "--json"])
    out = json.loads(capsys.readouterr().out)
    rows = {(r["model"], r["row"]): r for r in out["rows"]}
    assert {m for m, _ in rows} == {"NoABS", "Road"} and len(rows) >= 60
    assert code == (0 if not any(r["violations"] for r in out["rows"]) and not out["sequences_failing"] else 1)
    text = page.read_text()
    assert text.startswith("# Importers\n\n<!-- fuzz:begin -->\nGenerated by `abs-cosim fuzz") and "\nold\n" not in text
    assert text.endswith("<!-- fuzz:end -->\nafter\n")
    assert "| fmi2Instantiate with a wrong GUID (NULL) | accepted |" in text   # the row, with issue 11's before
    t = rows[("Road", "fmi2DoStep with t going back")]
    assert t["returned"] == "3 (Error)" and "currentCommunicationPoint" in t["message"] and not t["violations"]


def test_a_hang_is_caught_at_its_call(targets, monkeypatch):
    """A child that stops answering (here a stand-in driver that sleeps at its second call) is killed after the
    call timeout, and the hang is reported at that call."""
    import sys

    stand_in = ("import sys, time\nfor i, line in enumerate(l for l in sys.stdin if not l.startswith(('fmu', 'other'))):\n"
                "    time.sleep(30 if i == 1 else 0)\n    print('R', i, 0, flush=True)\n")
    monkeypatch.setattr(fuzz, "driver_command", lambda host: ([sys.executable, "-c", stand_in], None))
    unit = fuzz.Unit("sleeps", [fuzz.INSTANTIATE, fuzz.setup(), Call("enterInit")])
    run = fuzz.run_units(targets["NoABS"], [unit], "fmpy", timeout=1.0)[0]
    assert len(run.results) == 1 and run.end[0] == "hang"
    assert [(v.index, v.kind) for v in run.violations] == [(1, "hang")]


def test_both_hosts_answer_alike(targets):
    """The same script gives the same statuses and the same numbers in FMPy and in the C host."""
    target = targets["QuarterCar"]
    reals = tuple(str(v.vr) for v in target.of("Real"))
    unit = fuzz.Unit("alike", fuzz.initialized() + [fuzz.step(0.0), fuzz.step(0.0), fuzz.step(1e-3, 1e6),
                                                    fuzz.step(1e-3), Call("getReal", reals), Call("free")])
    answers = {host: fuzz.run_units(target, [unit], host)[0].results for host in fuzz.HOSTS}
    statuses = {host: [r.status for r in results] for host, results in answers.items()}
    assert statuses["fmpy"] == statuses["c"] == [0, 0, 0, 0, 0, 3, 3, 0, 0, 0]
    values = {host: [float(x) for x in results[-2].values] for host, results in answers.items()}
    assert values["fmpy"] == values["c"] and len(values["c"]) == len(reals)


def test_the_judge_survives_an_fmu_that_accepts_an_unknown_reference():
    run = INIT[:1] + [(("setReal", ("999999", real(1.0))), (0, (), [])), (("getReal", ("999999",)), (0, ("1.0",), []))]
    assert _verdicts(run) == [(1, "accepted"), (2, "accepted")]
