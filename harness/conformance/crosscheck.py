"""FMI Cross-Check folders for our FMUs, and their validation by the Cross-Check rules.

An exported FMU goes in ``fmus/2.0/cs/linux64/{tool}/{version}/{Model}/`` (fmi-cross-check
FMI-CROSS-CHECK-RULES.md) with ``{Model}.fmu``, the exporter's reference ``{Model}_ref.csv``,
its experiment ``{Model}_ref.opt``, the inputs ``{Model}_in.csv`` if the FMU has any, and a
README. The experiment is the FMU's :class:`~.exercise.Exercise`: its default experiment with
the example input ramps; the reference is FMPy's ``simulate_fmu`` of it.

Validation runs FMPy's own checks of an exported FMU (``validate_test_fmu``: sizes, model
description, opt file, CSV columns), checks what FMPy does not (the CSV text format), and then
imports the FMU the way a cross-checking tool would: our own co-simulation loop on
:mod:`abs_cosim.fmi.fmu`, driven only by the files in the folder, written as an importer result
``results/2.0/cs/linux64/abs-cosim/{version}/{tool}/{version}/{Model}/`` and judged by FMPy's
``validate_cross_check_result`` against the reference. (FMPy's own importer,
``python -m fmpy.cross_check``, is not used: for co-simulation it ignores StepSize and it
needs plotly.)
"""

from __future__ import annotations

import contextlib
import io
import math
import re
import shutil
import warnings
from pathlib import Path

import numpy as np
from fmpy import read_model_description, simulate_fmu
from fmpy.cross_check.validate_vendor_repo import read_csv, validate_cross_check_result, validate_test_fmu
from fmpy.util import read_ref_opt_file

from .._version import __version__
from ..fmi.fmu import Fmu, FmuError
from ..build.exercise import Exercise, exercise_for

FMI_VERSION, FMI_TYPE, PLATFORM = "2.0", "cs", "linux64"
PLATFORMS = ("c-code", "darwin64", "linux32", "linux64", "win32", "win64")
#: The rules' size limits, in the decimal megabytes FMPy's validator counts in.
MAX_FMU_BYTES = 10_000_000
MAX_FILE_BYTES = 1_000_000
#: RelTol is a required key of the opt file, but our FMUs declare no tolerance (their fixed-step
#: solvers take none): this placeholder is written then, and passed to the reference run.
DEFAULT_REL_TOL = 1e-4
#: The importer that validate_crosscheck_folder's results are filed under.
IMPORTER = ("abs-cosim", __version__)
INDICATORS = ("passed", "failed", "rejected")

# A C floating-point literal as the rules demand (no nan/inf, no hex floats, no quotes).
_C_NUMBER = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?")
_QUOTED = re.compile(r'"[^",]+"')


class CrossCheckError(ValueError):
    """A cross-check folder cannot be written or read as asked; the message says why."""


# ------------------------------------------------------------------------------------- layout
def fmu_folder(root, model: str, tool_id: str = "abs-cosim", tool_version: str = __version__) -> Path:
    """``root/fmus/2.0/cs/linux64/{tool_id}/{tool_version}/{model}``."""
    return Path(root) / "fmus" / FMI_VERSION / FMI_TYPE / PLATFORM / tool_id / tool_version / model


def result_folder(folder, importer: tuple[str, str] = IMPORTER) -> Path:
    """The importer result folder of the exported-FMU ``folder``, in the same repository root."""
    folder = Path(folder).resolve()
    root, (fmi_version, fmi_type, platform, tool, version, model) = folder.parents[6], folder.parts[-6:]
    return root / "results" / fmi_version / fmi_type / platform / importer[0] / importer[1] / tool / version / model


