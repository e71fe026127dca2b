"""Run a system in libcosim (Open Simulation Platform), from our SSP or through its API.

libcosim's fixed-step algorithm is a Jacobi scheme: every FMU steps from the values passed
after the previous step, and outputs are read right after ``doStep``. A direct-feedthrough
output therefore reaches the next FMU one step late, where our master passes it on at the
same communication point; the stopping distances differ by that (docs/importers.md).

The run happens in a child process (``libcosim_worker``): libcosim 0.11 aborts the whole
process when an FMU reports an error during initialisation, and its FMUs share the host's
Python modules. The child writes its samples as it goes; a failed run keeps them.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from ...system.results import Result
from ...system.assembly import System
from .common import make_result, signals_for


class ImporterError(RuntimeError):
    """An importer failed; ``result`` holds what it computed before (or None)."""

    def __init__(self, message: str, result: Result | None = None):
        super().__init__(message)
        self.result = result


def available() -> bool:
    try:
        import libcosimpy  # noqa: F401
    except ImportError:
        return False
    return True


def run_job(job: dict, timeout: float = 900.0) -> tuple[dict, str | None]:
    """Run one worker job (see libcosim_worker) in a child process: (samples, error or None)."""
    if not available():
        raise ImporterError("libcosim is not installed: pip install libcosimpy")
    with tempfile.TemporaryDirectory(prefix="abs_cosim_libcosim_") as tmp:
        tmp = Path(tmp)
        job = dict(job, out=str(tmp / "samples.npz"))
        (tmp / "job.json").write_text(json.dumps(job))
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        try:
            done = subprocess.run([sys.executable, "-m", "abs_cosim.engines.importers.libcosim_worker", str(tmp / "job.json")],
                                  capture_output=True, text=True, timeout=timeout, cwd=tmp, env=env)
        except subprocess.TimeoutExpired:
            raise ImporterError(f"libcosim did not finish within {timeout:.0f} s") from None
        log = (done.stdout + done.stderr).strip().splitlines()
        samples = tmp / "samples.npz"
        data = dict(np.load(samples)) if samples.is_file() else {}
    error = str(data.pop("error", "")) or None
    if done.returncode < 0:
        error = f"libcosim aborted the process (signal {-done.returncode})" + (f": {log[-1]}" if log else "")
    elif done.returncode != 0 and not error:
        error = f"libcosim exited with status {done.returncode}" + (f": {log[-1]}" if log else "")
    return data, error


def run_libcosim(system: System, mode: str = "ssp", stop_time: float | None = None,
                 timeout: float = 900.0, ssp: Path | None = None) -> Result:
    """Simulate ``system`` in libcosim at the scenario's step; ``mode`` "ssp" (load ``ssp``, or
    the system exported as one) or "api" (libcosim's calls made one by one)."""
    from ..ssp_export import export_ssp

    if mode not in ("ssp", "api"):
        raise ValueError(f"mode = {mode!r}: allowed ssp, api")
    sc = system.scenario
    if mode == "api" and any(c.step_multiple != 1 for c in system.components.values()):
        raise ImporterError("libcosim's API mode runs every component at the base step; use mode='ssp' "
                            "(step size hints) for a multirate system")
    job = {"mode": mode, "step": sc.step, "start_time": sc.start_time,
           "stop_time": stop_time if stop_time is not None else sc.stop_time, "signals": signals_for(system)}
    if sc.stop_when is not None:
        job["stop_when"] = [f"{sc.stop_when.component}.{sc.stop_when.variable}", sc.stop_when.op,
                            sc.stop_when.value]
    with tempfile.TemporaryDirectory(prefix="abs_cosim_libcosim_ssp_") as tmp:
        if mode == "ssp":
            job["ssp"] = str(Path(ssp).resolve() if ssp else export_ssp(system, Path(tmp) / f"{sc.name}.ssp"))
        else:
            job["components"] = {name: str(c.fmu.path) for name, c in system.components.items()}
            job["parameters"] = {f"{name}.{k}": v for name, c in system.components.items()
                                 for k, v in c.parameters.items()}
            job["connections"] = [[f"{c.src}.{c.output}", f"{c.dst}.{c.input}"] for c in system.connections]
        data, error = run_job(job, timeout)
    result = None
    timing = data.pop("timing", None)
    if "time" in data:
        time = data.pop("time")
        info = {"importer": "libcosim", "mode": mode}
        if timing is not None:
            info.update(setup_s=float(timing[0]), stepping_s=float(timing[1]))
        result = make_result(system, f"libcosim-{mode}", time, data, sc.step, info=info,
                             error={"message": error} if error else None)
    if error:
        raise ImporterError(f"{sc.name} in libcosim: {error}", result)
    return result
