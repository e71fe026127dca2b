"""Run an FMU in a C importer with no Python in its process, and compare it with FMPy.

``fmi2_host.c`` (beside this file) is a minimal FMI 2.0 importer: it dlopens the FMU's
binary with RTLD_LOCAL like C tools do and runs instances side by side. This module
compiles it with gcc (once per source version), runs an :class:`~.exercise.Exercise`
through it under a given PATH, runs the same exercise through FMPy, and compares.

What it proves about an FMU: it loads and simulates in a host that runs no Python (so the
FMU brings its own, see the shim), with two instances in one process, whatever PATH is,
and it computes exactly what it computes under FMPy.
"""

from __future__ import annotations

import functools
import hashlib
import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import extract

from ..fmi.fmu import Fmu
from ..build.exercise import Exercise, exercise_for

HOST_SOURCE = Path(__file__).with_name("fmi2_host.c")
#: The PATH of a bare system: no virtual environment, no pyenv shims.
SYSTEM_PATH = "/usr/bin:/bin"


class HostError(RuntimeError):
    """The C host could not be built or the FMU failed in it; the message says how."""


@dataclass
class HostRun:
    """What the C host printed: per instance an (n_steps, n_outputs) array, and the process's Python."""

    outputs: dict[int, np.ndarray]
    python_before: str
    python_after: str
    mapped: list[str] = field(default_factory=list)
    stderr: str = ""


@functools.lru_cache(maxsize=None)
def host_executable() -> Path:
    """Compile fmi2_host.c (cached by its content) and return the executable."""
    return c_executable(HOST_SOURCE)


@functools.lru_cache(maxsize=None)
def c_executable(source_file: Path) -> Path:
    """Compile a C host beside this file (cached by its content) and return the executable."""
    import fmpy

    source = source_file.read_bytes()
    cache = Path(tempfile.gettempdir()) / f"abs-cosim-{os.getuid()}"
    exe = cache / f"{source_file.stem}-{hashlib.sha256(source).hexdigest()[:12]}"
    if exe.is_file():
        return exe
    cc = os.environ.get("CC") or shutil.which("gcc") or shutil.which("cc")
    if not cc:
        raise HostError("no C compiler (gcc) found to build the C test host")
    cache.mkdir(parents=True, exist_ok=True)
    partial = exe.with_suffix(f".{os.getpid()}.part")
    cmd = [cc, "-O1", "-std=c11", "-Wall", "-Wextra", f"-I{Path(fmpy.__file__).parent / 'c-code'}",
           str(source_file), "-o", str(partial), "-ldl"]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        raise HostError(f"compiling the C host failed:\n{done.stderr.strip()}")
    partial.replace(exe)
    return exe


def host_script(fmu_dir: Path, exercise: Exercise, instances: list[dict]) -> str:
    """The C host's script: ``instances`` is one {"starts": {vr: (type, value)}, "scale": s} per instance.

    Instance i's inputs are the exercise's ramps with their slopes multiplied by its ``scale``,
    so that side-by-side instances compute different things.
    """
    lines = [f"fmu {fmu_dir} {exercise.model} {exercise.guid}", f"instances {len(instances)}"]
    for i, inst in enumerate(instances):
        for vr, (kind, value) in inst.get("starts", {}).items():
            lines.append(f"start {i} {kind} {vr} {value}")
        for r in exercise.inputs:
            a = r.start - r.slope * inst.get("scale", 1.0) * exercise.start_time
            lines.append(f"input {i} {r.vr} {a!r} {r.slope * inst.get('scale', 1.0)!r}")
    lines += [f"output {vr}" for _, vr in exercise.outputs]
    lines.append(f"run {exercise.step!r} {exercise.n_steps}")
    return "\n".join(lines) + "\n"


#: environment variables that choose numpy's and OpenBLAS's CPU paths: the host takes ours, so that its numbers
#: are comparable with FMPy's in this process
NUMERICS_SETTINGS = ("NPY_DISABLE_CPU_FEATURES", "OPENBLAS_CORETYPE")


