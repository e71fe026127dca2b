"""The whole system as one FMU: an FMU container built by FMU Manipulation Toolbox from our SSP.

The toolbox's own SSP reader (``fmucontainer -container FILE.ssp``) keeps only components and
connections: it drops the SSD's parameter bindings -- the container would run every FMU at its
defaults, another system -- and offers neither sequential stepping nor the default experiment.
So the wiring and parameters are read from our SSP (``ssp.read_scenario``) and handed to the
toolbox's builder (``FMUContainer``), which makes the container:

* the embedded FMUs step sequentially (Gauss-Seidel) in the SSP's component order, which is our
  master's stepping order, at the scenario's base step;
* each embedded FMU is named after its component, so that the toolbox's variables for the
  internal links read ``car.v``, ``tire.Fx``; every other output is exposed under the same
  ``component.output`` name;
* the parameters are the embedded FMUs' start values; the default experiment is the scenario's.

The container's runtime passes each value once, in order, with no iteration of the Fz-Fx
loop: that, and nothing else, separates it from our master (docs/importers.md).
"""

from __future__ import annotations

import logging
import shutil
import tempfile
from pathlib import Path

import numpy as np

from ...system.results import Result
from ...system.assembly import System
from ...fmi.values import literal
from .common import make_result, signals_for, source_of
from .libcosim import ImporterError


def _start_text(component: str, name: str, value) -> str:
    """A start value as the toolbox's text; it splits text at spaces, so refuse those."""
    text = literal(value)
    if any(ch.isspace() for ch in text):
        raise ImporterError(f"{component}.{name} = {text!r}: FMU Manipulation Toolbox cannot give an embedded "
                            "FMU a text start value with spaces; use a preset or another scenario")
    return text


def export_container(system: System, out: Path) -> Path:
    """Write the container FMU of ``system`` at ``out`` (built from the system's SSP)."""
    from fmu_manipulation_toolbox.container import FMUContainer

    from ...system.ssp import extracted, read_scenario
    from ..ssp_export import export_ssp

    out = Path(out)
    identifier = "".join(ch if ch.isalnum() or ch == "_" else "_" for ch in out.stem) or "abs_system"
    with tempfile.TemporaryDirectory(prefix="abs_cosim_container_") as tmp:
        tmp = Path(tmp)
        ssp = export_ssp(system, tmp / f"{system.scenario.name}.ssp")
        folder, scenario = extracted(ssp), read_scenario(ssp)
        build = tmp / "build"
        build.mkdir()
        fmu_of = {}
        for name, spec in scenario.components.items():
            fmu_of[name] = f"{name}.fmu"
            shutil.copy(spec.fmu, build / fmu_of[name])  # the toolbox names embedded FMUs after their file
        quiet = logging.getLogger("fmu_manipulation_toolbox")
        # its build notes are no news: it logs an unconnected input (our valve, unused) as an error
        level, quiet.level = quiet.level, logging.CRITICAL
        try:
            container = FMUContainer(identifier, build)
            for name in scenario.components:
                container.get_fmu(fmu_of[name])
            linked = set()
            for c in scenario.connections:
                container.add_link(fmu_of[c.src], c.output, fmu_of[c.dst], c.input)
                linked.add((c.src, c.output))
            for name, spec in scenario.components.items():
                for v in system.components[name].fmu.description.modelVariables:
                    if v.causality == "output" and (name, v.name) not in linked:
                        container.add_output(fmu_of[name], v.name, f"{name}.{v.name}")
                for pname, value in spec.parameters.items():
                    container.add_start_value(fmu_of[name], pname, _start_text(name, pname, value))
            container.start_time, container.stop_time = scenario.start_time, scenario.stop_time
            container.make_fmu(f"{identifier}.fmu", scenario.step, sequential=True)
        except ImporterError:
            raise
        except Exception as err:  # the toolbox raises its own error types with a message
            raise ImporterError(f"FMU Manipulation Toolbox could not build the container: {err}") from None
        finally:
            quiet.level = level
        out.parent.mkdir(parents=True, exist_ok=True)
        shutil.move(str(build / f"{identifier}.fmu"), out)
        del folder
    return out


def container_names(system: System, signals: list[str]) -> dict[str, str]:
    """signal -> the container variable holding it (an input reads its source; names are lowercased
    the way the toolbox names link variables after the embedded FMU's file)."""
    linked = {(c.src, c.output) for c in system.connections}
    names = {}
    for s in signals:
        comp, var = source_of(system, s).split(".", 1)
        names[s] = f"{comp.lower()}.{var}" if (comp, var) in linked else f"{comp}.{var}"
    return names


def run_container(system: System, fmu: Path | None = None, stop_time: float | None = None) -> Result:
    """Build the container of ``system`` (or take ``fmu``) and simulate it with FMPy."""
    import fmpy

    sc = system.scenario
    signals = signals_for(system)
    names = container_names(system, signals)
    with tempfile.TemporaryDirectory(prefix="abs_cosim_container_run_") as tmp:
        path = Path(fmu) if fmu is not None else export_container(system, Path(tmp) / f"{sc.name}.fmu")
        stop = sc.stop_when
        column = names[f"{stop.component}.{stop.variable}"] if stop else None

        def step_finished(time, recorder):  # FMPy: return False to stop
            if stop is None or not recorder.rows:
                return True
            row = recorder.rows[-1]
            return not stop.holds(float(row[1 + recorder_columns.index(column)]))

        log: list[str] = []

        def logger(env, instance, status, category, message):  # kept, not printed: the container's
            text = message.decode(errors="replace") if isinstance(message, bytes) else str(message)
            log.append(f"[{status}] {text}")  # runtime logs a harmless "[ERROR] Solver configure"

        recorder_columns = list(dict.fromkeys(names.values()))
        try:
            rows = fmpy.simulate_fmu(str(path), start_time=sc.start_time,
                                     stop_time=stop_time if stop_time is not None else sc.stop_time,
                                     output_interval=sc.step, output=recorder_columns, step_finished=step_finished,
                                     logger=logger)
        except Exception as err:
            raise ImporterError(f"the container of {sc.name} failed in FMPy: {err}; its log: "
                                + " | ".join(log[-5:])) from None
    signals_out = {s: np.asarray(rows[names[s]], dtype=float) for s in signals}
    return make_result(system, "container", rows["time"], signals_out, sc.step,
                       info={"importer": "FMU Manipulation Toolbox container in FMPy", "log": log})
