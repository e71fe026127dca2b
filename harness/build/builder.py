"""Build every FMU under fmu_src/ into dist/: pythonfmu, then make each one conformant.

    python build_fmu.py [--dest DIR] [--force] [MODEL ...]     (or: abs-cosim build ...)

For each model folder ``fmu_src/<Model>/<Model>.py`` it

1. lets pythonfmu package the slave with the shared packages ``abs_physics``
   (physics) and ``abs_fmu`` (FMI glue) as resources;
2. completes modelDescription.xml from the slave's variable table (units,
   ModelStructure with real dependencies, InitialUnknowns, reproducible GUID;
   see ``model_description``);
3. compiles the shim (``fmu_src/abs_fmu/shim``) as the FMU's binary, with the
   completed modelDescription's variable table compiled in (``model_table``) and
   pythonfmu's library beside it, so errors reach the importer as fmi2Error;
4. records the Python environment it runs in (``resources/python-environment.txt``:
   this interpreter's executable and its shared libpython): a host that runs no
   Python (a C importer, a C++ co-simulation tool) gets that environment, whatever
   its PATH; a Python host (FMPy, libcosimpy) uses its own interpreter;
5. writes the archive reproducibly (sorted entries, fixed timestamps).

An FMU therefore needs the environment it was built with to exist on the machine
that runs it (with numpy, the one dependency of the physics). To retarget FMUs to
another environment, run ``python build_fmu.py --force`` with that environment's
Python.

The build is idempotent: an FMU whose recorded source digest matches the
sources is left alone ("up to date"); ``--force`` rebuilds it, byte for byte
the same.
"""

from __future__ import annotations

import argparse
import functools
import hashlib
import importlib.util
import json
import os
import shutil
import subprocess
import sys
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path

import abs_physics
import numpy as np

from .._version import __version__
from . import model_description, model_table

FMU_SRC = Path(abs_physics.__file__).resolve().parents[1]
REPO_ROOT = FMU_SRC.parent
DEFAULT_DEST = REPO_ROOT / "dist"
SHARED_PACKAGES = ("abs_physics", "abs_fmu")
SHIM_DIR = FMU_SRC / "abs_fmu" / "shim"  # every .c in it is one part of the FMU binary (shim.h says which)
PLATFORM = "linux64"
_ZIP_TIME = (1980, 1, 1, 0, 0, 0)


class BuildError(RuntimeError):
    """The build cannot proceed; the message says why and what to do."""


@dataclass
class BuildResult:
    model: str
    path: Path
    status: str  # "built" or "up to date"
    digest: str


def discover_models(src: Path = FMU_SRC) -> list[str]:
    """Model identifiers: the folders of fmu_src that hold <Model>/<Model>.py."""
    if not src.is_dir():
        raise BuildError(f"FMU sources not found at {src}: install abs-cosim from a clone (pip install -e .)")
    return sorted(d.name for d in src.iterdir() if (d / f"{d.name}.py").is_file())


def _source_files(model: str, src: Path = FMU_SRC) -> list[Path]:
    files = [p for p in (src / model).rglob("*") if p.is_file() and "__pycache__" not in p.parts]
    for package in SHARED_PACKAGES:
        files += [p for p in (FMU_SRC / package).rglob("*")
                  if p.is_file() and "__pycache__" not in p.parts and p.suffix in (".py", ".c", ".h", ".md")]
    here = Path(__file__).resolve().parent
    files += [p for p in here.glob("*.py")]  # the build layer: what makes an FMU out of its sources
    return sorted(set(files))


def _label(path: Path, src: Path) -> str:
    """A file's name relative to the repository (or to its model folder's parent)."""
    for base in (REPO_ROOT, Path(src).parent):
        try:
            return str(path.relative_to(base))
        except ValueError:
            continue
    return path.name


