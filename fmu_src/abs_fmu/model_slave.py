"""The one generic adapter: an FMU whose physics is an ``abs_physics`` model object.

An adapter names its ports (``VARIABLES``: FMI's business: units, descriptions, direct
dependencies, input ranges) and its physics class (``PHYSICS``, a ``abs_physics.model.Model``);
everything the model does comes from that object, the same one the reference engine uses:

* parameters: ``PHYSICS.from_values`` checks them (presets and default preset from the class);
* at exitInitializationMode the state starts at ``initial`` / ``initial_discrete`` of the inputs;
* outputs are ``outputs`` of time, state and inputs, computed once per change of any of them
  (AbsSlave keeps them until an input, parameter or the state changes);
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

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        physics = cls.__dict__.get("PHYSICS")
        if physics is not None:  # presets live with the physics; the adapter only declares its ports
            cls.PRESETS, cls.DEFAULT_PRESET = physics.PRESETS, physics.DEFAULT_PRESET
            derivatives.install(cls, physics)  # fmi2GetDirectionalDerivative, if the physics has partials

    def __init__(self, **kwargs):
        self._time = 0.0
        self._x = None  # continuous state
        self._d = None  # discrete state
        super().__init__(**kwargs)

    # ------------------------------------------------------------ the model
    def build_model(self, values):
        return self.PHYSICS.from_values(values)

    def start_experiment(self, start_time):
        self._time = start_time

    def communication_point(self):
        return self._time

    def work(self, model, t, h):
        n = model.substeps(h)
        return n, h / max(1.0, n)

    def initialize_state(self, model):
        u = self.inputs()
        self._x, self._d = list(model.initial(u)), model.initial_discrete(u)

    def current_state(self, model):
        """(x, d) now: the model's own after initialisation, its start state (or zeros) before."""
        if self._initialised:
            return self._x, self._d
        u = self.inputs()
        x = list(model.initial(u)) if self.PRE_INIT_STATE == "initial" else [0.0] * model.n
        return x, model.initial_discrete(u)

    def output_values(self, model):
        # once per change of inputs, parameters or state: AbsSlave keeps what this gives until then
        x, d = self.current_state(model)
        return model.outputs(self._time, x, self._u, d)

    def output_value(self, model, name):
        return self.output_values(model)[name]

    def advance(self, model, t, h):
        self._x = finite_state(list(model.step(t, h, self._x, self._u, self._d)), t, h)
        self._time = t + h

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


def finite_state(x: list, t: float, h: float) -> list:
    """``x``, the continuous state a step over [t, t + h] made, if every value is finite; else
    ParameterError, before the adapter keeps it: a refused step leaves the instance as it was (after
    the ranges are closed, a non-finite state is a model bug, never a result to step on)."""
    total = sum(x)
    if total - total == 0.0:  # all finite (a NaN or an infinity makes the sum one; an overflow looks below)
        return x
    for i, value in enumerate(x):
        if not math.isfinite(value):
            raise ParameterError(f"state x[{i}] after the step over [{t:.17g}, {t + h:.17g}]", value,
                                 "finite values", "the step is refused: the instance is unchanged",
                                 problem="is not finite")
    return x
