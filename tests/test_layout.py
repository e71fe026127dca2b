"""The layout holds: one place per model, no equation twice, and the README's picture names what exists.

* Every model registered in ``abs_physics.registry.MODELS`` has its adapter folder ``fmu_src/<Model>/``
  (``<Model>.py`` whose slave's PHYSICS is the registered class, and a README.md), and every adapter
  folder is registered: adding a model is its physics module, its folder, one registration.
* The harness (package abs_cosim) reaches the physics only through the registry and the model objects;
  it imports no equation module of abs_physics (the reference engine's second copy of the laws is gone).
* The layers the README draws are the folders of harness/ and the layers of the import contract.
* The test suite's own rule: no test module imports another (what several share lives in helpers.py or
  in conftest.py's fixtures), so that a test file can be moved, split or merged without breaking another."""

from __future__ import annotations

import ast
import re
import tomllib
from pathlib import Path

from abs_cosim.build.builder import discover_models, load_slave_class
from abs_physics.model import Model
from abs_physics.registry import MODELS

ROOT = Path(__file__).resolve().parents[1]


HARNESS = ROOT / "harness"


#: what the harness may import from abs_physics: no equations, only checks, parameter sets, the registry,
#: the model base class and the generic helpers over a curve or a table
ALLOWED = {"abs_physics", "abs_physics.errors", "abs_physics.presets", "abs_physics.registry",
           "abs_physics.model", "abs_physics.peak", "abs_physics.tables", "abs_physics.slip"}


def test_every_model_has_its_folder_and_every_folder_its_registration():
    assert sorted(MODELS) == sorted(discover_models())
    for name, physics in MODELS.items():
        assert issubclass(physics, Model) and physics.MODEL == name
        folder = ROOT / "fmu_src" / name
        assert (folder / "README.md").is_file(), f"{name} has no README.md"
        slave = load_slave_class(name)
        assert slave.PHYSICS is physics, f"{name}'s adapter does not use the registered physics"


def test_every_model_declares_a_role_the_design_knows():
    roles = {"driver", "road", "actuator", "vehicle", "tire", "controller", "coordinator", "estimator"}
    assert {m.ROLE for m in MODELS.values()} <= roles
    assert {m.ROLE for m in MODELS.values()} == roles


def _physics_imports(path: Path) -> set[str]:
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module \
                and node.module.split(".")[0] == "abs_physics":
            if node.module == "abs_physics":
                found |= {f"abs_physics.{a.name}" for a in node.names}
            else:
                found.add(node.module)
        elif isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.split(".")[0] == "abs_physics"}
    return found


def test_the_harness_imports_no_equation_module():
    offending = {}
    for path in sorted(HARNESS.rglob("*.py")):
        bad = _physics_imports(path) - ALLOWED
        if bad:
            offending[str(path.relative_to(ROOT))] = sorted(bad)
    assert offending == {}


def test_the_readme_layout_names_the_layers_of_the_contract():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]
    contract = next(c for c in config["contracts"] if c["id"] == "layers")
    layers = [name.strip() for layer in contract["layers"] for name in layer.split("|")]
    folders = sorted(p.name for p in HARNESS.iterdir() if (p / "__init__.py").is_file())
    assert sorted(layers) == folders
    layout = (ROOT / "README.md").read_text().split("## Layout", 1)[1].split("\n## ", 1)[0]
    drawn = re.findall(r"^\s*(\w+)/", layout, re.M)
    for layer in layers:
        assert layer in drawn, f"README Layout does not draw {layer}/"


TESTS = Path(__file__).resolve().parent


def _imported(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return names


def test_no_test_module_imports_another():
    modules = {p.stem for p in TESTS.rglob("test_*.py")}
    assert len(modules) > 40  # the suite itself, not an empty glob
    found = {f"{p.relative_to(TESTS)} imports {name}" for p in sorted(TESTS.rglob("*.py"))
             for name in _imported(p) & modules}
    assert found == set()
