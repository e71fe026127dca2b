"""abs-cosim: antilock-braking simulation from FMI 2.0 co-simulation FMUs.

This package (source folder ``harness/``) holds the master side, in layers, each importing only
from those below it (README, Layout; enforced by import-linter): ``fmi`` (FMUs and instances),
``build`` (our FMUs from their sources), ``system`` (scenarios, SSP, the assembled System),
``measure`` (metrics, mu-slip curves, plots), ``engines`` (the one ``simulate``, our master, the
monolithic reference, other importers), ``analysis`` and ``conformance``, ``sweep``, and ``apps``
(command line, demo, report). The physics is ``abs_physics``, one model object per model.

    from abs_cosim import System, simulate
    with System.load("thesis-open-loop") as system:
        result = simulate(system)
    result["car.v"], result.time
"""

import sys
from pathlib import Path as _Path

from ._version import __version__


def _drop_fmu_resources_from_path() -> None:
    """Keep an extracted FMU's copy of the physics package from shadowing the installed one.

    pythonfmu puts each FMU's resources folder first on sys.path, and ours hold a copy of
    ``abs_physics``. A process started by multiprocessing's spawn (a Dask worker) inherits its
    parent's sys.path, so it would import ``abs_physics`` from an extracted FMU (or a build's
    staging folder) and find no model sources next to it. So, before ``abs_physics`` is imported,
    every ``resources`` folder that holds a copy of it leaves the path.
    """
    if "abs_physics" in sys.modules:
        return
    sys.path[:] = [p for p in sys.path if not (_Path(p).name == "resources" and (_Path(p) / "abs_physics").is_dir())]


_drop_fmu_resources_from_path()
import abs_physics  # noqa: E402,F401  (pinned now, from the installed copy: its __init__ costs only errors.py)

# The public names, each imported on first use (PEP 562): ``import abs_cosim`` (and so every
# ``abs-cosim`` command, whose module lives in this package) then costs no numpy, FMPy, scipy or
# matplotlib until something needs them. ``from abs_cosim import System`` works as before.
_EXPORTS = {
    "CoSimulation": ".engines.master",
    "ENGINES": ".engines.simulation",
    "Reference": ".engines.reference",
    "Result": ".system.results",
    "SimulationError": ".engines.master",
    "System": ".system.assembly",
    "simulate": ".engines.simulation",
}

__all__ = ["CoSimulation", "ENGINES", "Reference", "Result", "SimulationError", "System", "simulate", "__version__"]


def __getattr__(name: str):
    """Import a public name's module the first time the name is asked for, and keep the name here."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    from importlib import import_module

    value = getattr(import_module(module, __name__), name)
    globals()[name] = value  # the next lookup is a plain attribute, not this function
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