def libpython_path() -> Path | None:
    """This interpreter's shared libpython, or None if it is linked statically and none is installed."""
    import ctypes.util
    import sysconfig

    names = [sysconfig.get_config_var(k) for k in ("INSTSONAME", "LDLIBRARY")]
    dirs = [sysconfig.get_config_var(k) for k in ("LIBDIR", "LIBPL")] + [sys.base_prefix + "/lib"]
    for d in filter(None, dirs):
        for name in filter(None, names):
            if name.endswith(".so") or ".so." in name:
                candidate = Path(d) / name
                if candidate.is_file():
                    return candidate.resolve()
    # A statically linked python (Debian's) has the same ABI as its distribution's libpython.
    found = ctypes.util.find_library(f"python{sys.version_info[0]}.{sys.version_info[1]}")
    if found:
        for d in ("/usr/lib/x86_64-linux-gnu", "/usr/lib64", "/usr/lib", "/lib/x86_64-linux-gnu"):
            if (Path(d) / found).is_file():
                return (Path(d) / found).resolve()
    return None


def environment_executable(executable: str | None = None) -> Path:
    """The environment's interpreter, spelled one way whichever name started it.

    A virtual environment's ``bin/python``, ``bin/python3`` and ``bin/python3.11`` are one
    interpreter: the first of python3, python, pythonX.Y in the same folder that resolves to the
    same file is the spelling (so one environment records, and builds, one set of FMUs). The
    symlink itself is not resolved, on purpose: a virtual environment is found through its
    ``bin/python`` (next to pyvenv.cfg), not through the base interpreter it links to.
    """
    exe = Path(executable or sys.executable).absolute()
    real = exe.resolve()
    for name in ("python3", "python", f"python{sys.version_info[0]}.{sys.version_info[1]}"):
        candidate = exe.parent / name
        if candidate.is_file() and candidate.resolve() == real:
            return candidate
    return exe


def python_environment() -> dict[str, str]:
    """What resources/python-environment.txt records: the environment a Python-less host loads
    (``executable``: see environment_executable)."""
    lib = libpython_path()
    return {"executable": str(environment_executable()), "libpython": str(lib) if lib else "",
            "version": sys.version.split()[0], "prefix": sys.prefix}


def python_environment_text(env: dict[str, str]) -> bytes:
    lines = ["# The Python environment this FMU was built with (abs-cosim build).",
             "# A host process that runs no Python loads `libpython` and starts the interpreter as",
             "# `executable` would (its site-packages supply numpy); a Python host uses its own.",
             "# To target another environment, rebuild: python build_fmu.py --force"]
    if not env["libpython"]:
        lines.append("# This Python has no shared libpython: the FMU runs in Python hosts only.")
    lines += [f"{k}={v}" for k, v in env.items()]
    return ("\n".join(lines) + "\n").encode()


def source_digest(model: str, src: Path = FMU_SRC) -> str:
    """SHA-256 over everything that goes into the FMU, the tool versions and the Python environment."""
    import pythonfmu

    h = hashlib.sha256()
    for path in _source_files(model, src):
        h.update(_label(path, src).encode())
        h.update(path.read_bytes())
    h.update(f"pythonfmu {pythonfmu.__version__}; python {sys.version_info[:2]}; {PLATFORM}".encode())
    h.update(python_environment_text(python_environment()))
    return h.hexdigest()


def read_build_info(fmu: Path) -> dict:
    """The build-info.json recorded in an FMU, or {} if it has none."""
    try:
        with zipfile.ZipFile(fmu) as z:
            return json.loads(z.read("resources/build-info.json"))
    except (OSError, KeyError, zipfile.BadZipFile, json.JSONDecodeError):
        return {}


