"""Child process of tests/test_fmu_shim.py: ``python shim_cases.py CASE FMU`` runs one case against the
FMU's binary through FMPy's low-level ctypes API (no FMPy status checks) and prints one JSON object:
what each call returned and which messages reached the importer's logger.

Every call a case makes may be one that used to crash the host, so each case runs in its own process.
"""

from __future__ import annotations

import ctypes
import json
import math
import os
import pathlib
import shutil
import sys
import tempfile
from ctypes import POINTER, byref, c_char_p, c_double, c_int, c_size_t, c_uint, c_void_p

from fmpy import extract, read_model_description
from fmpy.fmi2 import (FMU2Slave, calloc, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, free)

LOG: list[dict] = []


def _logger(env, name, status, category, message, arg):
    # x86-64 SysV: the first variadic argument arrives like a sixth fixed one. The shim always calls
    # logger(..., "%s", text); anything else (pythonfmu's own format) is taken as the text
    text = arg if message == b"%s" else message
    LOG.append({"name": name.decode("utf-8", "replace") if name else None, "status": status,
                "category": category.decode() if category else None,
                "text": text.decode("utf-8", "replace") if text else ""})


_LOGGER6 = ctypes.CFUNCTYPE(None, c_void_p, c_char_p, c_int, c_char_p, c_char_p, c_char_p)(_logger)
CALLBACKS = fmi2CallbackFunctions()
CALLBACKS.logger = ctypes.cast(_LOGGER6, fmi2CallbackLoggerTYPE)
CALLBACKS.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
CALLBACKS.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
NO_LOGGER = fmi2CallbackFunctions()  # every callback NULL

C_TYPES = {"Real": c_double, "Integer": c_int, "Boolean": c_int, "String": c_char_p}
H = 1e-3


def messages() -> list[str]:
    """The texts logged since the last call, and forget them."""
    texts = [m["text"] for m in LOG]
    LOG.clear()
    return texts


class Raw:
    """One FMU binary, called raw."""

    def __init__(self, fmu: str, unzipdir: str | None = None):
        self.md = read_model_description(fmu)
        self.dir = unzipdir or extract(fmu)
        self.slave = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                               modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName="i")
        self.lib = self.slave.dll
        self.vars = self.md.modelVariables
        self.c = None

    def fn(self, name, restype=c_int):
        f = getattr(self.lib, name)
        f.restype = restype
        return f

    def uri(self) -> bytes:
        return ("file://" + os.path.join(self.dir, "resources")).encode()

    def instantiate(self, name=b"inst", fmutype=1, guid=None, uri=None, callbacks=CALLBACKS, logging_on=0):
        f = self.fn("fmi2Instantiate", c_void_p)
        f.argtypes = [c_char_p, c_int, c_char_p, c_char_p, POINTER(fmi2CallbackFunctions), c_int, c_int]
        guid = self.md.guid.encode() if guid is None else guid
        self.c = f(name, fmutype, guid, self.uri() if uri is None else uri, byref(callbacks), 0, logging_on)
        return self.c

    def call(self, name, *args, c=None):
        return self.fn(name)(c_void_p(self.c if c is None else c), *args)

    def init(self):
        return [self.call("fmi2SetupExperiment", c_int(0), c_double(0), c_double(0.0), c_int(0), c_double(0)),
                self.call("fmi2EnterInitializationMode"), self.call("fmi2ExitInitializationMode")]

    def get(self, kind, vrs):
        n = len(vrs)
        values = (C_TYPES[kind] * max(n, 1))()
        status = self.call(f"fmi2Get{kind}", (c_uint * max(n, 1))(*vrs), c_size_t(n), values)
        return status, [v.decode() if isinstance(v, bytes) else v for v in values[:n]]

    def set(self, kind, vrs, values):
        n = len(vrs)
        return self.call(f"fmi2Set{kind}", (c_uint * n)(*vrs), c_size_t(n), (C_TYPES[kind] * n)(*values))

    def step(self, t, h=H):
        return self.call("fmi2DoStep", c_double(t), c_double(h), c_int(1))

    def outputs(self):
        """Every output's value, by name."""
        got = {}
        for v in self.vars:
            if v.causality == "output":
                got[v.name] = self.get(v.type, [v.valueReference])[1][0]
        return got

    def run(self, steps=20):
        """Initialise and step; the outputs after each step."""
        statuses, rows = self.init(), []
        for k in range(steps):
            statuses.append(self.step(k * H))
            rows.append(self.outputs())
        return statuses, rows

    def free(self, c=None):
        f = self.fn("fmi2FreeInstance", None)
        f(c_void_p(self.c if c is None else c))


