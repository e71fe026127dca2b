"""FMI Cross-Check folders: the layout and files the rules ask for, FMPy's cross-check validator,
and our own import validated against the reference; and that each of those checks can fail."""

import shutil

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.cross_check.validate_vendor_repo import read_csv, validate_test_fmu
from fmpy.util import read_ref_opt_file

import abs_cosim
from abs_cosim.conformance import crosscheck
from abs_cosim.conformance.crosscheck import (CrossCheckError, crosscheck_all, csv_text, fmu_folder, result_folder,
                                              validate_crosscheck_folder, write_crosscheck_folder)
from abs_cosim.build.exercise import exercise_for

from conftest import ALL_MODELS


@pytest.fixture(scope="module")
def tree(built_fmus, tmp_path_factory):
    """Every model's folder written and validated once: (root, {model: problems})."""
    root = tmp_path_factory.mktemp("xc")
    return root, crosscheck_all(built_fmus, root)


def _real(md, causality):
    return [v.name for v in md.modelVariables if v.causality == causality and v.type == "Real"]


def _copy(tree, model, tmp_path):
    """A private copy of a model's folder, in the same layout, to break."""
    folder = fmu_folder(tmp_path, model)
    shutil.copytree(fmu_folder(tree[0], model), folder)
    return folder


def _rewrite_ref(folder, change):
    path = folder / f"{folder.name}_ref.csv"
    ref = read_csv(str(path))
    change(ref)
    path.write_text(csv_text(list(ref.dtype.names), [ref[n] for n in ref.dtype.names]))


@pytest.mark.parametrize("model", ALL_MODELS)
def test_folder_has_the_rules_names_and_layout(tree, built_fmus, model):
    root, _ = tree
    folder = root / "fmus" / "2.0" / "cs" / "linux64" / "abs-cosim" / abs_cosim.__version__ / model
    has_inputs = bool(_real(read_model_description(str(built_fmus[model])), "input"))
    expected = {f"{model}.fmu", f"{model}_ref.csv", f"{model}_ref.opt", "README.md"}
    assert sorted(p.name for p in folder.iterdir()) == sorted(expected | ({f"{model}_in.csv"} if has_inputs else set()))
    assert (folder / f"{model}.fmu").read_bytes() == built_fmus[model].read_bytes()
    assert all(p.stat().st_size <= 1_000_000 for p in folder.iterdir() if p.suffix != ".fmu")


@pytest.mark.parametrize("model", ALL_MODELS)
def test_fmpy_validator_and_our_import_pass(tree, model):
    root, problems = tree
    folder = fmu_folder(root, model)
    assert validate_test_fmu(str(folder)) == []
    assert problems[model] == []
    rdir = result_folder(folder)
    assert rdir == (root / "results/2.0/cs/linux64/abs-cosim" / abs_cosim.__version__ / "abs-cosim"
                    / abs_cosim.__version__ / model).resolve()
    assert (rdir / "passed").is_file() and not (rdir / "failed").exists()
    # FMPy's band is loose (see the LuGre test below); our importer is exact: it reproduces FMPy's run
    out, ref = read_csv(str(rdir / f"{model}_out.csv")), read_csv(str(folder / f"{model}_ref.csv"))
    assert out.dtype.names == ref.dtype.names and len(out) == len(ref)
    for name in ref.dtype.names:
        np.testing.assert_allclose(out[name], ref[name], rtol=1e-12, atol=0, err_msg=name)


@pytest.mark.parametrize("model", ALL_MODELS)
def test_ref_csv_is_time_and_the_real_outputs(tree, built_fmus, model):
    folder = fmu_folder(tree[0], model)
    md = read_model_description(str(built_fmus[model]))
    lines = (folder / f"{model}_ref.csv").read_text().splitlines()
    assert lines[0] == ",".join(f'"{n}"' for n in ["time"] + _real(md, "output"))
    ex = exercise_for(built_fmus[model])
    assert len(lines) == ex.n_steps + 2  # header + t_0 .. t_n
    assert not any(line.endswith(",") for line in lines)
    t = read_csv(str(folder / f"{model}_ref.csv"))["time"]
    assert t[0] == ex.start_time and t[-1] == pytest.approx(ex.stop_time, abs=1e-12)
    np.testing.assert_allclose(np.diff(t), ex.step, rtol=1e-9)


@pytest.mark.parametrize("model", ALL_MODELS)
def test_opt_file_is_the_default_experiment(tree, built_fmus, model):
    folder = fmu_folder(tree[0], model)
    de = read_model_description(str(built_fmus[model])).defaultExperiment
    opt = read_ref_opt_file(str(folder / f"{model}_ref.opt"))
    assert opt == {"StartTime": float(de.startTime), "StopTime": float(de.stopTime),
                   "StepSize": float(de.stepSize),
                   "RelTol": float(de.tolerance) if de.tolerance else crosscheck.DEFAULT_REL_TOL}
    keys = [line.split(",")[0] for line in (folder / f"{model}_ref.opt").read_text().splitlines()]
    assert keys == ["StartTime", "StopTime", "StepSize", "RelTol"]


@pytest.mark.parametrize("model", ALL_MODELS)
def test_in_csv_iff_the_model_has_inputs(tree, built_fmus, model):
    in_csv = fmu_folder(tree[0], model) / f"{model}_in.csv"
    inputs = _real(read_model_description(str(built_fmus[model])), "input")
    assert in_csv.is_file() == bool(inputs)
    if inputs:
        table = read_csv(str(in_csv))
        assert table.dtype.names == ("time", *inputs)
        ex = exercise_for(built_fmus[model])
        for ramp in ex.inputs:  # the last row is the ramp's end value
            assert table[ramp.name][-1] == pytest.approx(ramp.start + ramp.slope * (ex.stop_time - ex.start_time))


