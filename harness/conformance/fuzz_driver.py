"""The fuzz suite's FMPy driver: runs a call script (``fuzz_calls``) on stdin against an FMU's binary.

    python -m abs_cosim.conformance.fuzz_driver < script

FMPy's ``FMU2Slave`` loads the binary (as FMPy does for every importer); the calls are then raw
ctypes calls with exactly the script's arguments, so every status is seen as the FMU returned it and
nothing of FMPy's own checking stands between the script and the FMU. One ``R`` line per call is
written and flushed as the call returns, so the parent knows which call a crash or hang was in.
This module is the child process: a crash here is what the suite is looking for.
"""

from __future__ import annotations

import ctypes
import sys
from ctypes import POINTER, byref, c_char, c_char_p, c_double, c_int, c_size_t, c_uint, c_void_p

from fmpy.fmi2 import (FMU2Slave, calloc, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, free)


def _say(line: str) -> None:
    sys.stdout.write(line + "\n")
    sys.stdout.flush()


def _logger(env, name, status, category, message, arg):
    # The shim calls logger(..., "%s", text): on x86-64 the first variadic argument arrives like a sixth
    # fixed one. Any other format is shown as it is (reading varargs of unknown types would be unsafe).
    raw = (ctypes.string_at(arg) if arg else b"") if message == b"%s" else message
    shown = raw.decode("utf-8", "replace") if raw else ""
    _say(f"L {status} " + shown.replace("\r", " ").replace("\n", " | "))


_LOGGER6 = ctypes.CFUNCTYPE(None, c_void_p, c_char_p, c_int, c_char_p, c_char_p, c_void_p)(_logger)
CALLBACKS = fmi2CallbackFunctions()
CALLBACKS.logger = ctypes.cast(_LOGGER6, fmi2CallbackLoggerTYPE)
CALLBACKS.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
CALLBACKS.freeMemory = fmi2CallbackFreeMemoryTYPE(free)

DEFAULT = object()
_CTYPE = {"Real": c_double, "Integer": c_int, "Boolean": c_int, "String": c_char_p}


def _bytes(token: str) -> bytes | None:
    return None if token == "NULL" else bytes.fromhex(token[2:])


class Library:
    """One FMU's binary; ``f(name, restype, argtypes)`` is a raw function."""

    def __init__(self, folder: str, model: str, guid: str):
        self.folder, self.model, self.guid = folder, model, guid
        self.dll = FMU2Slave(guid=guid, unzipDirectory=folder, modelIdentifier=model, instanceName="fuzz").dll

    def f(self, name, restype, argtypes):
        fn = getattr(self.dll, name)
        fn.restype, fn.argtypes = restype, argtypes
        return fn

    def instantiate(self, name=b"fuzz", guid=DEFAULT, uri=DEFAULT, kind=1):
        """``DEFAULT``: this FMU's GUID and the plain resource URI; None is a NULL pointer."""
        fn = self.f("fmi2Instantiate", c_void_p,
                    [c_char_p, c_int, c_char_p, c_char_p, POINTER(fmi2CallbackFunctions), c_int, c_int])
        uri = ("file://" + self.folder + "/resources").encode() if uri is DEFAULT else uri
        return fn(name, kind, self.guid.encode() if guid is DEFAULT else guid, uri, byref(CALLBACKS), 0, 0)