def vr_of(raw, **where):
    for v in raw.vars:
        if all(getattr(v, k) == x for k, x in where.items()):
            return v
    return None


def sample_value(kind):
    return {"Real": 1.0, "Integer": 1, "Boolean": 1, "String": b"x"}[kind]


# ---------------------------------------------------------------------------------------------- cases
def case_table(fmu):
    """Every VR of the XML by the getter of its type and by the other three; VRs the XML does not have."""
    raw = Raw(fmu)
    raw.instantiate()
    raw.init()
    messages()
    rows = []
    for v in raw.vars:
        for kind in C_TYPES:
            status, _ = raw.get(kind, [v.valueReference])
            rows.append({"vr": v.valueReference, "name": v.name, "type": v.type, "getter": kind,
                         "status": status, "messages": messages()})
    known = {v.valueReference for v in raw.vars}
    unknown = [max(known) + 1, 999999, 2 ** 31 + 1, 2 ** 32 - 1]
    refused = []
    for vr in unknown:
        for kind in C_TYPES:
            refused.append({"vr": vr, "getter": kind, "status": raw.get(kind, [vr])[0], "messages": messages()})
            refused.append({"vr": vr, "setter": kind, "status": raw.set(kind, [vr], [sample_value(kind)]),
                            "messages": messages()})
    raw.free()
    return {"rows": rows, "unknown": refused}


def case_setters(fmu):
    """Setters: wrong type, outputs, fixed parameters after init; a refused call of several VRs changes none."""
    raw = Raw(fmu)
    raw.instantiate()
    out = {}
    v = vr_of(raw, causality="output")
    out["set_output"] = {"vr": v.valueReference, "name": v.name,
                         "status": raw.set(v.type, [v.valueReference], [sample_value(v.type)]),
                         "messages": messages()}
    wrong = {"Real": "Integer", "Integer": "Real", "Boolean": "Real", "String": "Real"}
    v = vr_of(raw, causality="parameter") or vr_of(raw, causality="input")
    out["wrong_type"] = {"vr": v.valueReference, "name": v.name, "type": v.type, "setter": wrong[v.type],
                         "status": raw.set(wrong[v.type], [v.valueReference], [sample_value(wrong[v.type])]),
                         "messages": messages()}
    real_input = vr_of(raw, causality="input", type="Real")
    raw.init()
    messages()
    if real_input is not None:
        vr = real_input.valueReference
        before = raw.get("Real", [vr])[1][0]
        status = raw.set("Real", [vr, 999999], [before + 1.0, 0.0])
        out["mixed"] = {"status": status, "messages": messages(), "before": before,
                        "after": raw.get("Real", [vr])[1][0]}
        status = raw.set("Real", [vr], [math.nan])
        out["nan_input"] = {"status": status, "messages": messages(), "after": raw.get("Real", [vr])[1][0],
                            "step": raw.step(0.0), "step_messages": messages()}
    p = vr_of(raw, causality="parameter", type="Real")
    if p is not None:
        out["fixed_after_init"] = {"vr": p.valueReference, "name": p.name,
                                   "status": raw.set("Real", [p.valueReference], [1.0]), "messages": messages()}
    raw.free()
    return out