@functools.lru_cache(maxsize=None)
def load_slave_class(model: str, src: Path = FMU_SRC):
    """Import <src>/<model>/<model>.py (default fmu_src) and return its slave class."""
    spec = importlib.util.spec_from_file_location(f"_abs_cosim_model_{model}", Path(src) / model / f"{model}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return getattr(module, model)


def compile_shim(out: Path, model: str, guid: str, table: Path) -> None:
    """Compile the FMI shim into ``out`` with gcc and FMPy's FMI 2.0 headers, for the FMU ``model`` whose
    modelDescription has ``guid`` and whose variables ``table`` lists (the header ``model_table.header``
    writes): the binary knows which FMU it is (MODEL_IDENTIFIER, MODEL_GUID) and what it holds."""
    import fmpy

    cc = os.environ.get("CC") or shutil.which("gcc") or shutil.which("cc")
    if not cc:
        raise BuildError(f"no C compiler (gcc) found: the FMU binaries are compiled from {SHIM_DIR}/*.c")
    headers = Path(fmpy.__file__).parent / "c-code"
    cmd = [cc, "-shared", "-fPIC", "-O2", "-std=c11", "-Wall", "-Wextra", f"-I{headers}",
           f'-DMODEL_IDENTIFIER="{model}"', f'-DMODEL_GUID="{guid}"', "-include", str(table),
           *map(str, sorted(SHIM_DIR.glob("*.c"))), "-o", str(out), "-ldl", "-lpthread"]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        raise BuildError(f"compiling the FMU shim failed:\n{done.stderr.strip()}")


def _pythonfmu_library() -> Path:
    import pythonfmu

    lib = Path(pythonfmu.__file__).parent / "resources" / "binaries" / PLATFORM / "libpythonfmu-export.so"
    if not lib.is_file():
        raise BuildError(f"pythonfmu has no {PLATFORM} binary at {lib}")
    return lib


def _write_entry(z: zipfile.ZipFile, name: str, data: bytes, executable: bool = False) -> None:
    info = zipfile.ZipInfo(name, date_time=_ZIP_TIME)
    info.compress_type = zipfile.ZIP_DEFLATED
    info.external_attr = (0o755 if executable else 0o644) << 16
    z.writestr(info, data)


def _write_archive(path: Path, entries: dict[str, bytes], binaries: dict[str, bytes]) -> None:
    with zipfile.ZipFile(path, "w") as out:
        for name in sorted(entries):
            _write_entry(out, name, entries[name])
        for name in sorted(binaries):
            _write_entry(out, name, binaries[name], executable=True)


def _documentation(fmu: Path, readme: Path, parameters: dict | None = None) -> bytes:
    """documentation/index.html for the FMU at ``fmu`` (see documentation_html); ``parameters``: the
    start values the page's experiment sets (the slave's EXAMPLE_PARAMETERS), so that it shows what
    the model does where its defaults do nothing (a constant road, an actuator without lag)."""
    from fmpy import read_model_description

    from . import documentation as doc
    from .exercise import exercise_for

    md = read_model_description(str(fmu))
    exercise = exercise_for(fmu)
    units = {v.name: v.unit or (v.declaredType.unit if v.declaredType is not None else None)
             for v in md.modelVariables}
    types = {v.name: v.type for v in md.modelVariables}
    names = [v.name for v in md.modelVariables if v.causality == "output"]  # every one: valves, phases too
    radius = next((float(v.start) for v in md.modelVariables if v.name == "R" and v.causality == "parameter"),
                  None)
    plot, failure, shown = None, None, ()
    try:
        result = doc.simulate_default_experiment(fmu, exercise, names, parameters)
    except Exception as err:  # a model that fails on purpose (the tests' FaultyDriver) still builds;
        failure = str(err)     # its page says so, and `abs-cosim validate` fails its documentation
    else:
        time = np.asarray(result["time"])
        every_input = {r.name: np.asarray([r.at(t, exercise.start_time) for t in time]) for r in exercise.inputs}
        inputs = {name: y for name, y in every_input.items() if any(r.name == name and r.slope for r in exercise.inputs)}
        outputs = {name: np.asarray(result[name], dtype=float) for name in names}
        slip = doc.braking_slip_panel(every_input, outputs, radius) if radius else {}
        plot = doc.default_experiment_plot(time, inputs, outputs, units, f"{exercise.model}: default experiment",
                                           slip=slip, types=types)
        shown = tuple(f"input {n}" for n in inputs) + tuple(k for k in slip if k not in outputs) + tuple(outputs)
    environment = dict(line.split("=", 1) for line in python_environment_text(python_environment()).decode()
                       .splitlines() if "=" in line and not line.startswith("#"))
    text = readme.read_text() if readme.is_file() else f"# {exercise.model}\n"
    return doc.index_html(md, text, plot, exercise, environment, failure, shown, parameters)


def build_model(model: str, dest: Path = DEFAULT_DEST, force: bool = False, src: Path = FMU_SRC) -> BuildResult:
    """Build one model into dest/<model>.fmu (skipped when up to date unless ``force``).

    ``src`` is the folder holding <model>/<model>.py: fmu_src, or another one for a model of
    your own written on abs_fmu's base classes (the tests build one that fails on purpose).
    """
    from pythonfmu import __version__ as pythonfmu_version
    from pythonfmu.builder import FmuBuilder

    if sys.platform != "linux":
        raise BuildError("building the FMUs is supported on Linux (linux64) only")
    dest = Path(dest)
    target = dest / f"{model}.fmu"
    src = Path(src)
    digest = source_digest(model, src)
    if not force and target.is_file() and read_build_info(target).get("digest") == digest:
        return BuildResult(model, target, "up to date", digest)

    slave = load_slave_class(model, src)
    dest.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f"abs_cosim_{model}_") as tmp:
        tmp = Path(tmp)
        raw = FmuBuilder.build_FMU(src / model / f"{model}.py", dest=tmp,
                                   project_files=[FMU_SRC / p for p in SHARED_PACKAGES])
        guid = model_description.guid_for(digest)
        with zipfile.ZipFile(raw) as z:
            entries = {n: z.read(n) for n in z.namelist()
                       if not n.startswith("binaries/") and n != "modelDescription.xml"}
            xml = model_description.complete(
                z.read("modelDescription.xml"), slave.VARIABLES, guid=guid,
                generation_tool=f"abs-cosim {__version__} (PythonFMU {pythonfmu_version})",
                description=getattr(slave, "description", None),
                provides_directional_derivative=getattr(slave, "PROVIDES_DIRECTIONAL_DERIVATIVE", False))
        entries["modelDescription.xml"] = xml
        # the binary's variable table is the completed XML's: what an importer reads is what it checks
        table = tmp / "model_table.h"
        table.write_text(model_table.header(xml))
        shim = tmp / "shim.so"
        compile_shim(shim, model, guid, table)
        for doc in sorted((src / model).glob("*.md")):
            entries[f"documentation/{doc.name}"] = doc.read_bytes()
        info = {"model": model, "digest": digest, "abs_cosim": __version__, "pythonfmu": pythonfmu_version,
                "python": sys.version.split()[0], "platform": PLATFORM}
        entries["resources/build-info.json"] = json.dumps(info, indent=2, sort_keys=True).encode()
        entries["resources/python-environment.txt"] = python_environment_text(python_environment())
        for name, data in getattr(slave, "resource_files", dict)().items():  # e.g. a controller's lambda* tables
            entries[f"resources/{name}"] = data
        slopes = getattr(slave, "EXAMPLE_INPUTS", {})
        entries["resources/example-inputs.json"] = json.dumps(
            {"about": "input slopes [unit/s] from the start values: the conformance checks' experiment",
             "slopes": slopes}, indent=2, sort_keys=True).encode()
        binaries = {f"binaries/{PLATFORM}/{model}.so": shim.read_bytes(),
                    f"binaries/{PLATFORM}/{model}-pythonfmu.so": _pythonfmu_library().read_bytes()}
        partial = target.with_suffix(".fmu.part")
        _write_archive(partial, entries, binaries)
        # the documentation's plot is the built FMU's own default experiment
        entries["documentation/index.html"] = _documentation(partial, src / model / "README.md",
                                                             getattr(slave, "EXAMPLE_PARAMETERS", {}))
        _write_archive(partial, entries, binaries)
        partial.replace(target)  # atomic: a reader never sees a half-written FMU
    return BuildResult(model, target, "built", digest)


def build_all(dest: Path = DEFAULT_DEST, force: bool = False, models=None, echo=print) -> list[BuildResult]:
    """Build the given models (default: all under fmu_src) and report each."""
    known = discover_models()
    models = list(models) if models else known
    unknown = [m for m in models if m not in known]
    if unknown:
        raise BuildError(f"unknown model {', '.join(unknown)}: allowed {', '.join(known)}")
    results = []
    for i, model in enumerate(models, 1):
        result = build_model(model, dest, force)
        if echo:
            echo(f"[{i}/{len(models)}] {model}: {result.status} -> {result.path}")
        results.append(result)
    return results


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("models", nargs="*", metavar="MODEL", help="model identifiers (default: all)")
    parser.add_argument("--dest", type=Path, default=DEFAULT_DEST, help="output folder (default: dist/)")
    parser.add_argument("--force", action="store_true", help="rebuild even if up to date")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="build_fmu.py", description=__doc__.splitlines()[0])
    add_arguments(parser)
    args = parser.parse_args(argv)
    try:
        build_all(args.dest, args.force, args.models)
    except BuildError as err:
        print(f"build_fmu: error: {err}", file=sys.stderr)
        return 2
    return 0
