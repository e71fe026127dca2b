"""Shared fixtures: the FMUs are built once per test session (idempotent, so cheap when current)."""

from __future__ import annotations

import numpy_cpu  # noqa: F401  (first: numpy without its CPU-dependent AVX-512 paths)

import pytest  # noqa: E402

from abs_cosim.build.builder import DEFAULT_DEST, build_all  # noqa: E402
from abs_cosim.fmi.fmu import Fmu  # noqa: E402
from abs_physics.registry import MODELS, by_role  # noqa: E402


#: the tires with a steady braking curve of their physics (mu-slip's tires; the slip table's curve is its table)
TIRE_MODELS = tuple(m for m in by_role("tire") if MODELS[m].CURVE_NAME)
CONTROLLER_MODELS = by_role("controller")
ALL_MODELS = tuple(MODELS)


@pytest.fixture(scope="session")
def built_fmus():
    """{model identifier: path} of every FMU, built into dist/."""
    return {r.model: r.path for r in build_all(DEFAULT_DEST, echo=None)}


@pytest.fixture(scope="session")
def fmus(built_fmus):
    """{model identifier: Fmu}, each extracted once for the session."""
    opened = {name: Fmu(path) for name, path in built_fmus.items()}
    yield opened
    for fmu in opened.values():
        fmu.close()


@pytest.fixture
def instance(fmus):
    """Factory: a fresh instance of a model, freed after the test."""
    made = []

    def make(model: str, name: str = "tire"):
        inst = fmus[model].instantiate(name)
        made.append(inst)
        return inst

    yield make
    for inst in made:
        inst.free()


@pytest.fixture
def fake_report_repo(tmp_path, monkeypatch):
    """Factory for the report's tests: a repository of small generator scripts and docs pages under
    tmp_path/clone (``files`` maps relative paths to text or bytes), made the report's REPO_ROOT,
    with ``parts`` as its PARTS (and ``names`` as its NAMES, when given)."""
    from abs_cosim.apps import report

    def make(files: dict, parts: tuple, names: tuple | None = None):
        root = tmp_path / "clone"
        for d in ("studies", "benchmarks", "docs/figures"):
            (root / d).mkdir(parents=True, exist_ok=True)
        for rel, content in files.items():
            path = root / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            (path.write_bytes if isinstance(content, bytes) else path.write_text)(content)
        monkeypatch.setattr(report, "REPO_ROOT", root)
        monkeypatch.setattr(report, "PARTS", parts)
        if names is not None:
            monkeypatch.setattr(report, "NAMES", names)
        return root

    return make
