"""Every conformance and portability check on a list of FMUs: what ``abs-cosim validate`` runs.

Per FMU (the columns of the table):

=================  ==========================================================================
fmpy-validate      ``fmpy.validation.validate_fmu``: schema and semantic rules, zero problems
fmutool-check      ``fmutool -check`` (FMU Manipulation Toolbox): "compliant", no error
fmpy-simulate      ``python -m fmpy simulate FMU`` with no arguments exits 0
c-host             a C importer with no Python in its process, two instances side by side,
                   outputs bit-identical to FMPy's (``c_host``), under the caller's PATH ...
c-host-bare-path   ... and under a PATH of system directories only
libcosim           the default experiment in libcosim (libcosimpy), outputs identical to FMPy's
cross-check        an FMI Cross-Check folder, valid by FMPy's rules and reproduced by our import
documentation      documentation/index.html lists every port and parameter and has the plot
directional-       fmi2GetDirectionalDerivative equals central differences of the outputs along
derivatives        the default experiment, where the FMU declares it (``derivatives``); refused
                   where it declares providesDirectionalDerivative="false"
=================  ==========================================================================

A check that cannot run here (libcosimpy or gcc missing) fails with the reason: a green table
means every check ran.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tempfile
import time
import zipfile
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

CHECKS = ("fmpy-validate", "fmutool-check", "fmpy-simulate", "c-host", "c-host-bare-path", "libcosim",
          "cross-check", "documentation", "directional-derivatives")


#: relative agreement of libcosim's and FMPy's runs of one FMU (see _libcosim)
LIBCOSIM_RTOL = 1e-12


@dataclass
class Check:
    fmu: str
    check: str
    passed: bool
    detail: str
    seconds: float = 0.0


def _fmpy_validate(fmu: Path, work: Path) -> tuple[bool, str]:
    from fmpy.validation import validate_fmu

    problems = validate_fmu(str(fmu))
    return (not problems, "no problems" if not problems else "; ".join(problems[:3]))


def _fmutool(fmu: Path, work: Path) -> tuple[bool, str]:
    tool = shutil.which("fmutool") or str(Path(sys.executable).with_name("fmutool"))
    if not Path(tool).is_file() and not shutil.which(tool):
        return False, "fmutool not found: pip install fmu-manipulation-toolbox"
    done = subprocess.run([tool, "-input", str(fmu), "-check"], capture_output=True, text=True, timeout=300)
    text = re.sub(r"\x1b\[[0-9;]*m", "", done.stdout + done.stderr)
    compliant = "seems to be compliant with FMI-" in text and "No semantic error" in text
    errors = [line.split("|", 1)[-1].strip() for line in text.splitlines() if "ERROR" in line or "CRITICAL" in line]
    ok = done.returncode == 0 and compliant and not errors
    return ok, "compliant with FMI 2.0" if ok else f"exit {done.returncode}: " + "; ".join(errors[:3] or ["not compliant"])


def _fmpy_simulate(fmu: Path, work: Path) -> tuple[bool, str]:
    done = subprocess.run([sys.executable, "-m", "fmpy", "simulate", str(fmu)], capture_output=True, text=True,
                          timeout=600, cwd=work)
    if done.returncode == 0:
        return True, "default experiment ran"
    last = (done.stderr.strip().splitlines() or [""])[-1]
    return False, f"exit {done.returncode}: {last}"


def _c_host(path_env):
    def check(fmu: Path, work: Path) -> tuple[bool, str]:
        from .c_host import compare_with_fmpy

        result = compare_with_fmpy(fmu, path_env)
        return result.passed, result.detail
    return check


def _libcosim(fmu: Path, work: Path) -> tuple[bool, str]:
    """The default experiment, inputs at their start values, in libcosim and in FMPy."""
    import fmpy

    from ..engines.importers.libcosim import ImporterError, available, run_job
    from ..build.exercise import exercise_for

    if not available():
        return False, "libcosimpy is not installed: pip install libcosimpy"
    ex = exercise_for(fmu)
    names = [name for name, _ in ex.outputs]
    job = {"mode": "api", "components": {"fmu": str(fmu)}, "parameters": {}, "connections": [],
           "signals": [f"fmu.{n}" for n in names], "step": ex.step, "start_time": ex.start_time,
           "stop_time": ex.stop_time}
    try:
        data, error = run_job(job, timeout=600)
    except ImporterError as err:
        return False, str(err)
    if error:
        return False, error
    ours = fmpy.simulate_fmu(str(fmu), start_time=ex.start_time, stop_time=ex.stop_time, output_interval=ex.step,
                             output=names)
    n = min(len(ours), len(data.get("time", [])))
    if n != ex.n_steps + 1:
        return False, f"libcosim gave {len(data.get('time', []))} samples, FMPy {len(ours)}, expected {ex.n_steps + 1}"
    # libcosim passes communication points as integer nanoseconds, FMPy as n h: the times, and a
    # time-driven output with them, differ in the last bits; anything more is a real difference
    for name in names:
        a, b = np.asarray(data[f"fmu.{name}"][:n]), np.asarray(ours[name][:n], dtype=float)
        off = np.abs(a - b) > LIBCOSIM_RTOL * max(1.0, float(np.max(np.abs(b))))
        if off.any():
            k = int(np.argmax(off))
            return False, f"{name} at t = {ex.start_time + k * ex.step:g} s: libcosim {a[k]!r}, FMPy {b[k]!r}"
    return True, f"{n} samples x {len(names)} outputs equal FMPy's to {LIBCOSIM_RTOL:g}"


def _cross_check(fmu: Path, work: Path) -> tuple[bool, str]:
    from .crosscheck import CrossCheckError, validate_crosscheck_folder, write_crosscheck_folder

    try:
        folder = write_crosscheck_folder(fmu, work / "cross-check")
    except CrossCheckError as err:
        return False, str(err)
    problems = validate_crosscheck_folder(folder)
    return (not problems, f"valid, reproduced: {folder.relative_to(work)}" if not problems
            else "; ".join(problems[:3]))


def _documentation(fmu: Path, work: Path) -> tuple[bool, str]:
    from fmpy import read_model_description

    try:
        page = zipfile.ZipFile(fmu).read("documentation/index.html").decode()
    except KeyError:
        return False, "no documentation/index.html"
    md = read_model_description(str(fmu))
    missing = [v.name for v in md.modelVariables if v.causality in ("input", "output", "parameter")
               and f"<code>{v.name}</code>" not in page]
    if missing:
        return False, "index.html does not document " + ", ".join(missing[:5])
    if 'class="plot"' not in page:
        return False, "index.html has no plot of the default experiment"
    return True, "ports, parameters, equations and default-experiment plot"


def _directional_derivatives(fmu: Path, work: Path) -> tuple[bool, str]:
    from .derivatives import check

    return check(fmu, work)


RUNNERS = {
    "fmpy-validate": _fmpy_validate,
    "fmutool-check": _fmutool,
    "fmpy-simulate": _fmpy_simulate,
    "c-host": _c_host(None),
    "c-host-bare-path": _c_host("/usr/bin:/bin"),
    "libcosim": _libcosim,
    "cross-check": _cross_check,
    "documentation": _documentation,
    "directional-derivatives": _directional_derivatives,
}


def run_checks(fmus: list[Path], checks=CHECKS, work: Path | None = None, progress=None) -> list[Check]:
    """Every check on every FMU; an exception in a check is that check's failure, not the run's."""
    fmus = [Path(f).resolve() for f in fmus]
    out: list[Check] = []
    total = len(fmus) * len(checks)
    with tempfile.TemporaryDirectory(prefix="abs_cosim_validate_") as tmp:
        base = Path(work) if work else Path(tmp)
        for i, fmu in enumerate(fmus):
            folder = base / fmu.stem
            folder.mkdir(parents=True, exist_ok=True)
            for j, name in enumerate(checks):
                t0 = time.perf_counter()
                try:
                    passed, detail = RUNNERS[name](fmu, folder)
                except Exception as err:  # a crash of a check is reported as its failure
                    passed, detail = False, f"{type(err).__name__}: {err}"
                out.append(Check(fmu.stem, name, bool(passed), detail, time.perf_counter() - t0))
                if progress:
                    progress(i * len(checks) + j + 1, total)
    return out


def table(results: list[Check]) -> str:
    """A pass/fail table: one row per FMU, one column per check; failures explained below it."""
    checks = list(dict.fromkeys(r.check for r in results))
    fmus = list(dict.fromkeys(r.fmu for r in results))
    cell = {(r.fmu, r.check): r for r in results}
    width = max([len(f) for f in fmus] + [3])
    head = f"{'FMU':<{width}}  " + "  ".join(f"{c:^{max(len(c), 4)}}" for c in checks)
    lines = [head, "-" * len(head)]
    for f in fmus:
        marks = [("pass" if cell[(f, c)].passed else "FAIL") if (f, c) in cell else "-" for c in checks]
        lines.append(f"{f:<{width}}  " + "  ".join(f"{m:^{max(len(c), 4)}}" for m, c in zip(marks, checks)))
    failed = [r for r in results if not r.passed]
    lines.append("")
    lines.append(f"{len(results) - len(failed)} of {len(results)} checks passed on {len(fmus)} FMU(s)")
    for r in failed:
        lines.append(f"  {r.fmu} {r.check}: {r.detail}")
    return "\n".join(lines)


def as_json(results: list[Check]) -> dict:
    return {"passed": all(r.passed for r in results), "checks": [asdict(r) for r in results]}
