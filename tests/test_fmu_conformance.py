"""Every built FMU: fmpy validate finds no problem, FMU Manipulation Toolbox finds it compliant,
its ModelStructure declares the real dependencies, and the build is reproducible."""

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from abs_cosim.build.builder import build_model, read_build_info
from abs_physics.registry import MODELS

from conftest import ALL_MODELS, CONTROLLER_MODELS


@pytest.mark.parametrize("model", ALL_MODELS)
def test_fmpy_validate_reports_no_problem(built_fmus, model):
    assert validate_fmu(str(built_fmus[model])) == []
    done = subprocess.run([sys.executable, "-m", "fmpy", "validate", str(built_fmus[model])],
                          capture_output=True, text=True)
    assert done.returncode == 0 and "No problems found" in done.stdout


@pytest.mark.parametrize("model", ALL_MODELS)
def test_fmutool_check_reports_compliant(built_fmus, model):
    fmutool = shutil.which("fmutool") or str(Path(sys.executable).with_name("fmutool"))
    done = subprocess.run([fmutool, "-input", str(built_fmus[model]), "-check"], capture_output=True, text=True)
    text = done.stdout + done.stderr
    assert done.returncode == 0, text
    assert "This FMU seems to be compliant with FMI-2.0" in text
    assert "No semantic error against the FMI-2 standard" in text
    assert "ERROR" not in text


def _dependencies(md, unknowns):
    return {u.variable.name: sorted(d.name for d in u.dependencies) for u in unknowns}


LONGITUDINAL_ONLY = {"Fy": [], "Mz": []}  # Fy = Mz = 0 whatever the inputs: no feedthrough declared
#: combined slip (LuGre): the bristle decay reads the slip speed |(R omega - v, -vy)|, so Fx and mu read vy too;
#: Fy reads what Fx does, Mz is 0 (no aligning torque in these models, their READMEs say why)
LUGRE_PLANAR = {"Fy": ["Fz", "omega", "theta", "v", "vy"], "Mz": []}


@pytest.mark.parametrize("model, fx, mu, lateral", [
    ("LuGreLumpedTire", ["Fz", "omega", "theta", "v"], ["omega", "theta", "v"], LONGITUDINAL_ONLY),
    ("LuGreDistributedTire", ["Fz", "omega", "theta", "v", "vy"], ["omega", "theta", "v", "vy"], LUGRE_PLANAR),
    ("LuGreSteadyTire", ["Fz", "omega", "theta", "v", "vy"], ["omega", "theta", "v", "vy"], LUGRE_PLANAR),
    ("LuGre2DTire", ["Fz", "omega", "theta", "v", "vy"], ["omega", "theta", "v", "vy"], LUGRE_PLANAR),
    # combined slip by normalised slips: the brake force reads the slip angle, so vy
    ("MagicFormulaTire", ["Fz", "omega", "theta", "v", "vy"], ["Fz", "omega", "theta", "v", "vy"],
     {"Fy": ["Fz", "omega", "theta", "v", "vy"], "Mz": ["Fz", "omega", "theta", "v", "vy"]}),
])
def test_output_dependencies_are_declared(built_fmus, model, fx, mu, lateral):
    md = read_model_description(str(built_fmus[model]))
    deps = _dependencies(md, md.outputs)
    assert deps["Fx"] == fx
    assert deps["mu"] == mu
    assert deps["kappa"] == ["omega", "v"]
    assert deps["alpha"] == ["v", "vy"]
    assert {name: deps[name] for name in lateral} == lateral
    assert deps["z"] == []  # a state (or 0): no direct feedthrough, so no algebraic loop through z
    initial = _dependencies(md, md.initialUnknowns)
    assert set(initial) == {"Fx", "Fy", "Mz", "mu", "kappa", "alpha", "z"}
    assert "sigma0" in initial["Fx"] or model == "MagicFormulaTire"


