"""The one generic adapter: an FMU whose physics is an ``abs_physics`` model object.

An adapter names its ports (``VARIABLES``: FMI's business: units, descriptions, direct
dependencies, input ranges) and its physics class (``PHYSICS``, a ``abs_physics.model.Model``);
everything the model does comes from that object, the same one the reference engine uses:

* parameters: ``PHYSICS.from_values`` checks them (presets and default preset from the class);
* at exitInitializationMode the state starts at ``initial`` / ``initial_discrete`` of the inputs;
* outputs are ``outputs`` of time, state and inputs, computed once per change of any of them;
* doStep is ``step`` over [t, t + h] with the inputs held.

Before exitInitializationMode the outputs use the state the model would start from
(``PRE_INIT_STATE = "initial"``) or zeros (``"zeros"``, what the tires have always reported there).
"""

from __future__ import annotations

import dataclasses
import math

from abs_physics.errors import ParameterError, require_range

from . import derivatives
from .slave import AbsSlave


class ModelSlave(AbsSlave):
    """Base of every adapter whose physics is one model object."""

    PHYSICS: type = None
    PRE_INIT_STATE = "initial"

    #: the adapter's own attributes: an input is an attribute named after its port (AbsSlave), so these
    #: names stay out of the ports' way (Road's input is called x)
    _OWN = ("_time", "_x", "_d", "_outputs", "_input_names")

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        physics = cls.__dict__.get("PHYSICS")
        if physics is not None:  # presets live with the physics; the adapter only declares its ports
            cls.PRESETS, cls.DEFAULT_PRESET = physics.PRESETS, physics.DEFAULT_PRESET
            derivatives.install(cls, physics)  # fmi2GetDirectionalDerivative, if the physics has partials
        clash = [v.name for v in cls.VARIABLES if v.name in cls._OWN]
        if clash:
            raise TypeError(f"{cls.__name__}: port names {clash} are ModelSlave's own attributes")

    def __init__(self, **kwargs):
        self._time = 0.0
        self._x = None  # continuous state
        self._d = None  # discrete state
        self._outputs = None  # the outputs of the current time, state and inputs, once computed
        super().__init__(**kwargs)
        self._input_names = tuple(v.name for v in self.VARIABLES if v.kind == "input")

    # ------------------------------------------------------------ the model
    def inputs(self) -> dict:
        return {name: getattr(self, name) for name in self._input_names}

    def build_model(self, values):
        return self.PHYSICS.from_values(values)

    def start_experiment(self, start_time):
        self._time = start_time
        self._outputs = None

    def communication_point(self):
        return self._time

    def work(self, model, t, h):
        n = model.substeps(h)
        return n, h / max(1.0, n)

    def initialize_state(self, model):
        u = self.inputs()
        self._x, self._d = list(model.initial(u)), model.initial_discrete(u)
        self._outputs = None

    def current_state(self, model):
        """(x, d) now: the model's own after initialisation, its start state (or zeros) before."""
        if self._initialised:
            return self._x, self._d
        u = self.inputs()
        x = list(model.initial(u)) if self.PRE_INIT_STATE == "initial" else [0.0] * model.n
        return x, model.initial_discrete(u)

    def output_value(self, model, name):
        if self._outputs is None or self._outputs[0] is not model:
            x, d = self.current_state(model)
            self._outputs = (model, model.outputs(self._time, x, self.inputs(), d))
        return self._outputs[1][name]

    def advance(self, model, t, h):
        self._x = finite_state(list(model.step(t, h, self._x, self.inputs(), self._d)), t, h)
        self._time = t + h
        self._outputs = None

    # ------------------------------------------------- what invalidates outputs
    def _set_input(self, var, value) -> None:
        super()._set_input(var, value)
        self._outputs = None

    def _set_parameter(self, var, value) -> None:
        super()._set_parameter(var, value)
        self._outputs = None

    # ------------------------------------------------------------- FMU state
    def save_state(self):
        d = dataclasses.asdict(self._d) if dataclasses.is_dataclass(self._d) else self._d
        return {"x": None if self._x is None else [float(v) for v in self._x], "d": d, "time": self._time}

    def load_state(self, state):
        x = state["x"]
        if x is not None:  # a state with NaN or inf in it is not one the model can be in
            x = [require_range(f"state x[{i}]", value) for i, value in enumerate(x)]
        self._x, self._time = x, require_range("state time", state["time"])
        d = state["d"]
        if d is not None and self._initialised:
            template = self._built_model().initial_discrete(self.inputs())
            if dataclasses.is_dataclass(template):
                d = type(template)(**d)
        self._d = d
        self._outputs = None


def finite_state(x: list, t: float, h: float) -> list:
    """``x``, the continuous state a step over [t, t + h] made, if every value is finite; else
    ParameterError, before the adapter keeps it: a refused step leaves the instance as it was (after
    the ranges are closed, a non-finite state is a model bug, never a result to step on)."""
    for i, value in enumerate(x):
        if not math.isfinite(value):
            raise ParameterError(f"state x[{i}] after the step over [{t:.17g}, {t + h:.17g}]", value,
                                 "finite values", "the step is refused: the instance is unchanged",
                                 problem="is not finite")
    return x
