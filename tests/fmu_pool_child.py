"""What tests/test_fmu_pool.py runs in a child process: one case on one FMU binary (loaded once), printing
one JSON object.

    python fmu_pool_child.py CASE FMU
"""

from __future__ import annotations

import ctypes
import gc
import json
import sys
import threading
from ctypes import c_double, c_size_t, c_uint

from fmu_state_child import MESSAGES, NAMES, Binary


def classes_named(model):
    """pythonfmu makes a new class of the model at every inner fmi2Instantiate (and never frees it)."""
    gc.collect()
    return sum(1 for o in gc.get_objects() if isinstance(o, type) and o.__name__ == model)


def reals(inst, vrs):
    values = (c_double * len(vrs))()
    st = inst.call("fmi2GetReal", (c_uint * len(vrs))(*vrs), c_size_t(len(vrs)), values)
    return st, list(values)


def life(binary, name, changes=None, steps=20):
    """instantiate, (set changes), init, steps, terminate, free: the parameters after init and the outputs."""
    inst = binary.instantiate(name)
    accepted = {}
    for vr, value in (changes or {}).items():
        if inst.call("fmi2SetReal", (c_uint * 1)(vr), c_size_t(1), (c_double * 1)(value)) == 0:
            accepted[vr] = value
    init = inst.init()
    if init != [0, 0, 0] and changes:  # the model refuses this combination: the life ends here, changed
        return {"parameters": reals(inst, binary.parameters)[1], "rows": [], "accepted": accepted, "init": init}
    assert init == [0, 0, 0], MESSAGES
    st, params = reals(inst, binary.parameters)
    rows = inst.run(0.0, steps)
    inst.call("fmi2Terminate")
    inst.free()
    return {"parameters": params, "rows": rows, "accepted": accepted}


def case_reuse(binary):
    """A fresh instance, a life with other parameters, then a reused instance: the same as the fresh one."""
    model = binary.md.coSimulation.modelIdentifier
    fresh = life(binary, b"fresh")
    classes = classes_named(model)
    changes = {vr: (start * 0.97 if start else 0.01) for vr, start in zip(binary.parameters, fresh["parameters"])}
    changed = life(binary, b"changed", changes)
    reused = life(binary, b"reused")
    # a message of the reused instance carries its own name, not its slot's first one
    inst = binary.instantiate(b"named")
    inst.call("fmi2SetupExperiment", ctypes.c_int(0), c_double(0), c_double(-1.0), ctypes.c_int(0), c_double(0))
    names = sorted(set(NAMES))
    inst.free()
    print(json.dumps({
        "same_parameters": fresh["parameters"] == reused["parameters"],
        "same_rows": fresh["rows"] == reused["rows"],
        "parameters": len(binary.parameters),
        "accepted_changes": len(changed["accepted"]),
        "changed_differs": changed["parameters"] != fresh["parameters"],
        "new_classes": classes_named(model) - classes,
        "log_names": names,
    }))


def case_threads(binary):
    """Two threads, each 40 lives of the same FMU at once: every life gives the same outputs."""
    results, errors = [], []

    def worker(k):
        try:
            for n in range(40):
                results.append(life(binary, f"t{k}-{n}".encode(), steps=10)["rows"])
        except BaseException as err:  # reported, not swallowed: the parent asserts there is none
            errors.append(repr(err))

    threads = [threading.Thread(target=worker, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    print(json.dumps({"lives": len(results), "distinct": len({json.dumps(r) for r in results}), "errors": errors}))


def case_memory(binary):
    """RSS growth over 1000 lives after a warm-up of 100."""
    def rss_kib():
        with open("/proc/self/status") as f:
            return next(int(line.split()[1]) for line in f if line.startswith("VmRSS"))
    for _ in range(100):
        life(binary, b"warm", steps=3)
    gc.collect()
    before = rss_kib()
    for _ in range(1000):
        life(binary, b"cycle", steps=3)
    gc.collect()
    print(json.dumps({"growth_kib": rss_kib() - before}))


if __name__ == "__main__":
    globals()["case_" + sys.argv[1]](Binary(sys.argv[2]))
