"""The test suite's own rule: no test module imports another (what several share lives in helpers.py or
in conftest.py's fixtures), so that a test file can be moved, split or merged without breaking another."""

import ast
from pathlib import Path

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
