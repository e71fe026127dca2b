"""One environment builds one set of FMUs, whichever spelling of its interpreter runs the build."""

import subprocess
import sys
from pathlib import Path

import pytest

from abs_cosim.build.builder import environment_executable

PROBE = ("from abs_cosim.build.builder import python_environment, source_digest; "
         "print(python_environment()['executable']); print(source_digest('NoABS'))")


def _spellings() -> list[Path]:
    """This interpreter's names in its folder (a venv's python, python3, python3.11)."""
    exe = Path(sys.executable).absolute()
    names = ("python", "python3", f"python{sys.version_info[0]}.{sys.version_info[1]}")
    return [exe.parent / n for n in names if (exe.parent / n).is_file() and (exe.parent / n).resolve() == exe.resolve()]


def test_every_spelling_of_the_interpreter_gives_one_digest():
    spellings = _spellings()
    if len(spellings) < 2:
        pytest.skip(f"{sys.executable} has no second name in its folder")
    seen = {}
    for exe in spellings:
        done = subprocess.run([str(exe), "-c", PROBE], capture_output=True, text=True, timeout=120, check=True)
        seen[exe.name] = tuple(done.stdout.split())
    assert len(set(seen.values())) == 1, seen
    recorded = Path(next(iter(seen.values()))[0])
    assert recorded.parent == Path(sys.executable).absolute().parent  # still this environment's bin/


def test_environment_executable_keeps_the_folder(tmp_path):
    """A spelling is chosen among the names that are the same file, in the same folder; a lone name stays."""
    real = tmp_path / "base" / "python3.11"
    real.parent.mkdir()
    real.write_text("")
    env = tmp_path / "venv" / "bin"
    env.mkdir(parents=True)
    (env / "python3").symlink_to(real)
    (env / "python").symlink_to("python3")
    (env / "other").symlink_to(real)
    assert environment_executable(str(env / "python")) == env / "python3"
    assert environment_executable(str(env / "python3")) == env / "python3"
    assert environment_executable(str(env / "other")) == env / "python3"
    lone = tmp_path / "lone" / "mypython"
    lone.parent.mkdir()
    lone.write_text("")
    assert environment_executable(str(lone)) == lone