class Driver:
    def __init__(self, lib: Library, other: Library | None):
        self.lib, self.other = lib, other
        self.c = None
        self.slots: dict[str, c_void_p] = {}
        self.buffer = b""
        self.other_c = None

    def call(self, name, restype=c_int, argtypes=(), *args):
        return self.lib.f(name, restype, [c_void_p, *argtypes])(self.c, *args)

    def run(self, tokens: list[str]) -> tuple[int, list[str]]:
        n, a = tokens[0], tokens[1:]
        if n == "instantiate":
            name, guid, uri = (DEFAULT if t == "-" else _bytes(t) for t in a[:3])
            self.c = self.lib.instantiate(b"fuzz" if name is DEFAULT else name, guid, uri, int(a[3]))
            self.slots, self.buffer = {}, b""
            return (0 if self.c else -1), []
        if n in ("otherState", "otherBytes"):
            return self._other(n, a)
        if not self.c:
            return None, []
        if n == "free":
            self.call("fmi2FreeInstance", None)
            self.c, self.slots, self.buffer = None, {}, b""
            return 0, []
        if n == "setupExperiment":
            return self.call("fmi2SetupExperiment", c_int, [c_int, c_double, c_double, c_int, c_double],
                             int(a[0]), float(a[1]), float(a[2]), int(a[3]), float(a[4])), []
        simple = {"enterInit": "fmi2EnterInitializationMode", "exitInit": "fmi2ExitInitializationMode",
                  "terminate": "fmi2Terminate", "reset": "fmi2Reset"}
        if n in simple:
            return self.call(simple[n]), []
        if n == "doStep":
            return self.call("fmi2DoStep", c_int, [c_double, c_double, c_int], float(a[0]), float(a[1]), 1), []
        if n == "setDebugLogging":
            cats = [_bytes(t) for t in a[1:]]
            arr = (c_char_p * len(cats))(*cats) if cats else None
            return self.call("fmi2SetDebugLogging", c_int, [c_int, c_size_t, c_void_p], int(a[0]), len(cats),
                             ctypes.cast(arr, c_void_p) if arr is not None else None), []
        if n[:3] in ("get", "set") and n[3:] in _CTYPE:
            return self._values(n[:3], n[3:], a)
        if n in ("getState", "setState", "freeState", "serialize", "deserialize"):
            return self._state(n, a)
        raise ValueError(f"unknown call {n!r}")

    def _values(self, op, kind, a):
        ct = _CTYPE[kind]
        vrs = a if op == "get" else a[0::2]
        nvr = len(vrs)
        vr = (c_uint * nvr)(*[int(x) & 0xFFFFFFFF for x in vrs]) if nvr else None
        fn = f"fmi2{op.title()}{kind}"
        if op == "get":
            out = (ct * nvr)() if nvr else None
            st = self.call(fn, c_int, [c_void_p, c_size_t, c_void_p], vr, nvr, out)
            if kind == "Real":
                shown = [repr(x) for x in out] if nvr else []
            elif kind == "String":
                shown = ["NULL" if x is None else "x:" + x.hex() for x in out] if nvr else []
            else:
                shown = [str(x) for x in out] if nvr else []
            return st, shown
        values = a[1::2]
        if kind == "Real":
            conv = [float(v) for v in values]
        elif kind == "String":
            conv = [_bytes(v) for v in values]
        else:
            conv = [int(v) for v in values]
        arr = (ct * nvr)(*conv) if nvr else None
        return self.call(fn, c_int, [c_void_p, c_size_t, c_void_p], vr, nvr, arr), []

    def _state(self, n, a):
        slot = self.slots.setdefault(a[0], c_void_p())
        if n == "getState":
            return self.call("fmi2GetFMUstate", c_int, [POINTER(c_void_p)], byref(slot)), []
        if n == "setState":
            return self.call("fmi2SetFMUstate", c_int, [c_void_p], slot), []
        if n == "freeState":
            return self.call("fmi2FreeFMUstate", c_int, [POINTER(c_void_p)], byref(slot)), []
        if n == "serialize":
            return self._serialize(self.lib, self.c, slot)
        data = {"buffer": self.buffer, "truncated": self.buffer[:-1]}.get(a[1])
        data = _bytes(a[1]) if data is None else data
        buf = (c_char * max(len(data), 1)).from_buffer_copy(data or b"\0")
        return self.call("fmi2DeSerializeFMUstate", c_int, [c_void_p, c_size_t, POINTER(c_void_p)],
                         buf, len(data), byref(slot)), []

    def _serialize(self, lib, c, slot):
        size = c_size_t()
        st = lib.f("fmi2SerializedFMUstateSize", c_int, [c_void_p, c_void_p, POINTER(c_size_t)])(c, slot, byref(size))
        if st > 1:
            return st, []
        if size.value > 1 << 30:
            return 3, [str(size.value)]
        buf = (c_char * max(size.value, 1))()
        st = lib.f("fmi2SerializeFMUstate", c_int, [c_void_p, c_void_p, c_void_p, c_size_t])(c, slot, buf, size.value)
        if st <= 1:
            self.buffer = bytes(buf)[:size.value]
        return st, [str(size.value)]

    def _other(self, n, a):
        """A state (or its bytes) of an initialized instance of the other FMU."""
        if self.other is None:
            return None, []
        if self.other_c is None:
            self.other_c = self.other.instantiate()
            for fn, types, args in (("fmi2SetupExperiment", [c_int, c_double, c_double, c_int, c_double],
                                     (0, 0.0, 0.0, 0, 0.0)),
                                    ("fmi2EnterInitializationMode", [], ()), ("fmi2ExitInitializationMode", [], ())):
                self.other.f(fn, c_int, [c_void_p, *types])(self.other_c, *args)
        state = c_void_p()
        st = self.other.f("fmi2GetFMUstate", c_int, [c_void_p, POINTER(c_void_p)])(self.other_c, byref(state))
        if n == "otherState":
            self.slots[a[0]] = state
            return st, []
        return self._serialize(self.other, self.other_c, state)


def main() -> int:
    lib = other = driver = None
    index = 0
    for line in sys.stdin:
        tokens = line.split()
        if not tokens:
            continue
        if tokens[0] in ("fmu", "other"):
            made = Library(bytes.fromhex(tokens[1][2:]).decode(), tokens[2], tokens[3])
            lib, other = (made, other) if tokens[0] == "fmu" else (lib, made)
            continue
        if driver is None:
            driver = Driver(lib, other)
        status, values = driver.run(tokens)
        _say(f"R {index} {'skip' if status is None else status} {' '.join(values)}".rstrip())
        index += 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
