"""Loading a scenario from what a user names: a shipped scenario, a TOML file or an SSP archive;
and the rule every name-or-path argument follows (``shipped_or_file``: scenarios here, sweep grids in
``sweep_grid``).

Apart from ``scenario`` because an archive is read by ``ssp``, which builds on ``scenario``: with
``load`` inside ``scenario``, scenario and ssp imported each other.
"""

from __future__ import annotations

from pathlib import Path

from abs_physics.errors import ParameterError

from .scenario import Scenario, ScenarioError, available, load_toml
from .ssp import read_scenario


def shipped_or_file(name_or_path: str, shipped: dict[str, Path], kind: str, files: str) -> Path:
    """The file a user names: a path (one ending in .toml, or with a folder in it), which must exist, or
    the name of one of the ``shipped`` files ({name: path}). A missing path is a ScenarioError "file not
    found"; an unknown name a ParameterError naming ``kind``, the shipped names and ``files``."""
    path = Path(name_or_path)
    if path.suffix == ".toml" or len(path.parts) > 1:
        if not path.is_file():
            raise ScenarioError(f"file not found: {name_or_path}")
        return path
    if name_or_path not in shipped:
        raise ParameterError(kind, name_or_path, "one of " + ", ".join(shipped) + ", " + files,
                             problem=f"is not a known {kind}")
    return shipped[name_or_path]


def load(name_or_path: str) -> Scenario:
    """A shipped scenario by name, a TOML file or an SSP archive (.ssp, see ``ssp``) by path."""
    if Path(name_or_path).suffix == ".ssp":
        return read_scenario(Path(name_or_path))  # a missing archive: read_scenario says so
    return load_toml(shipped_or_file(name_or_path, available(), "scenario", "a .toml or an .ssp file"))
