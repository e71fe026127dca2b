"""What a user names on the command line: a shipped scenario or sweep grid by name, or a file by path, by
one rule (loading.shipped_or_file); an SSP archive read once, by ssp.read_scenario (ssp_check too)."""

import shutil
import zipfile

import pytest

from abs_physics.errors import ParameterError

from abs_cosim.system import ssp_check
from abs_cosim.sweep import grid as sweep_grid
from abs_cosim.apps.cli import main
from abs_cosim.system.loading import load, shipped_or_file
from abs_cosim.system.scenario import ScenarioError, available
from abs_cosim.system.ssp import read_scenario
from abs_cosim.engines.ssp_export import export_ssp
from abs_cosim.system.assembly import System

from helpers import with_ssd

GRIDS = ", ".join(sweep_grid.available())


def test_a_name_is_a_shipped_file_and_a_path_a_file(tmp_path, monkeypatch):
    shipped = {"a": tmp_path / "a.toml"}
    assert shipped_or_file("a", shipped, "thing", "a .toml file") == tmp_path / "a.toml"
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "b").write_text("")
    assert shipped_or_file("sub/b", shipped, "thing", "a .toml file").name == "b"  # a folder in it: a path
    with pytest.raises(ScenarioError, match="^file not found: a.toml$"):
        shipped_or_file("a.toml", shipped, "thing", "a .toml file")  # .toml: a path, even if a name matches
    with pytest.raises(ParameterError, match="^thing = 'b' is not a known thing: allowed one of a, a .toml file$"):
        shipped_or_file("b", shipped, "thing", "a .toml file")


def test_an_unknown_sweep_grid_names_the_shipped_ones():
    with pytest.raises(ParameterError, match=f"^sweep grid = 'no-such' is not a known sweep grid: allowed one of "
                                             f"{GRIDS}, a .toml file$"):
        sweep_grid.load("no-such")
    with pytest.raises(ScenarioError, match="^file not found: no-such.toml$"):
        sweep_grid.load("no-such.toml")


def test_a_sweep_grid_by_name_is_its_file(tmp_path):
    for name, path in sweep_grid.available().items():
        assert sweep_grid.load(name) == sweep_grid.load(str(path))
        copy = tmp_path / f"{name}.toml"
        shutil.copyfile(path, copy)
        assert sweep_grid.load(str(copy)).cases() == sweep_grid.load(name).cases()


def test_the_sweep_command_refuses_an_unknown_grid_in_one_line(capsys):
    assert main(["sweep", "no-such"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "sweep grid = 'no-such' is not a known sweep grid: allowed one of " in err


def test_a_scenario_file_in_a_folder_needs_no_suffix(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "mine").write_text(available()["panic-dry"].read_text())
    assert load("sub/mine").components == load("panic-dry").components


def test_checking_a_missing_ssp_says_what_reading_it_says(tmp_path):
    missing = tmp_path / "missing.ssp"
    with pytest.raises(ScenarioError) as read:
        read_scenario(missing)
    with pytest.raises(ScenarioError) as checked:
        ssp_check.check(missing)
    assert str(checked.value) == str(read.value) == f"SSP file {missing} not found"


def test_an_ssp_number_that_is_no_number_is_a_scenario_error(built_fmus, tmp_path):
    """Was a bare ValueError from float() (a traceback for `abs-cosim run broken.ssp`)."""
    with System.load("panic-dry") as system:
        archive = export_ssp(system, tmp_path / "panic-dry.ssp")
    assert '<ssv:Real value="0.01" unit="s" />' in zipfile.ZipFile(archive).read("SystemStructure.ssd").decode()
    broken = with_ssd(archive, tmp_path / "broken.ssp",
                      lambda text: text.replace('<ssv:Real value="0.01"', '<ssv:Real value="ten ms"', 1))
    with pytest.raises(ScenarioError, match="^ssv:Real value 'ten ms': allowed a number$"):
        read_scenario(broken)
