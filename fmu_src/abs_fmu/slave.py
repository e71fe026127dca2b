"""The FMI glue every abs-cosim FMU shares: a pythonfmu slave driven by a variable table.

A model declares its interface once, as a tuple of :class:`Var` (name, role,
type, start, unit, description, direct dependencies), and implements four
hooks: ``build_model`` (validate the parameters, return what the physics
needs), ``initialize_state``, ``advance`` (one communication step) and
``output_value``. This base class maps them onto FMI 2.0:

* inputs are range-checked when set; outputs are computed when read, from the
  current inputs and state, so the direct feedthrough declared in
  ModelStructure is real;
* parameters are "fixed": settable until exitInitializationMode. A ``preset``
  string parameter (where a model has presets) selects a named set; parameters
  left at their default start value take the preset's value, parameters the
  user changed keep theirs;
* user mistakes are logged with status fmi2Error and a one-line message naming
  the variable, its value and the allowed range. The FMU's binary (the shim in
  ``shim/``) then returns fmi2Error from that FMI call. No Python exception
  escapes: pythonfmu would turn it into fmi2Fatal;
* time arguments no step can have are refused the same way, and change nothing: a startTime
  that is not finite and >= 0, a doStep whose t is not finite, >= 0 and where the previous step
  ended, whose h is not finite and > 0, or that would take more than MAX_SUBSTEPS internal
  steps (``work``: sub-steps, samples), so that no argument can hang the host;
* the FMU state (for fmi2Get/SetFMUstate and serialisation) is the parameter and
  input values plus the model's internal state, as plain JSON-able data.

Messages must not rely on printf formatting: '%' is escaped (FMI 2.0 passes
log messages as format strings).
"""

from __future__ import annotations

import copy
import math
import sys
from dataclasses import dataclass
from functools import partial
from typing import Any

from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real, String
from pythonfmu.enums import Fmi2Status

from abs_physics.errors import ParameterError, require_choice, require_range
from abs_physics.model import MAX_SUBSTEPS
from abs_physics.presets import apply_preset

from . import __version__

#: one reference to the globals of every execution of a model file (see AbsSlave.__init_subclass__)
_MODEL_FILE_GLOBALS: list[dict] = []

#: how far a communication point may be from where the previous step ended, relative to
#: max(1, |t|): host rounding (t0 + n h, nanosecond grids), not a skipped or repeated step
STEP_TIME_TOLERANCE = 1e-9

_TYPES = {"Real": Real, "Integer": Integer, "Boolean": Boolean, "String": String}
_KINDS = ("input", "output", "parameter", "local")


@dataclass(frozen=True)
class Var:
    """One FMI variable of a model.

    kind    : "input", "output", "parameter" or "local"
    depends : for outputs, the inputs it depends on directly within a step
              (ModelStructure/Outputs); () for none, e.g. a state
    initial_depends : inputs it reads at initialisation if they differ from
              ``depends`` (ModelStructure/InitialUnknowns; parameters are added)
    lo, hi  : for inputs, the allowed range checked when the input is set
    choices : for inputs, the allowed values checked when the input is set (an Integer's states)
    """

    name: str
    kind: str
    type: str = "Real"
    start: Any = None
    unit: str | None = None
    description: str = ""
    depends: tuple[str, ...] | None = None
    initial_depends: tuple[str, ...] | None = None
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    choices: tuple | None = None

    def __post_init__(self):
        if self.kind not in _KINDS or self.type not in _TYPES:
            raise ValueError(f"bad variable declaration {self}")
        if self.kind == "output" and self.depends is None:
            raise ValueError(f"output {self.name} must declare its direct dependencies")

    @property
    def init_depends(self) -> tuple[str, ...]:
        return self.depends if self.initial_depends is None else self.initial_depends


