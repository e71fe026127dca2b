"""The FMUs run in a C importer that runs no Python, whatever its PATH, like they run in FMPy.

The C host (abs_cosim/conformance/fmi2_host.c) dlopens an FMU's binary with RTLD_LOCAL, runs
two instances side by side through the whole life cycle and prints their outputs; the same
calls through FMPy must give bit-identical outputs. The controls show what the shim fixes:
pythonfmu's own library fails in that host, and an FMU whose recorded environment is gone
fails with a message that says what to do, not a crash.
"""

import subprocess
import zipfile
from pathlib import Path

import numpy
import pytest

from abs_cosim.conformance.c_host import SYSTEM_PATH, compare_with_fmpy, host_executable, recorded_environment
from abs_cosim.build.exercise import exercise_for

from conftest import ALL_MODELS

PATHS = {"normal PATH": None, "system PATH": SYSTEM_PATH}


@pytest.mark.parametrize("path_name", PATHS)
@pytest.mark.parametrize("model", ALL_MODELS)
def test_c_host_matches_fmpy(built_fmus, model, path_name):
    result = compare_with_fmpy(built_fmus[model], PATHS[path_name])
    assert result.passed, result.detail
    host = result.host
    assert host.python_before == "none"  # the host process had no Python of its own
    # ... and the FMU brought the environment it was built with: this one, with its numpy
    env = recorded_environment(built_fmus[model])
    assert Path(host.python_after).resolve() == Path(env["libpython"]).resolve()
    site = Path(numpy.__file__).resolve().parents[1]
    numpy_files = [m for m in host.mapped if "/numpy" in m]
    assert numpy_files and all(site in Path(m).resolve().parents for m in numpy_files)


def test_side_by_side_instances_differ(built_fmus):
    """The two instances get different inputs and keep separate states."""
    result = compare_with_fmpy(built_fmus["LuGreLumpedTire"], SYSTEM_PATH)
    a, b = result.host.outputs[0], result.host.outputs[1]
    assert a.shape == b.shape == (200, 4)
    exercise = exercise_for(built_fmus["LuGreLumpedTire"])
    kappa = [name for name, _ in exercise.outputs].index("kappa")
    omega0 = next(r.start for r in exercise.inputs if r.name == "omega")
    # omega ramps down at 60 and 30 rad/s^2 (held over each step) at v = 20 m/s, R = 0.326 m:
    # after the last step kappa = R omega(0.199 s) / v - 1
    for out, slope in ((a, -60.0), (b, -30.0)):
        assert out[-1, kappa] == pytest.approx(0.326 * (omega0 + slope * 0.199) / 20.0 - 1.0, rel=1e-12)


def test_recorded_environment_is_this_one(built_fmus):
    import sys

    from abs_cosim.build.builder import environment_executable

    env = recorded_environment(built_fmus["QuarterCar"])
    assert env["executable"] == str(environment_executable())
    # this environment's interpreter, not the base one a venv's bin/python links to (pyvenv.cfg applies)
    assert Path(env["executable"]).parent == Path(sys.executable).absolute().parent
    assert Path(env["executable"]).resolve() == Path(sys.executable).resolve()
    assert env["prefix"] == sys.prefix
    assert Path(env["libpython"]).is_file()


def _copy_with(fmu: Path, tmp_path: Path, replace: dict[str, bytes | None]) -> Path:
    out = tmp_path / fmu.name
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(out, "w") as dst:
        for item in src.infolist():
            if item.filename in replace:
                if replace[item.filename] is not None:
                    dst.writestr(item, replace[item.filename])
            else:
                dst.writestr(item, src.read(item.filename))
    return out


def test_missing_environment_is_a_clear_error(built_fmus, tmp_path):
    fmu = built_fmus["Road"]
    text = zipfile.ZipFile(fmu).read("resources/python-environment.txt").decode()
    lines = [("executable=/nonexistent/venv/bin/python" if line.startswith("executable=") else line)
             for line in text.splitlines()]
    moved = _copy_with(fmu, tmp_path, {"resources/python-environment.txt": "\n".join(lines).encode()})
    result = compare_with_fmpy(moved, SYSTEM_PATH)
    assert not result.passed
    assert "fmi2Instantiate failed" in result.detail
    assert "/nonexistent/venv/bin/python" in result.detail and "rebuild the FMU" in result.detail


def test_pythonfmu_binary_alone_fails_in_a_c_host(built_fmus, tmp_path):
    """The control: pythonfmu's library as the FMU binary cannot load without Python in the process."""
    fmu = built_fmus["Road"]
    with zipfile.ZipFile(fmu) as z:
        inner = z.read("binaries/linux64/Road-pythonfmu.so")
    stock = _copy_with(fmu, tmp_path, {"binaries/linux64/Road.so": inner})
    result = compare_with_fmpy(stock, SYSTEM_PATH)
    assert not result.passed
    assert "undefined symbol" in result.detail


def test_c_host_rejects_an_incomplete_script():
    done = subprocess.run([str(host_executable())], input="instances 2\n", capture_output=True, text=True)
    assert done.returncode == 2 and "incomplete script" in done.stderr