def _layout_problems(folder: Path) -> list[str]:
    """What is wrong with where ``folder`` sits; FMPy reads version, type and platform from it."""
    parts = folder.parts
    if len(parts) < 8 or parts[-7] != "fmus":
        return [f"{folder} is not a cross-check FMU folder: expected .../fmus/{{FMI version}}/{{cs|me}}/"
                "{platform}/{tool}/{version}/{Model}"]
    fmi_version, fmi_type, platform = parts[-6:-3]
    problems = []
    if fmi_version not in ("1.0", "2.0"):
        problems.append(f"{folder}: FMI version folder {fmi_version!r} must be 1.0 or 2.0")
    if fmi_type not in ("cs", "me"):
        problems.append(f"{folder}: FMI type folder {fmi_type!r} must be cs or me")
    if platform not in PLATFORMS:
        problems.append(f"{folder}: platform folder {platform!r} must be one of {', '.join(PLATFORMS)}")
    return problems


# ---------------------------------------------------------------------------------------- CSV
def _literal(value: float, name: str, t: float) -> str:
    value = float(value)
    if not math.isfinite(value):
        raise CrossCheckError(f"{name} is {value} at t = {t:g} s; cross-check CSVs allow only finite numbers")
    return repr(value)  # Python's shortest round-trip repr is a valid C literal (1500.0, 1e-05)


def csv_text(names: list[str], columns: list[np.ndarray]) -> str:
    """A cross-check CSV: quoted names on line 1, time first, C number literals, no trailing comma."""
    lines = [",".join(f'"{n}"' for n in names)]
    for row in zip(*columns):
        lines.append(",".join(_literal(v, n, row[0]) for n, v in zip(names, row)))
    return "\n".join(lines) + "\n"


def csv_format_problems(path: Path) -> list[str]:
    """What FMPy's reader lets through but the rules forbid: unquoted or spaced names, a
    trailing separator, a first column other than time, ragged rows, non-C literals."""
    lines = path.read_text().splitlines()
    if not lines:
        return [f"{path.name} is empty"]
    fields = lines[0].split(",")
    problems = [f"{path.name} line 1: {f!r} is not a name in double quotes" for f in fields if not _QUOTED.fullmatch(f)]
    if fields[0] != '"time"':
        problems.append(f'{path.name} line 1: the first column must be "time", not {fields[0]}')
    for i, line in enumerate(lines[1:], start=2):
        values = line.split(",")
        if len(values) != len(fields):
            problems.append(f"{path.name} line {i}: {len(values)} values for {len(fields)} columns")
        else:
            bad = [v for v in values if not _C_NUMBER.fullmatch(v)]
            if bad:
                problems.append(f"{path.name} line {i}: {bad[0]!r} is not a C number literal")
        if len(problems) >= 5:  # enough to see what is wrong
            break
    return problems


# ------------------------------------------------------------------------------------- export
def _readme(md, ex: Exercise, tool_id: str, tool_version: str, rel_tol: float) -> str:
    import fmpy

    inputs = "; ".join(f"{r.name} from {r.start:g} at {r.slope:g} per second" if r.slope
                       else f"{r.name} = {r.start:g} (constant)" for r in ex.inputs)
    held = [v.name for v in md.modelVariables if v.causality == "input" and v.type != "Real"]
    return "\n".join([
        f"# {ex.model}",
        "",
        f"{md.description or ex.model} (FMI {md.fmiVersion} co-simulation, {md.generationTool}).",
        "",
        f"Exported by {tool_id} {tool_version}. Every parameter has its default value.",
        "",
        "## Reference",
        "",
        f"`{ex.model}_ref.csv` is FMPy {fmpy.__version__} `simulate_fmu` of the FMU's default experiment:",
        f"{ex.start_time:g} s to {ex.stop_time:g} s with a fixed communication step of {ex.step:g} s",
        f"(passed to FMPy as `output_interval`, its co-simulation step), RelTol {rel_tol:g}.",
        f"It records the Real outputs: {', '.join(n for n, _ in ex.outputs)}.",
        "",
        (f"Inputs, ramps from their start values, are in `{ex.model}_in.csv` (interpolate linearly): {inputs}."
         if ex.inputs else "The FMU has no inputs."),
        (f"Inputs that are not Real ({', '.join(held)}) stay at their start values and are not in the CSV."
         if held else ""),
        "",
    ])


