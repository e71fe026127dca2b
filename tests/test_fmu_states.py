"""FMU-state handles and the serialization envelope of the shim (issue 11, rows 1 and 8).

pythonfmu alone takes any pointer as a state (a crash), does not clear a freed one (a double free),
leaks the old state on "copy into an existing state", over-reads on a wrong serialize size, and is
destroyed by bytes that are not a state. Through the shim each of these is fmi2Error with a message
naming the call, and a good state still gives a bit-identical continuation. Every case of every FMU runs
in a child process (tests/fmu_state_child.py, FMPy's low-level ctypes calls) with a timeout.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ALL_MODELS

CHILD = Path(__file__).with_name("fmu_state_child.py")
NOT_OURS = "is not a state of this FMU ("


def run_case(case: str, fmu: Path, other: Path | None = None) -> dict[str, dict]:
    args = [sys.executable, str(CHILD), case, str(fmu)] + ([str(other)] if other else [])
    done = subprocess.run(args, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, f"{case} on {fmu.name}: exit {done.returncode}\n{done.stderr[-3000:]}"
    return {r["check"]: r for r in map(json.loads, done.stdout.splitlines())}


def refused(result: dict, *words: str) -> bool:
    return result["status"] == 3 and any(all(w in m for w in words) for m in result["messages"])


@pytest.mark.parametrize("model", ALL_MODELS)
def test_only_live_handles_of_this_fmu_reach_pythonfmu(built_fmus, model):
    r = run_case("handles", built_fmus[model])
    assert refused(r["set made-up pointer"], "fmi2SetFMUstate: 0x1234", NOT_OURS, model), r["set made-up pointer"]
    assert refused(r["set NULL"], "fmi2SetFMUstate: argument FMUstate must not be NULL")
    assert refused(r["size of made-up pointer"], "fmi2SerializedFMUstateSize", NOT_OURS)
    assert r["size of made-up pointer"]["size"] == 7  # untouched
    assert refused(r["free made-up pointer"], "fmi2FreeFMUstate: 0x1234", NOT_OURS)
    assert r["free made-up pointer"]["after"] == 0x1234  # not ours: not cleared either
    assert r["free NULL *state"]["status"] == 0 and not r["free NULL *state"]["messages"]
    assert r["free NULL state"]["status"] == 0 and not r["free NULL state"]["messages"]
    assert refused(r["get NULL state"], "fmi2GetFMUstate: argument FMUstate must not be NULL")
    assert refused(r["get into a made-up *state"], "fmi2GetFMUstate: *FMUstate 0x5678", NOT_OURS)
    assert r["get"]["status"] == 0
    # "copy into the existing state": the same handle, holding the new state
    assert r["get into existing"]["status"] == 0 and r["get into existing"]["same_handle"]
    assert r["set after copy"]["status"] == 0
    assert r["continuation after copy"]["same"] and r["continuation after copy"]["reference_differs"]
    assert r["free"]["status"] == 0 and r["free"]["after"] is None  # *state = NULL
    assert r["free again (host double free, *state cleared)"]["status"] == 0
    assert refused(r["set freed handle"], "fmi2SetFMUstate", NOT_OURS)
    assert refused(r["free freed handle"], "fmi2FreeFMUstate", NOT_OURS)
    assert r["the instance steps on"]["status"] == 0 and r["the instance steps on"]["finite"]


@pytest.mark.parametrize("model", ALL_MODELS)
def test_bytes_that_are_not_a_state_of_this_fmu_are_refused_before_pythonfmu(built_fmus, model):
    r = run_case("garbage_bytes", built_fmus[model])
    assert r["serialize"]["status"] == 0 and r["serialize"]["header"] == "ABSFMUS1"
    guid = r["serialize"]["guid"]
    assert refused(r["empty"], "fmi2DeSerializeFMUstate: 0 bytes are not a serialized state", "at least 78")
    assert refused(r["short text"], "11 bytes are not a serialized state")
    for name in ("truncated", "one bit flipped", "longer"):
        assert refused(r[name], "fmi2DeSerializeFMUstate: the serialized state is corrupted (CRC-32"), r[name]
    assert refused(r["wrong GUID"], "serialized state of another FMU (GUID {00000000-0000-0000-0000-000000000000})",
                   f"this FMU is {model} {guid}")
    randoms = [v for k, v in r.items() if k.startswith("random ")]
    assert len(randoms) == 12
    for v in randoms:
        assert v["status"] == 3 and v["state"] is None and v["messages"][0].startswith("fmi2DeSerializeFMUstate: "), v
    assert r["the instance steps on"]["status"] == 0 and r["the instance steps on"]["finite"]
    assert refused(r["serialize with a too large size"], "fmi2SerializeFMUstate: size = ", "(fmi2SerializedFMUstateSize)")
    assert refused(r["serialize with a too small size"], "fmi2SerializeFMUstate: size = ")
    assert refused(r["serialize into NULL"], "fmi2SerializeFMUstate: argument serializedState must not be NULL")
    assert refused(r["deserialize NULL bytes"], "fmi2DeSerializeFMUstate: argument serializedState must not be NULL")
    assert refused(r["deserialize into NULL"], "fmi2DeSerializeFMUstate: argument FMUstate must not be NULL")
    assert refused(r["size into NULL"], "fmi2SerializedFMUstateSize: argument size must not be NULL")


@pytest.mark.parametrize("model", ALL_MODELS)
def test_a_state_of_another_fmu_binary_is_refused(built_fmus, model):
    other = "Driver" if model != "Driver" else "Road"
    r = run_case("foreign_binary", built_fmus[model], built_fmus[other])
    assert refused(r["other's handle"], "fmi2SetFMUstate", NOT_OURS, model)
    assert refused(r["free other's handle"], "fmi2FreeFMUstate", NOT_OURS)
    assert refused(r["other's serialized state"], "serialized state of another FMU", f"this FMU is {model} ")
    assert r["other's serialized state"]["state"] is None
    assert r["other still uses its own"]["status"] == 0
    assert r["both step on"]["status"] == 0


@pytest.mark.parametrize("model", ALL_MODELS)
def test_serialize_deserialize_set_continues_bit_identically(built_fmus, model):
    r = run_case("continuation", built_fmus[model])
    assert all(v["status"] == 0 for v in r.values()), r
    assert r["serialization deterministic"]["same"]
    assert r["same instance"]["same"]
    assert r["deserialize into existing"]["same_handle"]
    assert r["other instance"]["same"]


def test_the_envelope_helper_reads_what_the_binary_writes(fmus):
    from abs_cosim.fmi.serialized_state import NotAnEnvelope, model_state, parse, with_model_state

    inst = fmus["QuarterCar"].instantiate("envelope")
    try:
        inst.initialize()
        blob = inst.serialize_state(inst.get_state())
        env = parse(blob)
        assert env.guid == fmus["QuarterCar"].description.guid
        assert set(json.loads(model_state(blob))) >= {"raw", "inputs", "internal"}
        assert with_model_state(blob, env.model_state) == blob
        inst.set_state(inst.deserialize_state(with_model_state(blob, env.model_state)))
        with pytest.raises(NotAnEnvelope):
            parse(blob[:-1])
    finally:
        inst.free()