def case_strings(fmu):
    """fmi2SetString: NULL, every kind of invalid UTF-8, a '%' format in a value."""
    raw = Raw(fmu)
    v = vr_of(raw, type="String", causality="parameter")
    if v is None:
        return {"n/a": True}
    raw.instantiate()
    out = {"vr": v.valueReference, "name": v.name, "bad": {}}
    bad = {"lone 0xff": b"\xff\xfe", "overlong /": b"\xc0\xaf", "overlong 3 bytes": b"\xe0\x80\xaf",
           "surrogate": b"\xed\xa0\x80", "above U+10FFFF": b"\xf4\x90\x80\x80", "truncated": b"ab\xc3"}
    for label, value in bad.items():
        out["bad"][label] = {"status": raw.set("String", [v.valueReference], [value]), "messages": messages()}
    n = 1
    status = raw.call("fmi2SetString", (c_uint * n)(v.valueReference), c_size_t(n), (c_char_p * n)(None))
    out["null"] = {"status": status, "messages": messages()}
    out["valid"] = {"status": raw.set("String", [v.valueReference], ["é €𝄞".encode()]), "messages": messages()}
    out["percent"] = {"status": raw.set("String", [v.valueReference], [b"%s%s%n%n%s"]), "messages": messages()}
    out["init"] = {"statuses": raw.init(), "messages": messages()}
    raw.free()
    return out


def case_instantiate(fmu):
    """fmi2Instantiate's refusals: NULL and the right thing for each argument."""
    raw = Raw(fmu)
    uri = raw.uri()
    out = {}

    def attempt(label, **kw):
        c = raw.instantiate(**kw)
        out[label] = {"null": not c, "messages": messages(), "names": []}
        if c:
            raw.free()

    attempt("no logger", callbacks=NO_LOGGER)
    attempt("NULL name", name=None)
    attempt("empty name", name=b"")
    f = raw.fn("fmi2Instantiate", c_void_p)
    f.argtypes = [c_char_p, c_int, c_char_p, c_char_p, POINTER(fmi2CallbackFunctions), c_int, c_int]
    c = f(b"inst", 1, None, uri, byref(CALLBACKS), 0, 0)
    out["NULL GUID"] = {"null": not c, "messages": messages()}
    attempt("wrong GUID", guid=b"{00000000-0000-0000-0000-000000000000}")
    attempt("ModelExchange", fmutype=0)
    attempt("fmuType 7", fmutype=7)
    c = f(b"inst", 1, raw.md.guid.encode(), None, byref(CALLBACKS), 0, 0)
    out["NULL location"] = {"null": not c, "messages": messages()}
    resources = os.path.join(raw.dir, "resources")
    uris = {"file:///p": "file://" + resources, "file:/p": "file:" + resources,
            "file://localhost/p": "file://localhost" + resources, "plain path": resources,
            "trailing slash": "file://" + resources + "/",
            "every char escaped": "file://" + "/".join("".join(f"%{b:02X}" for b in part.encode())
                                                        for part in resources.split("/")),
            "other host": "file://elsewhere" + resources, "malformed escape": "file://" + resources + "%zz",
            "truncated escape": "file://" + resources + "%4", "escaped NUL": "file://" + resources + "%00",
            "relative": "resources", "http": "http://example.org/resources",
            "wrong folder": "file:///nonexistent/resources"}
    for label, u in uris.items():
        attempt(label, uri=u.encode())
    # a copy with other start values (harness/engines/ssp_starts.py) shares the binary: its GUID is
    # taken when its resources folder records it as a copy of this FMU, and only then
    record = os.path.join(resources, "guid-of-copy.txt")
    copy_guid = b"{11111111-2222-3333-4444-555555555555}"
    for label, model_guid in (("copy", raw.md.guid), ("copy of another FMU", "{00000000-0000-0000-0000-0000000000ff}")):
        with open(record, "w") as f:
            f.write(f"{copy_guid.decode()}\n{model_guid}\n")
        attempt(label, guid=copy_guid)
    attempt("copy record, another GUID", guid=b"{22222222-2222-3333-4444-555555555555}")
    os.remove(record)
    LOG.clear()
    c = raw.instantiate(name="the host's é".encode())
    raw.set("Real", [999999], [0.0])
    out["host name"] = {"names": [m["name"] for m in LOG]}
    raw.free()
    return out


