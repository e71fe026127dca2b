"""What every ABS controller's physics shares, and what the harness reads about a controller.

A controller (DESIGN section 3: inputs omega, v, Tb_driver; outputs Tb_cmd or valve, slip_ref,
active) is a model whose role is "controller". A sampled one (:class:`Sampled`) keeps its law's
state as the discrete state d, updated by ``sample`` at t0 + k Ts and held in between (zero-order
hold); continuous parts (the bang-bang controller's hydraulic lag and pressure) are its x, stepped
exactly between samples. The FMU adapter (abs_fmu.controller.SampledController) and the reference
engine call the same object.

The class attributes say how a comparison wires a controller into a scenario
(abs_cosim.analysis.controllers.with_controller), so that no list of model names there needs to know them.
"""

from __future__ import annotations

from typing import ClassVar

from .bounds import TS_MAX, TS_MIN
from .errors import require_range
from .model import Model, SampledModel


def require_sample_period(Ts: float) -> float:
    """Ts as a float if it is a sample time a controller can run at, else ParameterError naming the range."""
    return require_range("Ts", Ts, TS_MIN, TS_MAX, why="a controller's sample time")


class Controller(Model):
    """Base of every controller's physics."""

    ROLE = "controller"
    #: the model has an ``R`` parameter: the plant's wheel radius, bound to the car's ``R``
    TAKES_RADIUS: ClassVar[bool] = True
    #: the model has a ``modulating`` parameter (only reduce the driver's demand, as a real ABS)
    HAS_MODULATING: ClassVar[bool] = False
    #: {controller parameter: car parameter} bound to the plant's (a model-based controller)
    BINDS: ClassVar[dict[str, str]] = {}
    #: parameters that switch the control off while the model stays (a controller that models the
    #: brake's hydraulics itself), and what a comparison calls that baseline; {}: "no ABS" is NoABS
    SWITCH_OFF: ClassVar[dict] = {}
    SWITCH_OFF_LABEL: ClassVar[str] = ""


class Sampled(Controller, SampledModel):
    """A controller sampled every ``params.Ts`` with zero-order hold (subclasses: ``params``, ``held``)."""