PORT_UNITS = {
    "tire": {"v": "m/s", "omega": "rad/s", "Fz": "N", "theta": "1", "Fx": "N", "mu": "1", "kappa": "1", "z": "m",
             "vy": "m/s", "Fy": "N", "Mz": "N.m", "alpha": "rad"},
    "QuarterCar": {"Fx": "N", "Tb": "N.m", "v": "m/s", "omega": "rad/s", "x": "m", "Fz": "N", "ax": "m/s2"},
    "TwoAxleCar": {**{f"{name}_{c}": unit for c in ("fl", "fr", "rl", "rr") for name, unit in (
                       ("Fx", "N"), ("Fy", "N"), ("Mz", "N.m"), ("Tb", "N.m"), ("vx", "m/s"), ("vy", "m/s"),
                       ("omega", "rad/s"), ("Fz", "N"), ("X", "m"), ("Y", "m"), ("delta", "rad"))},
                   "delta_sw": "rad", "delta_f": "rad", "v": "m/s", "vx": "m/s", "vy": "m/s", "r": "rad/s",
                   "X": "m", "Y": "m", "psi": "rad", "ax": "m/s2", "ay": "m/s2", "beta": "rad", "distance": "m"},
    "BrakeActuator": {"Tb_cmd": "N.m", "Tb_driver": "N.m", "Tb": "N.m", "p": "bar"},
    "BrakeCoordinator": {**{f"{name}_{c}": unit for c in ("fl", "fr", "rl", "rr") for name, unit in (
                             ("Tb_cmd", "N.m"), ("v", "m/s"), ("omega", "rad/s"), ("Tb_cmd_out", "N.m"))},
                         "v_front": "m/s", "omega_front": "rad/s", "v_rear": "m/s", "omega_rear": "rad/s",
                         "braking_time": "s"},
    "Road": {"x": "m", "theta": "1"},
    "TwoAxleCarLagged": None,  # TwoAxleCar's (below)
    "Driver": {"Tb_driver": "N.m"},
    "SteeringDriver": {"X": "m", "Y": "m", "psi": "rad", "v": "m/s", "r": "rad/s", "delta_sw": "rad", "Tb_driver": "N.m",
                       "path_error": "m"},
    "controller": {"omega": "rad/s", "v": "m/s", "Tb_driver": "N.m", "slip_ref": "1"},
    "estimator": {"omega": "rad/s", "v": "m/s", "Tb": "N.m", "ax": "m/s2", "theta_hat": "1", "confidence": "1"},
}


@pytest.mark.parametrize("model", ALL_MODELS)
def test_units_descriptions_and_capabilities(built_fmus, model):
    """The ports of DESIGN section 3 with their SI units; every variable described; honest flags."""
    md = read_model_description(str(built_fmus[model]))
    units = {v.name: v.unit for v in md.modelVariables if v.type == "Real"}
    # every tire by its role (SlipTableTire and SzostakTire offer no mu-slip curve, so are not in TIRE_MODELS)
    role = MODELS[model].ROLE if MODELS[model].ROLE in ("tire", "estimator") else \
        "controller" if model in CONTROLLER_MODELS else model
    expected = PORT_UNITS[role] or PORT_UNITS[role.removesuffix("Lagged")]
    assert {name: units[name] for name in expected} == expected
    defined = {u.name for u in md.unitDefinitions}
    assert {u for u in units.values() if u} <= defined
    assert all(v.description for v in md.modelVariables)
    cs = md.coSimulation
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate and not cs.needsExecutionTool
    assert md.defaultExperiment is not None and float(md.defaultExperiment.stopTime) > 0


def test_build_is_idempotent_and_reproducible(built_fmus, tmp_path):
    model = "LuGreSteadyTire"
    first = build_model(model, tmp_path)
    assert first.status == "built"
    again = build_model(model, tmp_path)
    assert again.status == "up to date"
    content = first.path.read_bytes()
    forced = build_model(model, tmp_path, force=True)
    assert forced.status == "built"
    assert forced.path.read_bytes() == content  # byte for byte
    assert read_build_info(forced.path)["digest"] == first.digest
    with zipfile.ZipFile(forced.path) as z:
        names = set(z.namelist())
    assert {f"binaries/linux64/{model}.so", f"binaries/linux64/{model}-pythonfmu.so",
            "modelDescription.xml", f"resources/{model}.py", "resources/abs_physics/lugre_steady.py",
            "documentation/README.md"} <= names
    assert not any(n.startswith("binaries/win64") for n in names)
