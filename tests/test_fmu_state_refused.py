"""fmi2SetFMUstate with a state the model cannot be in (issue 11, rows 6 and 8): fmi2Error with a message,
and the instance stays exactly as it was.

A state from another model (its serialization, deserialized into this FMU), and this model's own state
with a NaN written into an input or into the internal state, are refused; the instance then steps on
as if the call had not been made. Each FMU runs in a child process with a timeout.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from conftest import ALL_MODELS

CHILD = r'''
import json, sys
from abs_cosim.fmi.fmu import Fmu, FmuError
from abs_cosim.fmi.serialized_state import model_state, with_model_state

path, other_path = sys.argv[1], sys.argv[2]
fmu, other = Fmu(path), Fmu(other_path)
outputs = [v.name for v in fmu.variables.values() if v.causality == "output"]
h = 1e-3

def run(inst, bad_state=None):
    """Five steps; before the third, the bad state is offered. Returns (outputs per step, refusal)."""
    inst.initialize()
    rows, refusal = [], None
    for k in range(5):
        if k == 2 and bad_state is not None:
            try:
                inst.set_state(inst.deserialize_state(bad_state))
                refusal = {"status": 0, "messages": []}
            except FmuError as err:
                refusal = {"status": err.status, "messages": err.messages}
        inst.step(k * h, h)
        values = inst.get(*outputs)
        rows.append([float(x) for x in (values if isinstance(values, (list, tuple)) else [values])])
    return rows, refusal

def corrupt(serialized, where):
    state = json.loads(model_state(serialized))
    if where == "input":
        name = next(n for n, v in state["inputs"].items() if isinstance(v, float))
        state["inputs"][name] = float("nan")
    else:
        state["internal"]["x"][0] = float("nan")
    return with_model_state(serialized, json.dumps(state).encode())

clean, _ = run(fmu.instantiate("clean"))
donor = other.instantiate("donor")
donor.initialize()
probe = fmu.instantiate("probe")
probe.initialize()
own = probe.serialize_state(probe.get_state())
# the other model's state in this FMU's envelope: the shim passes it, the model must refuse it
foreign = with_model_state(own, model_state(donor.serialize_state(donor.get_state())))
state = json.loads(model_state(own))
cases = {"another model's state": foreign}
if any(isinstance(v, float) for v in state["inputs"].values()):
    cases["NaN in an input"] = corrupt(own, "input")
if state["internal"].get("x"):
    cases["NaN in the internal state"] = corrupt(own, "state")
for name, bad in cases.items():
    rows, refusal = run(fmu.instantiate("bad"), bad)
    print(json.dumps({"case": name, "refusal": refusal, "same": rows == clean}), flush=True)
'''


def _other(model: str) -> str:
    return "Driver" if model != "Driver" else "Road"


@pytest.mark.parametrize("model", ALL_MODELS)
def test_a_state_the_model_cannot_be_in_is_refused_and_changes_nothing(built_fmus, model):
    run = subprocess.run([sys.executable, "-c", CHILD, str(built_fmus[model]), str(built_fmus[_other(model)])],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    results = [json.loads(line) for line in run.stdout.splitlines()]
    assert "another model's state" in {r["case"] for r in results}
    for r in results:
        assert r["refusal"]["status"] == 3, r
        assert any("fmi2SetFMUstate refused, the instance is unchanged" in m for m in r["refusal"]["messages"]), r
        assert r["same"], f"{model}: {r['case']}: the refused state changed the run"
