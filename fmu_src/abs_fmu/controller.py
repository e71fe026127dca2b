"""The ABS-controller role: sampled controllers with a zero-order hold, whatever the master's step.

Ports (DESIGN section 3): inputs omega, v (true or estimated reference speed) and Tb_driver (the
sliding-mode controller also reads the tire's z); outputs Tb_cmd (or valve), slip_ref and active.

The physics is the adapter's ``PHYSICS``, an ``abs_physics.controller.Sampled`` model (the object the
reference engine uses too): its discrete state d is the control law's, updated by ``sample``; its
continuous state x (the bang-bang controller's hydraulic lag and pressure) is advanced by ``step``.

Sampling. A controller samples at t0 + n Ts (integer n, no drift) and holds its outputs until the
next sample. At a sample instant its outputs are those of the sample taken with the inputs of that
instant -- computed when read, so they depend directly on the inputs, as ModelStructure declares,
and reach the actuator in the same communication point (as in the thesis's loops, which compute the
torque at the start of each 5 ms interval and apply it over the interval). The state changes only in
doStep, which commits the sample with the inputs held over the step, and takes any further samples
that fall inside a long step with those held inputs. Between samples the continuous parts are
stepped exactly (``step`` over each stretch between sample instants).
"""

from __future__ import annotations

import math

from pythonfmu import DefaultExperiment

from abs_physics.errors import ParameterError
from abs_physics.model import MAX_SUBSTEPS

from .model_slave import ModelSlave, finite_state
from .slave import Var


#: what each input means to a controller that uses it as the PI controller does; a controller
#: that uses one otherwise (or not at all) says so (``controller_inputs(**descriptions)``)
INPUT_DESCRIPTIONS = {
    "omega": "wheel angular speed",
    "v": "vehicle speed (true, or a reference speed estimate)",
    "Tb_driver": "driver's brake demand (modulating use caps the command by it)",
}


def controller_inputs(z: bool = False, **descriptions: str) -> tuple[Var, ...]:
    """The role's inputs; ``descriptions`` {port: text} for a controller that uses a port its own way."""
    text = {**INPUT_DESCRIPTIONS, **descriptions}
    ports = (
        Var("omega", "input", lo=-1e4, hi=1e4,
            start=(1.0 - 0.1) * 20.0 / 0.326, unit="rad/s", description=text["omega"]),
        Var("v", "input", lo=-100.0, hi=100.0, start=20.0, unit="m/s", description=text["v"]),
        Var("Tb_driver", "input", lo=0.0, hi=1e6, start=2000.0, unit="N.m", description=text["Tb_driver"]),
    )
    if z:
        ports += (Var("z", "input", lo=-1.0, hi=1.0, start=0.0, unit="m",
                      description="the tire's bristle deflection (assumed measurable, as the thesis does)"),)
    return ports


def torque_outputs(depends: tuple[str, ...], **descriptions: str) -> tuple[Var, ...]:
    """The role's outputs for a torque command; ``descriptions`` {port: text} as for the inputs."""
    text = {"Tb_cmd": "commanded brake torque, held between samples",
            "slip_ref": "the braking slip the controller aims at",
            "active": "true while the controller sets the torque (modulating: while it reduces the demand)",
            **descriptions}
    return (
        Var("Tb_cmd", "output", unit="N.m", depends=depends, description=text["Tb_cmd"]),
        Var("slip_ref", "output", unit="1", depends=depends, description=text["slip_ref"]),
        Var("active", "output", type="Boolean", depends=depends, description=text["active"]),
    )


#: the optional input of a model-based controller (PI, sliding mode): the road factor an estimator gives it.
#: Not called theta_hat, the controller's parameter of its fixed belief, which it replaces while it is > 0
THETA_ESTIMATE = Var(
    "theta_est", "input", lo=0.0, hi=1e3, start=0.0, unit="1", optional=True,
    description="the road factor from a friction estimator (its theta_hat); > 0 replaces the parameter "
                "theta_hat in lambda*; 0 (unconnected): the parameter, exactly as without an estimator")

