"""The physics of one model as one object, shared by its FMU adapter and the reference engine.

A model's equations stay plain functions in its own module (``lugre_lumped.z_step``,
``quarter_car.step``, ...). Its :class:`Model` subclass, defined beside them, bundles the
validated parameters and says, once, how those functions make the model:

* ``from_values``  every parameter checked (ParameterError naming it); presets already applied
* ``initial`` / ``initial_discrete``  the continuous and discrete state at the start, from the inputs
* ``outputs``      every output from time, state and inputs
* ``step``         the state after a step h with the inputs held: what the FMU does (exact where it can)
* ``derivatives``, ``events``, ``breakpoints``  what the reference engine integrates with Radau
* ``sample``       the discrete update at t0 + k Ts (controllers, ``sample_period``)
* ``partials``     optional: the outputs' partial derivatives with respect to the inputs they depend
                   on directly (fmi2GetDirectionalDerivative, the master's loop Newton step); None
                   where a model has none, and then its FMU says providesDirectionalDerivative="false"

A model object is immutable: states are passed in and returned, never kept, so the FMU adapter
(one instance, one state) and the reference engine (one state vector for the whole system) each
hold them their own way. ``u`` is a mapping port name -> value of the model's inputs; ``x`` a
sequence of floats (a list in the FMU, a numpy view in the reference); ``d`` the discrete state
(None, or a small immutable value such as a dataclass).

The one registration of a model is ``registry.MODELS``.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any, Callable, ClassVar, Mapping

from .bounds import check_parameters
from .errors import require_choice

Inputs = Mapping[str, Any]

#: the most internal iterations (sub-steps, samples) one FMU step may take: a bound no legal use
#: reaches (QuarterCar: 1000 s in one doStep; a controller at Ts = 1 ms: 1000 s) and that keeps a
#: hostile step size from hanging the host (issue 11)
MAX_SUBSTEPS = 1_000_000


@dataclass(frozen=True)
class Event:
    """A zero crossing of ``fn(t, x, u, d)`` in ``direction`` (-1 falling, +1 rising, 0 both) where the
    reference engine stops, calls ``on(t, x, u, d) -> (x, d)`` and restarts (modes, table breakpoints)."""

    name: str
    fn: Callable
    direction: int
    on: Callable


def unchanged(t, x, u, d):
    """The ``on`` of an event that only restarts the integration (a kink, not a mode change)."""
    return x, d


class Model:
    """Base of every model's physics. Subclasses set the class attributes and override what they have."""

    #: the FMU model identifier: the registry key and the adapter folder's name
    MODEL: ClassVar[str] = ""
    #: "driver", "road", "actuator", "vehicle", "tire" or "controller" (DESIGN section 3)
    ROLE: ClassVar[str] = ""
    #: preset name -> {parameter: value}; DEFAULT_PRESET names the one a fresh FMU uses
    PRESETS: ClassVar[dict[str, dict]] = {}
    DEFAULT_PRESET: ClassVar[str | None] = None
    #: the model's own parameters that no preset sets, at the values a fresh FMU gives them
    DEFAULTS: ClassVar[dict] = {}

    #: number of continuous states (the reference integrates them; the FMU steps them)
    n: int = 0
    #: discrete updates at t0 + k sample_period (controllers); None: none
    sample_period: float | None = None

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        own = cls.__dict__.get("from_values")
        if isinstance(own, classmethod):
            cls.from_values = classmethod(_in_bounds_first(own.__func__))

    @classmethod
    def default_values(cls, preset: str | None = None) -> dict:
        """The parameters a preset (default: the default one) and ``DEFAULTS`` give, as a fresh FMU has them."""
        values = {}
        if cls.PRESETS:
            name = cls.DEFAULT_PRESET if preset is None else preset
            values.update(cls.PRESETS[require_choice("preset", name, tuple(cls.PRESETS))])
        values.update(cls.DEFAULTS)
        return values

    @classmethod
    def from_values(cls, values: dict) -> "Model":
        """The model for the effective parameter values; ParameterError naming a refused one. Every
        model's checks its values against ``bounds.PARAMETERS`` first (unless called with
        ``check=False``, as curve fitting does), then its own relations."""
        raise NotImplementedError

    def initial(self, u: Inputs) -> list[float]:
        """The continuous state at the start time, from the start inputs."""
        return [0.0] * self.n

    def initial_discrete(self, u: Inputs):
        """The discrete state at the start time (None: the model has none)."""
        return None

    def outputs(self, t: float, x, u: Inputs, d=None) -> dict:
        """Every output at time t."""
        raise NotImplementedError

    def derivatives(self, t: float, x, u: Inputs, d=None) -> list[float]:
        """dx/dt (the reference engine's right-hand side)."""
        return [0.0] * self.n

    def step(self, t: float, h: float, x, u: Inputs, d=None) -> list[float]:
        """The continuous state at t + h with the inputs held over the step (the FMU's doStep)."""
        return list(x)

    def substeps(self, h: float) -> float:
        """How many internal iterations ``step`` takes over h (a float: h may be absurd)."""
        return 1.0

    def sample(self, t: float, x, u: Inputs, d):
        """The discrete state after a sample at time t (only models with a sample_period)."""
        return d

    #: optional hook ``partials(t, x, u, d=None, outputs=None) -> {output: {input: d output / d input}}``
    #: at this time, state and inputs, for every direct dependency its FMU declares (state and parameters
    #: held), from the model's own equations; ``outputs``: ``outputs(t, x, u, d)`` if the caller has them
    #: (the FMU has: a partial that equals an output reuses it). None: the model does not provide them
    #: (the master falls back to finite differences)
    partials: ClassVar[Callable | None] = None

    def events(self) -> list[Event]:
        """Zero crossings the reference engine must stop at."""
        return []

    def breakpoints(self) -> list[float]:
        """Times where an output is not smooth in t (the reference restarts its integration there)."""
        return []


class SampledModel(Model):
    """A model sampled every ``params.Ts`` with zero-order hold: a controller (``controller.Sampled``), a friction
    estimator (``friction_estimator.FrictionEstimator``). Subclasses give ``params`` and ``held``."""

    @property
    def sample_period(self) -> float:
        return self.params.Ts

    def outputs(self, t, x, u, d=None):
        """The held outputs; before the start state is known (d None) those of the start state."""
        return self.held(x, u, self.initial_discrete(u) if d is None else d)

    def held(self, x, u, d) -> dict:
        """Every output from the continuous state x, the inputs and the held discrete state d."""
        raise NotImplementedError


def _in_bounds_first(from_values):
    """``from_values`` that first refuses a value outside its name's physical range (bounds.py), so that
    every engine refuses what the FMUs refuse when the parameter is set."""
    @functools.wraps(from_values)
    def checked(cls, values, *args, **kwargs):
        if kwargs.get("check", True):
            check_parameters(values)
        return from_values(cls, values, *args, **kwargs)
    return checked
