"""fmi2GetDirectionalDerivative's channel from the shim to the slave: partials as hidden Real values.

pythonfmu 0.7.0 has no directional derivatives (its fmi2GetDirectionalDerivative only logs), and its C++
layer reaches the Python slave only through the FMI getters and setters. So the shim
(``shim/derivatives.c``) asks for the partial d output / d input of each pair it needs with one
``fmi2GetReal`` at value references no modelDescription.xml publishes:

    PARTIALS_BASE + output_vr * VR_SPAN + input_vr        (output_vr, input_vr < VR_SPAN)

and combines them with the host's seed vector itself (dvUnknown = J dvKnown). The values come from the
physics (``Model.partials``: analytic, at the current time, state and inputs, what the outputs are read
from), never from differences of outputs. The shim only asks for pairs the FMU declares as direct
dependencies (ModelStructure/Outputs) and only of an FMU that declares providesDirectionalDerivative,
which its builder writes exactly for adapters this module ``install``s on (``PROVIDES``).

A request it cannot answer (a reference that is not a pair of this FMU's output and input, a pair the
physics does not give) is logged as an error and gives NaN: the shim's call returns fmi2Error.
"""

from __future__ import annotations

import math

from .total import TOTAL, report_safely

#: the first hidden value reference: above any real one (pythonfmu numbers variables 0, 1, ...)
PARTIALS_BASE = 1 << 30
#: output_vr and input_vr are each below this (shim/derivatives.c says the same)
VR_SPAN = 1 << 15
#: the class attribute the builder reads: the adapter's physics has partials
PROVIDES = "PROVIDES_DIRECTIONAL_DERIVATIVE"


def partial_reference(output_vr: int, input_vr: int) -> int:
    """The hidden value reference of d output / d input."""
    return PARTIALS_BASE + output_vr * VR_SPAN + input_vr


def provides(physics) -> bool:
    """Whether the model object class ``physics`` has the optional ``partials`` hook."""
    return getattr(physics, "partials", None) is not None


def install(cls, physics) -> None:
    """Make the adapter ``cls`` (a ModelSlave whose physics is ``physics``) answer partial requests in
    its fmi2GetReal, if the physics provides partials; others are left exactly as they were."""
    setattr(cls, PROVIDES, provides(physics))
    if not provides(physics) or "get_real" in cls.__dict__:
        return
    plain = cls.get_real  # AbsSlave's fast getter: total itself (it falls back on the full way)
    cls._partial_pairs = None  # hidden vr -> (output, input), the same for every instance (``_pair``)
    failed = TOTAL["get_real"][1]  # what a failed fmi2GetReal gives: one NaN per reference

    def get_real(self, *args):
        # total, as every method pythonfmu calls, without make_total's wrapper on the hot path: the plain
        # getter is total itself, and so is the partials' branch
        try:  # the shim asks only for partials in such a call; a broken instance's getter refuses it
            partials = len(args) == 1 and args[0][0] >= PARTIALS_BASE and not self.__dict__.get("_broken")
        except BaseException:  # no references, or not a sequence of them: the getter says what is wrong
            partials = False
        if not partials:
            return plain(self, *args)
        vrs = args[0]
        try:
            return partial_values(self, vrs)
        except BaseException as err:
            report_safely(self, "fmi2GetDirectionalDerivative", err)
            return failed(self, vrs)

    get_real.__total__ = True
    cls.get_real = get_real


def partial_values(slave, vrs) -> list[float]:
    """The partials the hidden references ``vrs`` name, at the slave's current time, state and inputs.
    The outputs there go with them (``Model.partials``): the master has just read them, so they come
    from the slave's cache rather than being computed again. The partials are kept with that cache: a
    host asks once per known input (one column of the Jacobian a call), all at the same point."""
    model = slave._built_model()
    cache = slave._cache or slave._fill_cache()
    held = slave.__dict__.get("_partials_held")
    if held is not None and held[0] is cache:  # the same inputs and state: a host asks once per known input
        partials = held[1]
    else:
        x, d = slave.current_state(model)
        partials = model.partials(slave._time, x, slave.inputs(), d, _outputs(slave, model))
        slave._partials_held = (cache, partials)  # every change of inputs or state makes a new cache
    values = []
    for vr in vrs:
        try:
            output, input_ = _pair(slave, vr)
            value = float(partials[output][input_])
            if not math.isfinite(value):
                raise ValueError(f"d {output} / d {input_} is {value!r}, not finite")
            values.append(value)
        except (KeyError, ValueError, TypeError) as err:
            what = f"d {err.args[0]}" if isinstance(err, KeyError) else str(err)
            slave._error(f"fmi2GetDirectionalDerivative: no partial for value reference {vr} ({what})")
            values.append(math.nan)
    return values


def _outputs(slave, model) -> dict:
    """The Real outputs (and locals) by name, as ``Model.outputs`` gives them, from the slave's read cache
    (filled if empty: once per change of inputs or state, as a read of the outputs fills it); computed
    afresh only where a non-finite value kept one out of the cache."""
    real = (slave._cache or slave._fill_cache())[0]
    try:
        return {name: real[vr] for vr, name in slave._ports.real_out}
    except KeyError:
        return slave.output_values(model)


def _pair(slave, vr: int) -> tuple[str, str]:
    """(output name, input name) of the hidden reference vr; ValueError if it names no such pair."""
    pairs = type(slave)._partial_pairs
    if pairs is None:  # once per class: every (output, input) of its variables
        kinds = {v.name: v.kind for v in slave.VARIABLES}
        by_kind = {kind: [(r, v.name) for r, v in slave.vars.items() if kinds.get(v.name) == kind]
                   for kind in ("output", "input")}
        pairs = {partial_reference(o, i): (out, inp) for o, out in by_kind["output"] for i, inp in by_kind["input"]}
        type(slave)._partial_pairs = pairs
    pair = pairs.get(vr)
    if pair is None:
        output_vr, input_vr = divmod(vr - PARTIALS_BASE, VR_SPAN)
        raise ValueError(f"not d output / d input of this FMU (output vr {output_vr}, input vr {input_vr})")
    return pair