def write_crosscheck_folder(fmu, root, tool_id: str = "abs-cosim", tool_version: str = __version__) -> Path:
    """Write the cross-check folder of ``fmu`` under ``root``; returns the folder.

    Raises :class:`CrossCheckError` if the FMU or any file would break the rules' size limits
    (nothing is written then), or if an output is not a finite number.
    """
    fmu = Path(fmu)
    if not fmu.is_file():
        raise CrossCheckError(f"no FMU at {fmu}")
    size = fmu.stat().st_size
    if size > MAX_FMU_BYTES:
        raise CrossCheckError(f"{fmu.name} is {size / 1e6:.1f} MB; the FMI Cross-Check rules allow at most "
                              f"{MAX_FMU_BYTES / 1e6:g} MB per FMU")
    ex = exercise_for(fmu)
    md = read_model_description(str(fmu))
    if not ex.outputs:
        raise CrossCheckError(f"{ex.model} has no Real output to put in {ex.model}_ref.csv")
    rel_tol = float(md.defaultExperiment.tolerance) if md.defaultExperiment and md.defaultExperiment.tolerance \
        else DEFAULT_REL_TOL
    names = [n for n, _ in ex.outputs]
    table = ex.input_table()
    # FMPy prints a warning for every input not in the table: non-Real inputs (BrakeActuator's valve),
    # which the exercise holds at their start values on purpose.
    with contextlib.redirect_stdout(io.StringIO()):
        ref = simulate_fmu(str(fmu), start_time=ex.start_time, stop_time=ex.stop_time, output_interval=ex.step,
                           relative_tolerance=rel_tol, input=table if ex.inputs else None, output=names)
    files = {
        f"{ex.model}_ref.csv": csv_text(["time"] + names, [ref["time"]] + [ref[n] for n in names]),
        f"{ex.model}_ref.opt": (f"StartTime,{ex.start_time!r}\nStopTime,{ex.stop_time!r}\n"
                                f"StepSize,{ex.step!r}\nRelTol,{rel_tol!r}\n"),
        "README.md": _readme(md, ex, tool_id, tool_version, rel_tol),
    }
    if ex.inputs:
        files[f"{ex.model}_in.csv"] = csv_text(list(table.dtype.names), [table[n] for n in table.dtype.names])
    for name, text in files.items():
        if len(text.encode()) > MAX_FILE_BYTES:
            raise CrossCheckError(f"{ex.model}: {name} would be {len(text.encode()) / 1e6:.2f} MB; the FMI "
                                  f"Cross-Check rules allow at most {MAX_FILE_BYTES / 1e6:g} MB per file")
    folder = fmu_folder(root, ex.model, tool_id, tool_version)
    if folder.exists():
        shutil.rmtree(folder)  # a stale _in.csv must not survive an FMU that lost its inputs
    folder.mkdir(parents=True)
    shutil.copyfile(fmu, folder / f"{ex.model}.fmu")
    for name, text in files.items():
        (folder / name).write_text(text)
    return folder


# ------------------------------------------------------------------------------------- import
def simulate_folder(folder) -> tuple[list[str], list[np.ndarray]]:
    """Import the folder's FMU as a cross-checking tool would: the experiment from ``_ref.opt``,
    inputs interpolated from ``_in.csv`` at each step start, the ``_ref.csv`` variables recorded.

    Returns the CSV columns (time first) and their values at every communication point.
    """
    folder = Path(folder)
    model = folder.name
    opt = read_ref_opt_file(str(folder / f"{model}_ref.opt"))
    t0, t1, h = opt["StartTime"], opt["StopTime"], opt["StepSize"]
    if h <= 0:
        raise CrossCheckError(f"{model}_ref.opt: StepSize {h:g} (variable step) cannot drive a co-simulation")
    outputs = list(read_csv(str(folder / f"{model}_ref.csv")).dtype.names[1:])
    in_csv = folder / f"{model}_in.csv"
    table = read_csv(str(in_csv)) if in_csv.is_file() else None
    inputs = list(table.dtype.names[1:]) if table is not None else []

    def inputs_at(t):
        return {n: float(np.interp(t, table["time"], table[n])) for n in inputs}

    n = int(round((t1 - t0) / h))
    times = t0 + h * np.arange(n + 1)  # not accumulated, so no drift over thousands of steps
    times[-1] = t1
    values = np.empty((n + 1, len(outputs)))
    with Fmu(folder / f"{model}.fmu") as fmu:
        inst = fmu.instantiate("crosscheck")
        try:
            inst.setup(t0, t1)
            inst.enter_initialization()
            inst.set(**inputs_at(t0))  # as FMPy's reference run does: the initial outputs see the t0 inputs
            inst.exit_initialization()
            values[0] = [inst.get(name) for name in outputs]
            for k in range(n):
                inst.set(**inputs_at(times[k]))
                inst.step(times[k], times[k + 1] - times[k])
                values[k + 1] = [inst.get(name) for name in outputs]
            inst.terminate()
        finally:
            inst.free()
    return ["time"] + outputs, [times] + [values[:, j] for j in range(len(outputs))]