class AbsSlave(Fmi2Slave):
    """Base of every abs-cosim slave; subclasses set VARIABLES and the four hooks."""

    VARIABLES: tuple[Var, ...] = ()
    #: preset name -> {parameter: value}; empty if the model has no presets
    PRESETS: dict[str, dict] = {}
    DEFAULT_PRESET: str | None = None
    #: input name -> slope per second: the ramps from the inputs' start values that exercise
    #: the model over its default experiment in the conformance checks (cross-check *_in.csv,
    #: C host, documentation plot); inputs not listed stay at their start values
    EXAMPLE_INPUTS: dict[str, float] = {}

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        # pythonfmu 0.6 executes the model file again at every instantiation and then DECREFs the module
        # dict it only borrowed (PySlaveInstance.cpp findClass; docs/dev/issue-11-findings.md section 2).
        # The functions a file defines each hold a reference to that dict and leak with their class, which
        # has always hidden the missing reference; an adapter that defines no function of its own (its
        # physics is a model object) would let the dict be freed after a few instantiations and crash the
        # host in the garbage collector. The class statement runs in the file's code: keep its globals.
        frame = sys._getframe(1)
        while frame is not None and frame.f_code.co_name != "<module>":  # past ABCMeta.__new__, super() hooks
            frame = frame.f_back
        if frame is not None:
            _MODEL_FILE_GLOBALS.append(frame.f_globals)

    author = "abs-cosim developers"
    license = "MIT"
    version = __version__

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._raw: dict[str, Any] = {}
        self._model = None
        self._initialised = False
        for var in self.VARIABLES:
            self._register(var)

    # ----------------------------------------------------------------- hooks
    def build_model(self, values: dict) -> Any:
        """Validate the effective parameter values; return what ``advance`` needs."""
        raise NotImplementedError

    def initialize_state(self, model) -> None:
        """Set the internal state at the end of initialisation (inputs are known)."""

    def advance(self, model, t: float, h: float) -> None:
        """Advance the internal state over [t, t+h] with the inputs held."""

    def output_value(self, model, name: str):
        """Value of output ``name`` from the current inputs and state."""
        raise NotImplementedError

    def save_state(self) -> dict:
        """Internal state as JSON-able data (lists, floats)."""
        return {}

    def load_state(self, state: dict) -> None:
        """Restore what ``save_state`` returned."""

    # ------------------------------------------------------------ variables
    def _register(self, var: Var) -> None:
        kind = _TYPES[var.type]
        common = dict(description=var.description or None)
        if var.kind == "output":
            fmi_var = kind(var.name, causality=Fmi2Causality.output,
                           variability=_variability(var), getter=partial(self._get_output, var.name),
                           setter=partial(self._refuse, var.name, "an output"), **common)
        elif var.kind == "local":
            fmi_var = kind(var.name, causality=Fmi2Causality.local,
                           variability=_variability(var), getter=partial(self._get_output, var.name),
                           setter=partial(self._refuse, var.name, "a local variable"), **common)
        elif var.kind == "input":
            setattr(self, var.name, var.start)
            fmi_var = kind(var.name, causality=Fmi2Causality.input, variability=_variability(var),
                           getter=partial(getattr, self, var.name),
                           setter=partial(self._set_input, var), **common)
        else:
            self._raw[var.name] = var.start
            fmi_var = kind(var.name, causality=Fmi2Causality.parameter,
                           variability=Fmi2Variability.fixed,
                           getter=partial(self._get_parameter, var.name),
                           setter=partial(self._set_parameter, var), **common)
        self.register_variable(fmi_var)

    def _set_input(self, var: Var, value) -> None:
        try:
            if var.type == "Real":
                value = require_range(var.name, value, var.lo, var.hi, lo_open=var.lo_open)
            if var.choices is not None:
                require_choice(var.name, value, var.choices)
            setattr(self, var.name, value)
        except ParameterError as err:
            self._error(str(err))

    def _set_parameter(self, var: Var, value) -> None:
        if self._initialised:
            self._error(f"{var.name} is a fixed parameter: it can only be set before "
                        f"exitInitializationMode (value {value!r} ignored)")
            return
        if var.name == "preset":
            try:
                require_choice("preset", value, tuple(self.PRESETS))
            except ParameterError as err:
                self._error(str(err))
                return
        self._raw[var.name] = value
        self._model = None

    def _get_parameter(self, name: str):
        return self.effective_parameters()[name]

    def _get_output(self, name: str):
        try:
            return self.output_value(self._built_model(), name)
        except Exception as err:  # a user mistake or a bug: report it, never raise into C
            self._report(err)
            return math.nan

    def _refuse(self, name: str, what: str, value) -> None:
        self._error(f"{name} is {what} and cannot be set (value {value!r} ignored)")

    def effective_parameters(self) -> dict:
        """Parameter values after applying the preset to those left at their default."""
        if not self.PRESETS:
            return dict(self._raw)
        return apply_preset(self._raw, self.PRESETS, self.DEFAULT_PRESET)

    def _built_model(self):
        if self._model is None:
            self._model = self.build_model(self.effective_parameters())
        return self._model

    # --------------------------------------------------------- FMI functions
    def exit_initialization_mode(self):
        try:
            self.initialize_state(self._built_model())
            self._initialised = True
        except Exception as err:
            self._report(err)

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        """Refuse a start time, stop time or tolerance no experiment can have; keep the previous ones."""
        try:
            start = require_range("startTime", start_time, 0.0, None)
            if stop_time is not None:
                require_range("stopTime", stop_time, start, None, why="at least startTime")
            if tolerance is not None:
                require_range("tolerance", tolerance, 0.0, None, lo_open=True)
        except ParameterError as err:
            self._error(f"fmi2SetupExperiment refused: {err}")
            return
        self.start_experiment(start)

    def start_experiment(self, start_time: float) -> None:
        """Hook: the experiment starts at ``start_time`` (checked: finite, >= 0)."""

    def communication_point(self) -> float | None:
        """Hook: the currentCommunicationPoint the next doStep must have (None: any)."""
        return None

    def work(self, model, t: float, h: float) -> tuple[float, float]:
        """Hook: (internal iterations ``advance(model, t, h)`` takes, the time each covers [s])."""
        return 1.0, h

    def do_step(self, current_time: float, step_size: float) -> bool:
        try:
            self._check_step(current_time, step_size)
            model = self._built_model()
            if not self._initialised:
                raise ParameterError("state", "not initialised", "exitInitializationMode to succeed first")
            self._check_time(current_time)
            self._check_work(model, current_time, step_size)
            self.advance(model, current_time, step_size)
            return True
        except Exception as err:
            self._report(err)
            return False

    def _check_step(self, t: float, h: float) -> None:
        """A communication point and step size a step can take: finite, t >= 0, h > 0, t + h finite
        (where t must be is _check_time's). A refused step changes nothing."""
        t = require_range("currentCommunicationPoint", t, 0.0, None)
        h = require_range("communicationStepSize", h, 0.0, None, lo_open=True)
        require_range("currentCommunicationPoint + communicationStepSize", t + h, None, None)

    def _check_time(self, t: float) -> None:
        expected = self.communication_point()
        if expected is not None:
            tol = STEP_TIME_TOLERANCE * max(1.0, abs(t), abs(expected))
            if abs(t - expected) > tol:
                raise ParameterError("currentCommunicationPoint", t, f"{expected:.17g} within {tol:.3g}",
                                     problem="is not where the previous step ended (or startTime)")

    def _check_work(self, model, t: float, h: float) -> None:
        count, each = self.work(model, t, h)
        if not count <= MAX_SUBSTEPS:
            raise ParameterError("communicationStepSize", h, f"(0, {MAX_SUBSTEPS * each:g}] s here",
                                 f"it needs {count:.3g} internal steps of {each:g} s: at most "
                                 f"{MAX_SUBSTEPS} per fmi2DoStep")

    def _get_fmu_state(self) -> dict:
        inputs = {v.name: getattr(self, v.name) for v in self.VARIABLES if v.kind == "input"}
        return copy.deepcopy({"raw": self._raw, "inputs": inputs,
                              "initialised": self._initialised, "internal": self.save_state()})

    def _set_fmu_state(self, state: dict) -> None:
        """Take a state that this model's _get_fmu_state made, or refuse it and stay as it was."""
        before = self._get_fmu_state()
        try:
            self._apply_state(self._checked_state(state))
            if self._initialised:
                self._built_model()  # the state's parameters must make the model
        except Exception as err:
            self._apply_state(before)
            problem = str(err) if isinstance(err, ParameterError) else f"{type(err).__name__}: {err}"
            self._error(f"fmi2SetFMUstate refused, the instance is unchanged: {problem}")

    def _checked_state(self, state) -> dict:
        """A copy of ``state`` if it is one of this model's: the same keys, parameters and inputs, finite
        Real inputs within their ranges (a state from another model or a corrupted one is refused)."""
        if not isinstance(state, dict) or set(state) != {"raw", "inputs", "initialised", "internal"}:
            raise ParameterError("FMU state", "?", "a state saved by this model")
        state = copy.deepcopy(state)
        inputs = {v.name: v for v in self.VARIABLES if v.kind == "input"}
        if set(state["raw"]) != set(self._raw) or set(state["inputs"]) != set(inputs):
            raise ParameterError("FMU state", "?", "a state saved by this model",
                                 problem="is another model's (its parameters or inputs differ)")
        for name, value in state["inputs"].items():
            var = inputs[name]
            if var.type == "Real":
                require_range(f"{name} in the FMU state", value, var.lo, var.hi, lo_open=var.lo_open)
        return state

    def _apply_state(self, state: dict) -> None:
        self._raw = dict(state["raw"])
        for name, value in state["inputs"].items():
            setattr(self, name, value)
        self._initialised = state["initialised"]
        self._model = None
        self.load_state(state["internal"])

    # -------------------------------------------------------------- logging
    def _error(self, message: str) -> None:
        self.log(message.replace("%", "%%"), Fmi2Status.error)

    def _report(self, err: Exception) -> None:
        if isinstance(err, ParameterError):
            self._error(str(err))
        else:
            self._error(f"internal error {type(err).__name__}: {err}")


def _variability(var: Var):
    if var.type == "Real":
        return Fmi2Variability.continuous
    return Fmi2Variability.discrete
