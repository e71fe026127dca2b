"""The closed loop (driver, ABS, actuator, car, tire, road) in three other importers: libcosim,
FMPy's SSP simulator, and one container FMU built by FMU Manipulation Toolbox, each within 0.5 %
of our master's stopping distance at the same step -- and the differences explained."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from abs_cosim import System
from abs_cosim.engines.importers.container import export_container, run_container
from abs_cosim.engines.importers.fmpy_ssp import run_fmpy_ssp
from abs_cosim.engines.importers.libcosim import ImporterError, run_libcosim
from abs_cosim.engines.simulation import prepare, simulate
from abs_cosim.system.assembly import build_system

STOP = 4.5  # s: panic-dry stops at 3.6 s; the importers without a stop condition run to here


def _distance(result):
    return result.metrics["stopping_distance_m"]


@pytest.fixture(scope="module")
def systems(built_fmus):
    made = {alg: build_system(prepare("panic-dry", algorithm=alg, stop_time=STOP))
            for alg in ("gauss-seidel", "jacobi")}
    yield made
    for s in made.values():
        s.close()


@pytest.fixture(scope="module")
def ours(systems):
    return {alg: _distance(simulate(s)) for alg, s in systems.items()}


@pytest.fixture(scope="module")
def libcosim(systems):
    return {mode: run_libcosim(systems["gauss-seidel"], mode) for mode in ("ssp", "api")}


def test_libcosim_closed_loop_within_half_a_percent(libcosim, ours):
    for mode, result in libcosim.items():
        assert result.stopped, mode
        assert _distance(result) == pytest.approx(ours["gauss-seidel"], rel=5e-3), mode
    # our SSP and libcosim's API calls are the same system: the same numbers
    assert _distance(libcosim["ssp"]) == _distance(libcosim["api"])


def test_fmpy_ssp_equals_libcosim_and_is_within_half_a_percent(systems, libcosim, ours):
    result = run_fmpy_ssp(systems["gauss-seidel"], stop_time=STOP)
    assert result.stopped
    assert _distance(result) == pytest.approx(ours["gauss-seidel"], rel=5e-3)
    # both are plain Jacobi schemes with outputs read after doStep: two importers, one answer
    assert _distance(result) == pytest.approx(_distance(libcosim["ssp"]), rel=1e-12)


def test_the_gap_is_the_step_delay_and_shrinks_with_the_step(built_fmus):
    """libcosim and FMPy pass a direct-feedthrough output one step late, where our master passes it
    at once: a first-order difference in the step, which halves (at least) with the step."""
    gaps = []
    for h in (1e-3, 5e-4):
        with build_system(prepare("panic-dry", algorithm="jacobi", step_size=h, stop_time=STOP)) as system:
            gaps.append(abs(_distance(run_fmpy_ssp(system, stop_time=STOP)) - _distance(simulate(system))))
    assert gaps[1] < 0.5 * gaps[0]


def test_container_closed_loop(systems, ours, tmp_path):
    fmu = export_container(systems["gauss-seidel"], tmp_path / "panic_dry.fmu")
    assert validate_fmu(str(fmu)) == []
    md = read_model_description(str(fmu))
    assert (md.defaultExperiment.startTime, md.defaultExperiment.stopTime) == ("0.0", str(STOP))
    names = {v.name for v in md.modelVariables}
    assert {"car.v", "car.x", "tire.Fx", "tire.kappa", "abs.Tb_cmd"} <= names
    result = run_container(systems["gauss-seidel"], fmu)
    assert result.stopped
    assert _distance(result) == pytest.approx(ours["gauss-seidel"], rel=5e-3)
    # sequential in our stepping order: only the Fz-Fx loop, which the container does not iterate,
    # separates it from our master
    assert _distance(result) == pytest.approx(ours["gauss-seidel"], rel=1e-4)
    fmutool = shutil.which("fmutool") or str(Path(sys.executable).with_name("fmutool"))
    done = subprocess.run([fmutool, "-input", str(fmu), "-check"], capture_output=True, text=True)
    assert done.returncode == 0 and "No semantic error" in done.stdout + done.stderr


def test_container_refuses_text_with_spaces(built_fmus, tmp_path):
    with System.from_components({"road": {"fmu": "Road", "parameters": {"table": "0 1; 50 0.1"}}}, [],
                                stop_time=1.0, open_inputs=["road.x"]) as system:
        with pytest.raises(ImporterError, match=r"road\.table = '0 1; 50 0\.1'.*spaces"):
            export_container(system, tmp_path / "road.fmu")


def test_libcosim_error_in_initialisation_does_not_take_the_host_down(built_fmus):
    """libcosim aborts its process on an FMU error during initialisation: ours is a child."""
    with System.from_components({"driver": {"fmu": "Driver", "parameters": {"profile": "bogus"}}}, [],
                                stop_time=0.5, stop_when="none") as system:
        with pytest.raises(ImporterError, match=r"in libcosim: libcosim aborted the process") as err:
            run_libcosim(system, "api")
    assert "profile" in str(err.value) and "bogus" in str(err.value)  # the FMU's message, kept
