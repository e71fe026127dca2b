"""What tests/test_fmu_states.py runs in a child process: one case on one FMU binary, through FMPy's
low-level ctypes API (statuses as returned), printing one JSON line per check.

    python fmu_state_child.py CASE FMU [OTHER_FMU]
"""

from __future__ import annotations

import ctypes
import json
import random
import sys
from ctypes import POINTER, byref, c_char_p, c_double, c_int, c_size_t, c_uint, c_void_p

from fmpy import extract, read_model_description
from fmpy.fmi2 import (FMU2Slave, calloc, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, free)

MESSAGES: list[str] = []
NAMES: list[str] = []   # the instance names messages came with


def _logger(env, name, status, category, message, arg):
    # x86-64 SysV: the first variadic argument arrives like a sixth fixed one. The shim logs its own
    # messages as (..., "%s", text); pythonfmu's come as the format itself.
    text = arg if message == b"%s" else message
    MESSAGES.append((text or b"").decode("utf-8", "replace"))
    NAMES.append((name or b"").decode("utf-8", "replace"))


_LOGGER6 = ctypes.CFUNCTYPE(None, c_void_p, c_char_p, c_int, c_char_p, c_char_p, c_char_p)(_logger)
CALLBACKS = fmi2CallbackFunctions()
CALLBACKS.logger = ctypes.cast(_LOGGER6, fmi2CallbackLoggerTYPE)
CALLBACKS.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
CALLBACKS.freeMemory = fmi2CallbackFreeMemoryTYPE(free)


class Binary:
    """One FMU binary, loaded once; instances made with :meth:`instantiate`."""

    def __init__(self, path):
        self.md = read_model_description(path)
        self.dir = str(extract(path))
        self.slave = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                               modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName="i")
        self.lib = self.slave.dll
        self.uri = ("file://" + self.dir + "/resources").encode()
        self.outputs = [v.valueReference for v in self.md.modelVariables
                        if v.causality == "output" and v.type == "Real"]
        self.parameters = [v.valueReference for v in self.md.modelVariables
                           if v.causality == "parameter" and v.type == "Real"]

    def fn(self, name, restype=c_int, argtypes=None):
        f = getattr(self.lib, name)
        f.restype = restype
        if argtypes is not None:
            f.argtypes = argtypes
        return f

    def instantiate(self, name=b"i"):
        f = self.fn("fmi2Instantiate", c_void_p,
                    [c_char_p, c_int, c_char_p, c_char_p, POINTER(fmi2CallbackFunctions), c_int, c_int])
        c = f(name, 1, self.md.guid.encode(), self.uri, byref(CALLBACKS), 0, 0)
        assert c, MESSAGES
        return Instance(self, c_void_p(c))


class Instance:
    def __init__(self, binary, c):
        self.b, self.c = binary, c

    def call(self, name, *args):
        del MESSAGES[:]
        return self.b.fn(name)(self.c, *args)

    def init(self):
        return [self.call("fmi2SetupExperiment", c_int(0), c_double(0), c_double(0), c_int(0), c_double(0)),
                self.call("fmi2EnterInitializationMode"), self.call("fmi2ExitInitializationMode")]

    def step(self, t, h=1e-3):
        return self.call("fmi2DoStep", c_double(t), c_double(h), c_int(1))

    def outputs(self):
        n = len(self.b.outputs)
        values = (c_double * n)()
        assert self.call("fmi2GetReal", (c_uint * n)(*self.b.outputs), c_size_t(n), values) == 0, MESSAGES
        return list(values)

    def run(self, t0, steps):
        rows = []
        for k in range(steps):
            assert self.step(t0 + k * 1e-3) == 0, MESSAGES
            rows.append(self.outputs())
        return rows

    def get_state(self, state=None):
        state = state if state is not None else c_void_p()
        return self.call("fmi2GetFMUstate", byref(state)), state

    def set_state(self, state):
        return self.call("fmi2SetFMUstate", state)

    def free_state(self, state):
        return self.call("fmi2FreeFMUstate", byref(state))

    def serialize(self, state):
        size = c_size_t()
        st = self.call("fmi2SerializedFMUstateSize", state, byref(size))
        assert st == 0, MESSAGES
        buf = ctypes.create_string_buffer(size.value)
        st = self.call("fmi2SerializeFMUstate", state, buf, size)
        return st, buf.raw

    def deserialize(self, data, state=None):
        state = state if state is not None else c_void_p()
        st = self.call("fmi2DeSerializeFMUstate", ctypes.c_char_p(data), c_size_t(len(data)), byref(state))
        return st, state

    def free(self):
        self.b.fn("fmi2FreeInstance", None)(self.c)


def report(check, status, **extra):
    print(json.dumps({"check": check, "status": status, "messages": list(MESSAGES), **extra}), flush=True)