def case_fmpy_uri(fmu):
    """The same run from a folder FMPy's own URI percent-encodes ('+', '(', ' ', 'é'), from one whose name
    pythonfmu would misread ('%20'), from a non-UTF-8 one, and from a plain one: the same outputs."""
    base = tempfile.mkdtemp()
    runs = {}
    link_folders_before = set(pathlib.Path(tempfile.gettempdir()).glob("abs-fmu-*"))
    for label, folder in (("plain", b"plain"), ("fmpy", "a+b (c) é".encode()), ("percent20", b"x%20y"),
                          ("non-UTF-8", b"bad\xff")):
        d = os.path.join(base.encode(), folder)
        os.makedirs(d)
        extract(fmu, d.decode("utf-8", "surrogateescape"))
        raw = Raw(fmu, d.decode("utf-8", "surrogateescape"))
        resources = pathlib.Path(os.fsdecode(os.path.join(d, b"resources")))
        uri = resources.as_uri().encode() if label != "non-UTF-8" else b"file://" + os.path.join(d, b"resources").replace(b"\xff", b"%FF")
        c = raw.instantiate(uri=uri)
        entry = {"uri": uri.decode("utf-8", "replace"), "null": not c, "messages": messages(),
                 "link folders while instantiated": len(set(pathlib.Path(tempfile.gettempdir()).glob("abs-fmu-*"))
                                                        - link_folders_before)}
        if c:
            statuses, rows = raw.run()
            entry.update(statuses=statuses, rows=rows)
            raw.free()
        runs[label] = entry
    left = set(pathlib.Path(tempfile.gettempdir()).glob("abs-fmu-*")) - link_folders_before
    shutil.rmtree(base, ignore_errors=True)
    return {"runs": runs, "link folders left": sorted(map(str, left))}


def case_state_machine(fmu):
    """Illegal calls in each state: fmi2Error with the call and the state; the instance carries on."""
    raw = Raw(fmu)
    raw.instantiate()
    out = []
    real = vr_of(raw, type="Real", causality="output") or vr_of(raw, type="Real")

    def record(label, status):
        out.append({"call": label, "status": status, "messages": messages()})

    record("doStep in Instantiated", raw.step(0.0))
    record("getReal in Instantiated", raw.get("Real", [real.valueReference])[0])
    record("exitInit in Instantiated", raw.call("fmi2ExitInitializationMode"))
    record("terminate in Instantiated", raw.call("fmi2Terminate"))
    record("setupExperiment", raw.call("fmi2SetupExperiment", c_int(0), c_double(0), c_double(0.0), c_int(0),
                                       c_double(0)))
    record("enterInit", raw.call("fmi2EnterInitializationMode"))
    record("enterInit in InitializationMode", raw.call("fmi2EnterInitializationMode"))
    record("doStep in InitializationMode", raw.step(0.0))
    record("setupExperiment in InitializationMode", raw.call("fmi2SetupExperiment", c_int(0), c_double(0),
                                                             c_double(0.0), c_int(0), c_double(0)))
    record("getReal in InitializationMode", raw.get("Real", [real.valueReference])[0])
    record("exitInit", raw.call("fmi2ExitInitializationMode"))
    record("exitInit in StepComplete", raw.call("fmi2ExitInitializationMode"))
    record("doStep", raw.step(0.0))
    record("doStep going back", raw.step(0.0))  # the slave's check; the instance stays StepComplete
    record("doStep after a refused one", raw.step(H))
    record("getReal in StepComplete", raw.get("Real", [real.valueReference])[0])
    record("cancelStep", raw.call("fmi2CancelStep"))
    record("terminate", raw.call("fmi2Terminate"))
    record("getReal in Terminated", raw.get("Real", [real.valueReference])[0])
    record("doStep in Terminated", raw.step(2 * H))
    record("terminate in Terminated", raw.call("fmi2Terminate"))
    record("setReal in Terminated", raw.set("Real", [real.valueReference], [0.0]))
    record("reset", raw.call("fmi2Reset"))
    record("doStep after reset", raw.step(0.0))
    record("getReal after reset", raw.get("Real", [real.valueReference])[0])
    statuses, rows = raw.run(5)
    record("run after reset", max(statuses))
    raw.free()
    fresh = Raw(fmu)
    fresh.instantiate()
    _, fresh_rows = fresh.run(5)
    fresh.free()
    return {"calls": out, "same after reset": rows == fresh_rows}