def run_c_host(fmu: Path, exercise: Exercise, instances: list[dict], path_env: str | None = None,
               timeout: float = 300.0, extra_env: dict[str, str] | None = None) -> HostRun:
    """Run ``exercise`` in the C host; ``path_env`` is its PATH (default: ours), nothing else is inherited.

    The host gets a minimal environment (PATH, HOME, LANG, and ``extra_env``, e.g. ABS_FMU_LIBPYTHON): no
    PYTHONPATH, no VIRTUAL_ENV, no LD_LIBRARY_PATH, as a C program started from a desktop or another tool
    would. The numerics settings pass through (``NUMERICS_SETTINGS``: which CPU paths numpy's loops and its
    BLAS take, tests/numpy_cpu.py); without them an FMU in the host and the same FMU in FMPy differ in the
    last bit on an AVX-512 machine, which is not a portability fault.
    """
    if exercise.start_time != 0.0:
        raise HostError("the C host runs from t = 0 only")
    exe = host_executable()
    env = {"PATH": path_env if path_env is not None else os.environ.get("PATH", SYSTEM_PATH),
           "HOME": os.environ.get("HOME", "/"), "LANG": "C.UTF-8", **(extra_env or {})}
    for name in NUMERICS_SETTINGS:
        if name in os.environ:
            env.setdefault(name, os.environ[name])
    with tempfile.TemporaryDirectory(prefix=f"abs_cosim_chost_{exercise.model}_") as tmp:
        extract(str(fmu), tmp)
        script = host_script(Path(tmp), exercise, instances)
        try:
            done = subprocess.run([str(exe)], input=script, capture_output=True, text=True, env=env,
                                  timeout=timeout)
        except subprocess.TimeoutExpired:
            raise HostError(f"the C host did not finish {exercise.model} within {timeout:.0f} s") from None
    if done.returncode != 0:
        last = done.stderr.strip().splitlines()[-3:] or [f"exit status {done.returncode}"]
        raise HostError(f"{exercise.model} failed in the C host: " + " | ".join(last))
    rows: dict[int, list[list[float]]] = {i: [] for i in range(len(instances))}
    before = after = ""
    mapped = []
    for line in done.stdout.splitlines():
        if line.startswith("# python before loading the FMU: "):
            before = line.split(": ", 1)[1]
        elif line.startswith("# python after initialization: "):
            after = line.split(": ", 1)[1]
        elif line.startswith("# mapped: "):
            mapped.append(line.split(": ", 1)[1])
        elif line and not line.startswith("#"):
            fields = line.split(",")
            rows[int(fields[0])].append([float(x) for x in fields[2:]])
    outputs = {i: np.array(r, dtype=float).reshape(len(r), len(exercise.outputs)) for i, r in rows.items()}
    return HostRun(outputs, before, after, mapped, done.stderr)


def run_fmpy(fmu: Path, exercise: Exercise, instances: list[dict]) -> dict[int, np.ndarray]:
    """The C host's sequence of calls, made through FMPy in this process."""
    setters = {"r": float, "i": int, "b": lambda v: bool(int(v)), "s": str}
    with Fmu(fmu) as f:
        by_vr = {v.vr: v.name for v in f.variables.values()}
        made = [f.instantiate(f"instance{i}") for i in range(len(instances))]
        try:
            for inst, spec in zip(made, instances):
                inst.set(**{by_vr[vr]: setters[kind](value) for vr, (kind, value) in spec.get("starts", {}).items()})
            for inst in made:
                inst.setup(0.0)
                inst.enter_initialization()
                inst.exit_initialization()
            names = [name for name, _ in exercise.outputs]
            out = {i: [] for i in range(len(made))}
            for k in range(exercise.n_steps):
                t = k * exercise.step
                for i, (inst, spec) in enumerate(zip(made, instances)):
                    scale = spec.get("scale", 1.0)
                    if exercise.inputs:
                        inst.set(**{r.name: (r.start - r.slope * scale * exercise.start_time) + r.slope * scale * t
                                    for r in exercise.inputs})
                    inst.step(t, exercise.step)
                    values = inst.get(*names) if names else []
                    out[i].append([values] if len(names) == 1 else list(values))
            for inst in made:
                inst.terminate()
        finally:
            for inst in made:
                inst.free()
    return {i: np.array(rows, dtype=float).reshape(len(rows), len(exercise.outputs)) for i, rows in out.items()}


