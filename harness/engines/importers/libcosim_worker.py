"""Child process of ``importers.libcosim``: run one job in libcosim and write its samples.

    python -m abs_cosim.engines.importers.libcosim_worker JOB.json

The job (written by the parent) gives the source -- an SSP, or components, parameters and
connections for libcosim's API -- the step, the stop time, an optional stop condition and the
signals to record. The samples go to the job's ``out`` (.npz) after every chunk of steps, so a
run that fails half-way keeps what it computed; the reason goes to ``out``'s ``error``, and the
wall times of setting up and of stepping to ``timing``.
"""

from __future__ import annotations

import ctypes
import json
import sys
import time
from ctypes import POINTER, c_double, c_int, c_int64, c_size_t, c_uint32

import numpy as np

NS = 1_000_000_000  # libcosim counts time in integer nanoseconds


def ns(t: float) -> int:
    return int(round(t * NS))


def _last_error() -> str:
    from libcosimpy._internal import get_last_error_message

    return get_last_error_message() or "unknown libcosim error"


def _real_samples(observer, slave: int, ref: int, n: int, from_step: int = 0):
    """Up to n samples of one real variable from step ``from_step`` on, through the C API
    (libcosimpy's wrapper drops the last one and returns nanoseconds)."""
    from libcosimpy._internal import libcosimc

    f = libcosimc().cosim_observer_slave_get_real_samples
    f.restype = c_int64
    f.argtypes = [ctypes.c_void_p, c_int, c_uint32, c_int64, c_size_t, POINTER(c_double), POINTER(c_int64),
                  POINTER(c_int64)]
    values, steps, times = (c_double * n)(), (c_int64 * n)(), (c_int64 * n)()
    got = f(ctypes.cast(observer.ptr(), ctypes.c_void_p), slave, ref, from_step, n, values, steps, times)
    if got < 0:
        raise RuntimeError(_last_error())
    return np.array(times[:got], dtype=float) / NS, np.array(values[:got])


def _build(job):
    """The execution and {signal: (slave index, value reference)}."""
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimSlave import CosimLocalSlave

    slaves = []
    if job["mode"] == "ssp":
        execution = CosimExecution.from_ssp_file(job["ssp"], step_size=ns(job["step"]))
    else:
        execution = CosimExecution.from_step_size(ns(job["step"]))
        for name, fmu in job["components"].items():
            slave = CosimLocalSlave(fmu_path=fmu, instance_name=name)
            if not slave.ptr():  # adding a NULL slave would crash libcosim
                raise RuntimeError(f"libcosim cannot load {fmu}: {_last_error()}")
            if execution.add_local_slave(slave) < 0:
                raise RuntimeError(f"libcosim cannot add {name}: {_last_error()}")
            slaves.append(slave)  # libcosimpy needs the object alive
    index = {info.name.decode(): info.index for info in execution.slave_infos()}
    variables = {name: {v.name.decode(): (v.reference, CosimVariableType(v.type))
                        for v in execution.slave_variables(i)} for name, i in index.items()}

    def var(signal):
        comp, name = signal.split(".", 1)
        return index[comp], *variables[comp][name]

    if job["mode"] == "api":
        connect = {CosimVariableType.REAL: execution.connect_real_variables,
                   CosimVariableType.BOOLEAN: execution.connect_boolean_variables,
                   CosimVariableType.STRING: execution.connect_string_variables,
                   # libcosimpy 0.0.6's connect_integer_variables calls a misspelt private name
                   CosimVariableType.INTEGER: lambda *a: execution._CosimExecution__connect_int_variables(
                       execution._CosimExecution__ptr, *a)}
        for src, dst in job["connections"]:
            (si, sr, st), (di, dr, _) = var(src), var(dst)
            if connect[st](si, sr, di, dr) != 0:
                raise RuntimeError(f"libcosim cannot connect {src} -> {dst}: {_last_error()}")
        setters = {CosimVariableType.REAL: (execution.real_initial_value, float),
                   CosimVariableType.INTEGER: (execution.integer_initial_value, int),
                   CosimVariableType.BOOLEAN: (execution.boolean_initial_value, bool),
                   CosimVariableType.STRING: (execution.string_initial_value, str)}
        for signal, value in job["parameters"].items():
            i, ref, kind = var(signal)
            setter, cast = setters[kind]
            if not setter(i, ref, cast(value)):
                raise RuntimeError(f"libcosim refused {signal} = {value!r}: {_last_error()}")
    return execution, var, slaves


def run(job: dict) -> None:
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    started = time.perf_counter()
    execution, var, _slaves = _build(job)
    n_max = int(round((job["stop_time"] - job.get("start_time", 0.0)) / job["step"])) + 2
    series = CosimObserver.create_time_series(buffer_size=n_max)
    execution.add_observer(series)
    refs = {s: var(s)[:2] for s in job["signals"]}
    for s, (i, ref) in refs.items():
        if not series.start_time_series(i, ref, var(s)[2]):
            raise RuntimeError(f"libcosim cannot record {s}: {_last_error()}")
    stop = job.get("stop_when")  # [signal, op, value]
    ops = {"<=": np.less_equal, "<": np.less, ">=": np.greater_equal, ">": np.greater}
    chunk, done, error = max(1, int(round(0.05 / job["step"]))), 0, None
    n_steps = n_max - 2
    stepping = time.perf_counter()
    while done < n_steps:
        k = min(chunk, n_steps - done)
        if not execution.step(k):
            error = _last_error()
            break
        done += k
        if stop:
            _, v = _real_samples(series, *refs[stop[0]], 1, from_step=done)
            if v.size and ops[stop[1]](v[-1], stop[2]):
                break
    finished = time.perf_counter()
    data = {}
    for s, (i, ref) in refs.items():
        t, v = _real_samples(series, i, ref, n_max)
        data["time"], data[s] = t, v
    # wall times inside this process: loading and setting up, then stepping (benchmarks)
    np.savez(job["out"], **data, error=np.array(error or ""),
             timing=np.array([stepping - started, finished - stepping]))


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    job = json.loads(open(argv[0]).read())
    try:
        run(job)
    except Exception as err:  # reported to the parent, which raises it with context
        np.savez(job["out"], error=np.array(f"{type(err).__name__}: {err}"))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