def case_pointers(fmu, other_fmu):
    """Components that are not live instances of this FMU: freed, garbage, NULL, another FMU's."""
    raw = Raw(fmu)
    other = Raw(other_fmu)
    other.instantiate()
    out = {}
    garbage = ctypes.create_string_buffer(b"\x5a" * 4096)
    freed = raw.instantiate()
    raw.free()
    candidates = {"freed": freed, "garbage": ctypes.addressof(garbage), "NULL": None, "another FMU's": other.c,
                  "small integer": 8}
    for label, c in candidates.items():
        statuses = [raw.call("fmi2DoStep", c_double(0), c_double(H), c_int(1), c=c),
                    raw.call("fmi2EnterInitializationMode", c=c),
                    raw.call("fmi2SetDebugLogging", c_int(1), c_size_t(0), None, c=c)]
        raw.free(c)  # freeing what is not ours does nothing
        out[label] = statuses
    other.init()
    out["the other FMU still works"] = other.step(0.0)
    other.free()
    return out


def case_arguments(fmu):
    """NULL and absurd arguments, unsupported functions, the status inquiries."""
    raw = Raw(fmu)
    raw.instantiate()
    raw.init()
    messages()
    real = vr_of(raw, type="Real")
    vr = (c_uint * 1)(real.valueReference)
    value = (c_double * 1)()
    out = {}

    def record(label, status):
        out[label] = {"status": status, "messages": messages()}

    record("getReal vr NULL", raw.call("fmi2GetReal", None, c_size_t(1), value))
    record("getReal value NULL", raw.call("fmi2GetReal", vr, c_size_t(1), None))
    record("setReal vr NULL", raw.call("fmi2SetReal", None, c_size_t(1), value))
    record("getReal nvr absurd", raw.call("fmi2GetReal", vr, c_size_t(1 << 40), value))
    record("getReal nvr 0", raw.call("fmi2GetReal", None, c_size_t(0), None))
    record("setDebugLogging categories NULL", raw.call("fmi2SetDebugLogging", c_int(1), c_size_t(2), None))
    record("setDebugLogging unknown category", raw.call("fmi2SetDebugLogging", c_int(1), c_size_t(1),
                                                        (c_char_p * 1)(b"logNothing")))
    record("getDirectionalDerivative", raw.call("fmi2GetDirectionalDerivative", vr, c_size_t(1), vr, c_size_t(1),
                                                value, value))
    record("setRealInputDerivatives", raw.call("fmi2SetRealInputDerivatives", vr, c_size_t(1),
                                               (c_int * 1)(1), value))
    record("getRealOutputDerivatives", raw.call("fmi2GetRealOutputDerivatives", vr, c_size_t(1),
                                                (c_int * 1)(1), value))
    status_value = c_int(-1)
    record("getStatus", raw.call("fmi2GetStatus", c_int(0), byref(status_value)))
    record("getStatus value NULL", raw.call("fmi2GetStatus", c_int(0), None))
    raw.step(0.0)
    raw.step(H)
    messages()
    t = c_double(-1)
    record("getRealStatus lastSuccessfulTime", raw.call("fmi2GetRealStatus", c_int(2), byref(t)))
    out["lastSuccessfulTime"] = t.value
    terminated = c_int(-1)
    record("getBooleanStatus terminated", raw.call("fmi2GetBooleanStatus", c_int(3), byref(terminated)))
    out["terminated"] = terminated.value
    record("getIntegerStatus", raw.call("fmi2GetIntegerStatus", c_int(0), byref(c_int())))
    record("getStringStatus", raw.call("fmi2GetStringStatus", c_int(0), byref(c_char_p())))
    record("getRealStatus kind 99", raw.call("fmi2GetRealStatus", c_int(99), byref(t)))
    record("doStep still works", raw.step(2 * H))
    raw.free()
    return out