def recorded_environment(fmu: Path) -> dict[str, str]:
    """The key=value lines of the FMU's resources/python-environment.txt ({} if it has none)."""
    import zipfile

    try:
        with zipfile.ZipFile(fmu) as z:
            text = z.read("resources/python-environment.txt").decode()
    except (KeyError, OSError, zipfile.BadZipFile):
        return {}
    return dict(line.split("=", 1) for line in text.splitlines() if "=" in line and not line.startswith("#"))


def _foreign_python(fmu: Path, host: HostRun, python: str | None = None) -> str:
    """Why the host ran another Python than the FMU records, or than ``python`` (a libpython) if given
    ("" if it ran that one)."""
    env = recorded_environment(fmu)
    if python is not None:
        if Path(host.python_after).resolve() != Path(python).resolve():
            return f"the FMU ran {host.python_after}, not {python}"
        return ""
    if not env:
        return ""
    if Path(host.python_after).resolve() != Path(env["libpython"]).resolve():
        return f"the FMU ran {host.python_after}, not the recorded {env['libpython']}"
    packages = [m for m in host.mapped if "-packages/" in m]
    prefix = Path(env["prefix"]).resolve()
    stray = [m for m in packages if prefix not in Path(m).resolve().parents]
    if stray:
        return f"the FMU loaded packages from outside its environment {prefix}: {stray[0]}"
    return ""


#: Two instances side by side; the second's inputs ramp at half the slopes.
SIDE_BY_SIDE = [{"scale": 1.0}, {"scale": 0.5}]


@dataclass
class Comparison:
    passed: bool
    detail: str
    host: HostRun | None = None


def compare_with_fmpy(fmu: Path, path_env: str | None = None, instances: list[dict] | None = None,
                      exercise: Exercise | None = None, python: str | None = None,
                      extra_env: dict[str, str] | None = None) -> Comparison:
    """Run ``fmu`` in the C host under ``path_env`` (and ``extra_env``) and in FMPy; pass if the outputs are
    identical and the host ran the FMU's recorded Python, or ``python`` (a libpython's path) if given."""
    exercise = exercise or exercise_for(fmu)
    instances = instances or SIDE_BY_SIDE
    try:
        host = run_c_host(fmu, exercise, instances, path_env, extra_env=extra_env)
    except HostError as err:
        return Comparison(False, str(err))
    if host.python_before != "none":
        return Comparison(False, f"the C host already ran Python before loading the FMU ({host.python_before})", host)
    wrong = _foreign_python(fmu, host, python)
    if wrong:
        return Comparison(False, wrong, host)
    ours = run_fmpy(fmu, exercise, instances)
    for i in range(len(instances)):
        a, b = host.outputs[i], ours[i]
        if a.shape != b.shape:
            return Comparison(False, f"instance {i}: {a.shape[0]} steps in the C host, {b.shape[0]} in FMPy", host)
        if not np.array_equal(a, b, equal_nan=True):
            k, j = np.argwhere(~((a == b) | (np.isnan(a) & np.isnan(b))))[0]
            name = exercise.outputs[j][0]
            return Comparison(False, f"instance {i}: {name} differs at step {k + 1}: C host {a[k, j]!r}, "
                                     f"FMPy {b[k, j]!r}", host)
    n = exercise.n_steps
    return Comparison(True, f"{len(instances)} instances x {n} steps x {len(exercise.outputs)} outputs identical "
                            f"to FMPy; Python loaded by the FMU: {host.python_after}", host)
