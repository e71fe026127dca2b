"""A Python host with nothing but the standard library: an FMU's binary run through ctypes (issue 12, item 6).

    python stdlib_host.py FOLDER STEPS STEP_SIZE [NAME=VALUE ...]  > outputs (JSON)

FOLDER is an unpacked FMU. A Python host runs an FMU in its own interpreter: this script, started by the
Python of a virtual environment without numpy (or without anything installed), shows what an FMU needs of
that interpreter. It instantiates the FMU once, sets the named real inputs or parameters, runs
initialisation and STEPS steps of STEP_SIZE seconds, and prints one JSON document: the output names, the
real outputs after every step, every status, and every logged message. It imports nothing outside the
standard library (a test checks this file's imports), so it also runs in Debian's bare python3.
"""

from __future__ import annotations

import ctypes
import json
import sys
import xml.etree.ElementTree as ET
from ctypes import CFUNCTYPE, POINTER, Structure, byref, c_char_p, c_double, c_int, c_size_t, c_uint, c_void_p
from pathlib import Path

LOGGED: list[dict] = []


def _logger(env, name, status, category, message, arg):
    # the shim and pythonfmu call logger(..., "%s", text) or with the text as the format: on x86-64 the
    # first variadic argument arrives like a sixth fixed one
    raw = (ctypes.string_at(arg) if arg else b"") if message == b"%s" else (message or b"")
    LOGGED.append({"status": status, "category": (category or b"").decode("utf-8", "replace"),
                   "message": raw.decode("utf-8", "replace")})


LOGGER = CFUNCTYPE(None, c_void_p, c_char_p, c_int, c_char_p, c_char_p, c_void_p)(_logger)
_libc = ctypes.CDLL(None)
_libc.calloc.restype, _libc.calloc.argtypes = c_void_p, [c_size_t, c_size_t]
_libc.free.restype, _libc.free.argtypes = None, [c_void_p]
ALLOCATE = CFUNCTYPE(c_void_p, c_size_t, c_size_t)(lambda n, size: _libc.calloc(n, size))
FREE = CFUNCTYPE(None, c_void_p)(lambda p: _libc.free(p))


class Callbacks(Structure):
    _fields_ = [("logger", c_void_p), ("allocateMemory", c_void_p), ("freeMemory", c_void_p),
                ("stepFinished", c_void_p), ("componentEnvironment", c_void_p)]


def run(folder: Path, steps: int, h: float, values: dict[str, float]) -> dict:
    md = ET.parse(folder / "modelDescription.xml").getroot()
    model = md.find("CoSimulation").get("modelIdentifier")
    variables = {v.get("name"): v for v in md.iter("ScalarVariable")}
    outputs = [n for n, v in variables.items() if v.get("causality") == "output" and v.find("Real") is not None]
    dll = ctypes.CDLL(str(folder / "binaries" / "linux64" / f"{model}.so"))

    def f(name, restype, *argtypes):
        fn = getattr(dll, name)
        fn.restype, fn.argtypes = restype, list(argtypes)
        return fn

    callbacks = Callbacks(ctypes.cast(LOGGER, c_void_p), ctypes.cast(ALLOCATE, c_void_p),
                          ctypes.cast(FREE, c_void_p), None, None)
    instantiate = f("fmi2Instantiate", c_void_p, c_char_p, c_int, c_char_p, c_char_p, POINTER(Callbacks),
                    c_int, c_int)
    c = instantiate(b"stdlib_host", 1, md.get("guid").encode(), (folder / "resources").as_uri().encode(),
                    byref(callbacks), 0, 0)
    result = {"instantiated": bool(c), "outputs": outputs, "rows": [], "statuses": {}, "log": LOGGED}
    if not c:
        return result
    set_real = f("fmi2SetReal", c_int, c_void_p, POINTER(c_uint), c_size_t, POINTER(c_double))
    get_real = f("fmi2GetReal", c_int, c_void_p, POINTER(c_uint), c_size_t, POINTER(c_double))
    statuses = result["statuses"]

    def status(name, code):
        statuses[name] = max(statuses.get(name, 0), code)

    for name, value in values.items():
        vr = (c_uint * 1)(int(variables[name].get("valueReference")))
        status("fmi2SetReal", set_real(c, vr, 1, (c_double * 1)(value)))
    status("fmi2SetupExperiment", f("fmi2SetupExperiment", c_int, c_void_p, c_int, c_double, c_double, c_int,
                                    c_double)(c, 0, 0.0, 0.0, 0, 0.0))
    status("fmi2EnterInitializationMode", f("fmi2EnterInitializationMode", c_int, c_void_p)(c))
    status("fmi2ExitInitializationMode", f("fmi2ExitInitializationMode", c_int, c_void_p)(c))
    vrs = (c_uint * len(outputs))(*(int(variables[n].get("valueReference")) for n in outputs))
    out = (c_double * len(outputs))()
    do_step = f("fmi2DoStep", c_int, c_void_p, c_double, c_double, c_int)
    for k in range(steps):
        status("fmi2DoStep", do_step(c, k * h, h, 1))
        status("fmi2GetReal", get_real(c, vrs, len(outputs), out))
        result["rows"].append(list(out))
    status("fmi2Terminate", f("fmi2Terminate", c_int, c_void_p)(c))
    f("fmi2FreeInstance", None, c_void_p)(c)
    result["modules"] = sorted(m.split(".")[0] for m in sys.modules)
    return result


def main(argv: list[str]) -> int:
    if len(argv) < 3:
        print("usage: stdlib_host.py FOLDER STEPS STEP_SIZE [NAME=VALUE ...]", file=sys.stderr)
        return 2
    values = {k: float(v) for k, v in (a.split("=", 1) for a in argv[3:])}
    print(json.dumps(run(Path(argv[0]), int(argv[1]), float(argv[2]), values)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