def case_logging(fmu):
    """A refused input is fmi2Error whatever the categories (pythonfmu filtered errors out with
    ["logAll"]); the shim's filter decides only what reaches the logger."""
    raw = Raw(fmu)
    v = vr_of(raw, causality="input", type="Real")
    if v is None:
        return {"n/a": True}
    raw.instantiate()
    raw.init()
    messages()
    out = {}
    for label, on, cats in (("default", None, None), ("logAll", 1, [b"logAll"]),
                            ("logStatusError", 1, [b"logStatusError"]), ("logStatusWarning", 1, [b"logStatusWarning"]),
                            ("off", 0, []), ("off logStatusError", 0, [b"logStatusError"]),
                            ("all again", 1, [])):
        if on is not None:
            n = len(cats)
            set_status = raw.call("fmi2SetDebugLogging", c_int(on), c_size_t(n), (c_char_p * max(n, 1))(*cats))
        else:
            set_status = None
        messages()
        status = raw.set("Real", [v.valueReference], [math.nan])
        out[label] = {"setDebugLogging": set_status, "status": status, "messages": messages()}
    raw.free()
    return out


def case_fatal(fmu):
    """After fmi2Fatal from pythonfmu (its instance is destroyed) every call but fmi2FreeInstance is refused,
    and freeing does not touch pythonfmu's broken instance. Bytes that are not a state made pythonfmu 0.7.0
    fail with fmi2Fatal (a Python exception); once FMU states are checked before pythonfmu, the same call
    is a plain fmi2Error and the instance carries on."""
    raw = Raw(fmu)
    raw.instantiate()
    raw.init()
    messages()
    data = b"not a state"
    state = c_void_p()
    status = raw.call("fmi2DeSerializeFMUstate", (ctypes.c_char * len(data)).from_buffer_copy(data),
                      c_size_t(len(data)), byref(state))
    out = {"deserialize": status, "messages": messages(), "after": []}
    real = vr_of(raw, type="Real")
    for label, call in (("doStep", lambda: raw.step(0.0)), ("getReal", lambda: raw.get("Real", [real.valueReference])[0]),
                        ("reset", lambda: raw.call("fmi2Reset")), ("terminate", lambda: raw.call("fmi2Terminate"))):
        out["after"].append({"call": label, "status": call(), "messages": messages()})
    raw.free()
    out["freed"] = True
    return out


