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

from .engines.master import CoSimulation, SimulationError  # noqa: E402
from .engines.reference import Reference  # noqa: E402
from .system.results import Result  # noqa: E402
from .engines.simulation import ENGINES, simulate  # noqa: E402
from .system.assembly import System  # noqa: E402

__all__ = ["CoSimulation", "ENGINES", "Reference", "Result", "SimulationError", "System", "simulate", "__version__"]