SAMPLING_PARAMETERS = (
    Var("Ts", "parameter", start=0.005, unit="s", description="sample time (outputs held between samples)"),
    Var("modulating", "parameter", type="Boolean", start=False,
        description="only reduce the driver's demand (a real ABS); false: set the torque alone (the thesis)"),
    Var("R", "parameter", start=0.326, unit="m", description="wheel radius the controller assumes"),
)


class SampledController(ModelSlave):
    """Base of the sampled controllers' adapters: sampling and zero-order hold around ``PHYSICS``."""

    default_experiment = DefaultExperiment(start_time=0.0, stop_time=0.1, step_size=1e-3)
    # a braking wheel whose slip grows from 0 to about 30 % in 0.1 s under a 2000 N m request
    EXAMPLE_INPUTS = {"v": -10.0, "omega": -150.0}

    def __init__(self, **kwargs):
        self.start = 0.0
        self.n = 0  # index of the next sample not yet committed
        # the sample a read of the outputs took at a sample instant, with what it was taken from, so that
        # the doStep that commits it does not take it again: (key, d after the sample) or None
        self._pending = None
        super().__init__(**kwargs)

    def start_experiment(self, start_time):
        super().start_experiment(start_time)
        self.start = self._time

    def initialize_state(self, model):
        super().initialize_state(model)
        self.n = 0

    def _next_sample(self, model) -> float:
        return self.start + self.n * model.sample_period

    def _due(self, model, time: float) -> bool:
        return self._next_sample(model) <= time + 1e-9 * model.sample_period

    def current_state(self, model):
        x, d = super().current_state(model)
        Ts = model.sample_period
        next_sample = self.start + self.n * Ts
        if next_sample <= self._time + 1e-9 * Ts:  # _due: the sample of this instant, not committed yet
            u = self._u
            before = d
            d = model.sample(next_sample, x, u, d)
            if self._initialised:
                self._pending = (self._sample_key(model, self.n, x, before, u), d)
        return x, d

    def _sample_key(self, model, n, x, d, u) -> tuple:
        """What sample n is a function of: the model, the sample time (start, n), the state (the very
        objects: the adapter replaces them, never changes them in place) and the inputs' values."""
        return (model, self.start, n, x, d, tuple(u.values()))

    def _sample(self, model, t, n, x, u, d):
        """Sample n at time t: the one a read of the outputs already took if it was taken from the same."""
        pending = self._pending
        if pending is not None:
            key, after = pending
            now = self._sample_key(model, n, x, d, u)
            if (key[0] is now[0] and key[1] == now[1] and key[2] == now[2] and key[3] is now[3]
                    and key[4] is now[4] and key[5] == now[5]):
                return after
        return model.sample(t, x, u, d)

    def work(self, model, t, h):
        """The samples that fall in [t, t + h] (and the continuous steps between them)."""
        Ts = model.sample_period
        samples = max(0.0, math.floor((t + h - (self.start + self.n * Ts)) / Ts) + 1.0)  # _next_sample
        return samples + model.substeps(h), Ts

    def advance(self, model, t, h):
        # on locals, committed at the end: a step refused half-way changes nothing
        end, time, u = t + h, t, self._u
        x, d, n = self._x, self._d, self.n
        Ts = model.sample_period
        for _ in range(2 * MAX_SUBSTEPS + 2):  # a guard behind work(): never loop without end
            next_sample = self.start + n * Ts
            if next_sample <= time + 1e-9 * Ts:  # _due
                d = self._sample(model, next_sample, n, x, u, d) if n == self.n else model.sample(next_sample, x, u, d)
                n += 1
                continue
            segment_end = min(end, next_sample)
            if segment_end > time:
                x = list(model.step(time, segment_end - time, x, u, d))
                time = segment_end
            if time >= end - 1e-12 * max(1.0, abs(end)):
                break
        else:
            raise ParameterError("communicationStepSize", h, f"(0, {MAX_SUBSTEPS * Ts:g}] s here",
                                 f"more than {MAX_SUBSTEPS} samples of {Ts:g} s in one fmi2DoStep")
        self._x, self._d, self.n = finite_state(x, t, h), d, n
        self._time = end
        self._pending = None

    def save_state(self):
        return {**super().save_state(), "n": self.n, "start": self.start}

    def load_state(self, state):
        super().load_state(state)
        self.n, self.start = int(state["n"]), float(state["start"])