def _write_result(folder: Path) -> tuple[Path, list[str]]:
    """Simulate ``folder`` with our importer and file the result; returns its folder and problems."""
    rdir = result_folder(folder)
    rdir.mkdir(parents=True, exist_ok=True)
    model = folder.name
    for stale in (*INDICATORS, f"{model}_out.csv"):
        (rdir / stale).unlink(missing_ok=True)
    try:
        names, columns = simulate_folder(folder)
        text = csv_text(names, columns)
    except (FmuError, CrossCheckError, KeyError) as err:
        (rdir / "failed").touch()
        why = err.args[0] if isinstance(err, KeyError) else err  # str(KeyError) would add quotes
        return rdir, [f"{model}: the abs-cosim importer failed: {why}"]
    (rdir / f"{model}_out.csv").write_text(text)
    (rdir / "README.md").write_text(
        f"# {model}\n\nImported by abs-cosim {__version__}: fixed-step co-simulation with the experiment in "
        f"`{model}_ref.opt`, inputs linearly interpolated from `{model}_in.csv` at each step start.\n")
    # FMPy compares a result with its reference only when the importer claims `passed`; a
    # claim it rejects becomes `failed`, so the tree on disk never holds a false pass.
    (rdir / "passed").touch()
    with warnings.catch_warnings():  # FMPy 0.3.32 imports from scipy.ndimage.filters at every call
        warnings.filterwarnings("ignore", message="Please import", category=DeprecationWarning)
        problems = validate_cross_check_result(str(rdir))
    if problems:
        (rdir / "passed").rename(rdir / "failed")
    return rdir, problems


def validate_crosscheck_folder(folder) -> list[str]:
    """The problems of the cross-check FMU ``folder`` ([] = it passes).

    FMPy's ``validate_test_fmu`` and, if it passes, the CSV format rules it does not check and
    our import of the FMU (:func:`simulate_folder`), validated with FMPy's
    ``validate_cross_check_result`` against the reference. The import result is written beside the folder's ``fmus`` tree (see
    :func:`result_folder`), with ``passed`` or ``failed``.
    """
    folder = Path(folder).resolve()
    if not folder.is_dir():
        raise CrossCheckError(f"no cross-check folder at {folder}")
    problems = _layout_problems(folder)
    if problems:
        return problems
    problems = validate_test_fmu(str(folder))
    if problems:
        return problems  # unreadable files: importing them would only repeat the problem
    for suffix in ("_ref.csv", "_in.csv"):
        path = folder / f"{folder.name}{suffix}"
        if path.is_file():
            problems += csv_format_problems(path)
    return problems + _write_result(folder)[1]


def crosscheck_all(fmus, root, **kwargs) -> dict[str, list[str]]:
    """Write and validate the folder of every FMU ({model: path} or paths); {model: problems}.

    An FMU whose folder cannot be written (too big, say) gets that as its problem, and the
    others go on.
    """
    paths = fmus.items() if isinstance(fmus, dict) else ((Path(p).stem, p) for p in fmus)
    report = {}
    for model, path in paths:
        try:
            report[model] = validate_crosscheck_folder(write_crosscheck_folder(path, root, **kwargs))
        except CrossCheckError as err:
            report[model] = [str(err)]
    return report