def test_a_ref_with_a_wrong_variable_name_fails(tree, tmp_path):
    folder = _copy(tree, "QuarterCar", tmp_path)
    ref = folder / "QuarterCar_ref.csv"
    ref.write_text(ref.read_text().replace('"omega"', '"omegaa"', 1))
    problems = validate_crosscheck_folder(folder)
    assert len(problems) == 1 and "Variable 'omegaa' does not exist in the FMU" in problems[0]


@pytest.mark.parametrize("model, output", [("Driver", "Tb_driver"), ("QuarterCar", "v"), ("BrakeActuator", "p"),
                                           ("SlidingModeController", "surface")])
def test_a_result_off_by_20_percent_fails(tree, tmp_path, model, output):
    folder = _copy(tree, model, tmp_path)
    _rewrite_ref(folder, lambda ref: ref[output].__imul__(1.2))
    problems = validate_crosscheck_folder(folder)
    assert len(problems) == 1
    assert f'More than 10% of the samples outside epsilon band for variable "{output}"' in problems[0]
    rdir = result_folder(folder)
    assert (rdir / "failed").is_file() and not (rdir / "passed").exists()  # no false pass left on disk


def test_an_fmu_error_in_our_import_is_a_problem(tree, tmp_path):
    folder = _copy(tree, "LuGreLumpedTire", tmp_path)
    path = folder / "LuGreLumpedTire_in.csv"
    table = read_csv(str(path))
    table["theta"] = 0.0  # the tire refuses theta = 0 in fmi2SetReal
    path.write_text(csv_text(list(table.dtype.names), [table[n] for n in table.dtype.names]))
    (problem,) = validate_crosscheck_folder(folder)
    assert problem.startswith("LuGreLumpedTire: the abs-cosim importer failed: crosscheck: fmi2SetReal returned "
                              "fmi2Error")
    assert "theta" in problem
    rdir = result_folder(folder)
    assert (rdir / "failed").is_file() and not (rdir / "passed").exists()


def test_fmpy_band_on_lugre_fx_is_10_percent_of_its_range(tree, tmp_path):
    """What the rules' check proves: the band is 10 % of the signal's range. Fx moves from -1.91 to
    -2.0 kN in the default experiment (it starts in steady state, not at the -8.7 kN spike of a
    slip step onto undeflected bristles that once made the band let 1.5 x Fx pass): 0.2 % off passes,
    1.5 x fails."""
    folder = _copy(tree, "LuGreLumpedTire", tmp_path)
    _rewrite_ref(folder, lambda ref: ref["Fx"].__imul__(1.002))
    assert validate_crosscheck_folder(folder) == []
    _rewrite_ref(folder, lambda ref: ref["Fx"].__imul__(1.5 / 1.002))
    (problem,) = validate_crosscheck_folder(folder)
    assert 'outside epsilon band for variable "Fx"' in problem


def test_an_unquoted_header_passes_fmpy_but_not_us(tree, tmp_path):
    folder = _copy(tree, "Driver", tmp_path)
    ref = folder / "Driver_ref.csv"
    ref.write_text(ref.read_text().replace('"time","Tb_driver"', 'time,Tb_driver', 1))
    assert validate_test_fmu(str(folder)) == []
    assert validate_crosscheck_folder(folder) == ["Driver_ref.csv line 1: 'time' is not a name in double quotes",
                                                  "Driver_ref.csv line 1: 'Tb_driver' is not a name in double quotes",
                                                  'Driver_ref.csv line 1: the first column must be "time", not time']


def test_an_fmu_over_10_mb_is_reported_not_skipped(built_fmus, tmp_path):
    big = tmp_path / "Big.fmu"
    with open(big, "wb") as f:
        f.truncate(crosscheck.MAX_FMU_BYTES + 1)  # sparse: the size check comes before reading it
    with pytest.raises(CrossCheckError, match=r"^Big.fmu is 10.0 MB; the FMI Cross-Check rules allow at most 10 MB"):
        write_crosscheck_folder(big, tmp_path / "xc")
    report = crosscheck_all({"Big": big, "Driver": built_fmus["Driver"]}, tmp_path / "xc")
    assert report["Driver"] == [] and "at most 10 MB" in report["Big"][0]
    assert not fmu_folder(tmp_path / "xc", "Big").exists()


def test_a_file_over_the_limit_is_an_error_and_nothing_is_written(built_fmus, tmp_path, monkeypatch):
    monkeypatch.setattr(crosscheck, "MAX_FILE_BYTES", 30_000)  # Driver_ref.csv is about 40 kB
    with pytest.raises(CrossCheckError, match=r"^Driver: Driver_ref.csv would be 0.0\d MB; .* at most 0.03 MB"):
        write_crosscheck_folder(built_fmus["Driver"], tmp_path)
    assert not fmu_folder(tmp_path, "Driver").exists()


def test_a_folder_outside_the_layout(tree, tmp_path):
    with pytest.raises(CrossCheckError, match="^no cross-check folder at "):
        validate_crosscheck_folder(tmp_path / "nowhere")
    stray = tmp_path / "Driver"
    shutil.copytree(fmu_folder(tree[0], "Driver"), stray)
    (problem,) = validate_crosscheck_folder(stray)
    assert "is not a cross-check FMU folder" in problem