def case_directional(fmu):
    """fmi2GetDirectionalDerivative with hostile arguments (each refused with a message, nothing written,
    the instance alive), and good calls: several seeds at once equal the sum of the single ones."""
    raw = Raw(fmu)
    raw.instantiate()
    out = {}
    dd = raw.fn("fmi2GetDirectionalDerivative")
    U, D = POINTER(c_uint), POINTER(c_double)
    dd.argtypes = [c_void_p, U, c_size_t, U, c_size_t, D, D]
    outputs = [v for v in raw.vars if v.causality == "output" and v.type == "Real"]
    inputs = [v for v in raw.vars if v.causality == "input" and v.type == "Real"]
    parameter = next(v for v in raw.vars if v.causality == "parameter")
    unknown = (c_uint * len(outputs))(*[v.valueReference for v in outputs])
    known = (c_uint * len(inputs))(*[v.valueReference for v in inputs])
    seed = (c_double * len(inputs))(*[1.0 + 0.5 * i for i in range(len(inputs))])
    SENTINEL = 12345.0

    def result():
        return (c_double * max(1, len(outputs)))(*([SENTINEL] * max(1, len(outputs))))

    def record(label, *args, c=None):
        got = result()
        args = [got if a == "out" else a for a in args]
        status = dd(c_void_p(raw.c if c is None else c), *args)
        out[label] = {"status": status, "messages": messages(), "written": [v != SENTINEL for v in got]}
        return got

    record("before initialisation", unknown, c_size_t(1), known, c_size_t(1), seed, "out")
    raw.call("fmi2SetupExperiment", c_int(0), c_double(0), c_double(0.0), c_int(0), c_double(0))
    raw.call("fmi2EnterInitializationMode")
    record("in initialisation", unknown, c_size_t(len(outputs)), known, c_size_t(len(inputs)), seed, "out")
    raw.call("fmi2ExitInitializationMode")
    raw.step(0.0)
    messages()
    n_out, n_in = c_size_t(len(outputs)), c_size_t(len(inputs))
    record("vUnknown_ref NULL", None, n_out, known, n_in, seed, "out")
    record("vKnown_ref NULL", unknown, n_out, None, n_in, seed, "out")
    record("dvKnown NULL", unknown, n_out, known, n_in, None, "out")
    record("dvUnknown NULL", unknown, n_out, known, n_in, seed, None)
    record("nUnknown huge", unknown, c_size_t(1 << 62), known, n_in, seed, "out")
    record("nKnown huge", unknown, n_out, known, c_size_t((1 << 64) - 1), seed, "out")
    record("unknown vr", (c_uint * 1)(999999), c_size_t(1), known, n_in, seed, "out")
    record("hidden partial vr as unknown", (c_uint * 1)((1 << 30) + 5), c_size_t(1), known, n_in, seed, "out")
    record("input as unknown", (c_uint * 1)(inputs[0].valueReference), c_size_t(1), known, n_in, seed, "out")
    record("output as known", unknown, n_out, (c_uint * 1)(outputs[0].valueReference), c_size_t(1), seed, "out")
    record("parameter as known", unknown, n_out, (c_uint * 1)(parameter.valueReference), c_size_t(1), seed,
           "out")
    record("nUnknown 0, all NULL", None, c_size_t(0), None, c_size_t(0), None, None)
    status, hidden = raw.get("Real", [(1 << 30) + 5])  # the channel is not reachable through fmi2GetReal
    out["getReal of a hidden vr"] = {"status": status, "messages": messages()}
    # good calls: all seeds at once, and each input alone with a unit seed
    together = record("all seeds", unknown, n_out, known, n_in, seed, "out")
    out["together"] = list(together[:len(outputs)])
    columns = []
    for i, v in enumerate(inputs):
        column = record(f"column {v.name}", unknown, n_out, (c_uint * 1)(v.valueReference), c_size_t(1),
                        (c_double * 1)(1.0), "out")
        columns.append(list(column[:len(outputs)]))
    out["columns"] = columns
    out["seed"] = list(seed)
    out["outputs"], out["inputs"] = [v.name for v in outputs], [v.name for v in inputs]
    out["doStep still works"] = raw.step(H)
    raw.free()
    return out


if __name__ == "__main__":
    result = globals()[f"case_{sys.argv[1]}"](*sys.argv[2:])
    print("RESULT " + json.dumps(result), flush=True)