# ----------------------------------------------------------------------------------------- cases
def case_handles(binary, _other):
    """Made-up pointers, NULL arguments, double free, copy into an existing state."""
    i = binary.instantiate()
    i.init()
    i.run(0.0, 3)
    made_up = c_void_p(0x1234)
    report("set made-up pointer", i.set_state(made_up))
    report("set NULL", i.set_state(None))
    size = c_size_t(7)
    report("size of made-up pointer", i.call("fmi2SerializedFMUstateSize", made_up, byref(size)), size=size.value)
    report("free made-up pointer", i.free_state(made_up), after=made_up.value)
    report("free NULL *state", i.free_state(c_void_p()))
    report("free NULL state", i.call("fmi2FreeFMUstate", None))
    report("get NULL state", i.call("fmi2GetFMUstate", None))
    report("get into a made-up *state", i.get_state(c_void_p(0x5678))[0])
    st, state = i.get_state()
    report("get", st)
    # copy into the existing state: the same handle, now holding t = 3 ms's state
    reference = i.run(3e-3, 2)
    handle = state.value
    st, again = i.get_state(state)
    report("get into existing", st, same_handle=again.value == handle)
    rows_a = i.run(5e-3, 5)
    report("set after copy", i.set_state(state))
    rows_b = i.run(5e-3, 5)
    report("continuation after copy", 0, same=rows_a == rows_b, reference_differs=reference != rows_a)
    report("free", i.free_state(state), after=state.value)
    stale = c_void_p(handle)
    report("free again (host double free, *state cleared)", i.free_state(state))
    report("set freed handle", i.set_state(stale))
    report("free freed handle", i.free_state(stale))
    report("the instance steps on", i.step(10e-3), finite=all(x == x for x in i.outputs()))
    i.free()


def case_garbage_bytes(binary, _other):
    """Bytes that are not a state: refused with fmi2Error before pythonfmu sees them, many times over."""
    from abs_cosim.fmi.serialized_state import parse, with_model_state
    # (a valid envelope around bytes that are not the model's JSON is the slave's to refuse: not here)

    i = binary.instantiate()
    i.init()
    i.run(0.0, 2)
    st, state = i.get_state()
    st, good = i.serialize(state)
    report("serialize", st, header=good[:8].decode(), guid=parse(good).guid)
    rng = random.Random(11)
    flipped = bytearray(good)
    flipped[len(good) // 2] ^= 0x40
    cases = {
        "empty": b"",
        "short text": b"not a state",
        "truncated": good[:-1],
        "one bit flipped": bytes(flipped),
        "longer": good + b"\0",
        "wrong GUID": with_model_state(good, parse(good).model_state, guid="{00000000-0000-0000-0000-000000000000}"),
    }
    for k in range(12):
        cases[f"random {k}"] = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 600)))
    for name, data in cases.items():
        st, s2 = i.deserialize(data)
        report(name, st, state=s2.value)
    report("the instance steps on", i.step(2e-3), finite=all(x == x for x in i.outputs()))
    size = c_size_t()
    i.call("fmi2SerializedFMUstateSize", state, byref(size))
    buf = ctypes.create_string_buffer(size.value + 100)
    report("serialize with a too large size", i.call("fmi2SerializeFMUstate", state, buf, c_size_t(size.value + 100)))
    report("serialize with a too small size", i.call("fmi2SerializeFMUstate", state, buf, c_size_t(size.value - 1)))
    report("serialize into NULL", i.call("fmi2SerializeFMUstate", state, None, size))
    report("deserialize NULL bytes", i.call("fmi2DeSerializeFMUstate", None, c_size_t(100), byref(c_void_p())))
    report("deserialize into NULL", i.call("fmi2DeSerializeFMUstate", good, c_size_t(len(good)), None))
    report("size into NULL", i.call("fmi2SerializedFMUstateSize", state, None))
    i.free_state(state)
    i.free()


def case_foreign_binary(binary, other):
    """A state of another FMU binary in the same process: a handle and a serialized state."""
    o = Binary(other)
    i, j = binary.instantiate(), o.instantiate()
    i.init(), j.init()
    st, theirs = j.get_state()
    st, their_bytes = j.serialize(theirs)
    report("other's handle", i.set_state(theirs))
    report("free other's handle", i.free_state(c_void_p(theirs.value)))
    st, s2 = i.deserialize(their_bytes)
    report("other's serialized state", st, state=s2.value)
    report("other still uses its own", j.set_state(theirs))
    j.free_state(theirs)
    report("both step on", i.step(0.0) + j.step(0.0))
    i.free(), j.free()


def case_continuation(binary, _other):
    """serialize -> deserialize -> set gives a bit-identical continuation, in this and another instance."""
    i = binary.instantiate()
    i.init()
    i.run(0.0, 4)
    st, state = i.get_state()
    st, blob = i.serialize(state)
    first = i.run(4e-3, 8)
    st, blob2 = i.serialize(state)
    report("serialization deterministic", st, same=blob == blob2)
    st, restored = i.deserialize(blob)
    report("deserialize", st)
    report("set", i.set_state(restored))
    again = i.run(4e-3, 8)
    report("same instance", 0, same=first == again)
    st, reused = i.deserialize(blob, restored)  # into the existing state
    report("deserialize into existing", st, same_handle=reused.value == restored.value)
    other = binary.instantiate(b"other")
    other.init()
    st, theirs = other.deserialize(blob)
    report("other instance set", other.set_state(theirs))
    report("other instance", 0, same=first == other.run(4e-3, 8))
    for s in (state, restored, theirs):
        i.free_state(s)
    other.free()
    i.free()


if __name__ == "__main__":
    globals()["case_" + sys.argv[1]](Binary(sys.argv[2]), sys.argv[3] if len(sys.argv) > 3 else None)
