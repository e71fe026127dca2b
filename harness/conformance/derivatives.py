"""The ``directional-derivatives`` check of ``abs-cosim validate``: fmi2GetDirectionalDerivative against
central finite differences of the FMU's own outputs, through its binary (FMPy).

An FMU that declares providesDirectionalDerivative="true" runs its default experiment with the example
input ramps (``build.exercise``); in initialisation mode and at ``POINTS`` communication points of it,
every direct dependency d output / d input that ModelStructure/Outputs declares is asked for with a unit
seed and compared with

    (y(u + h) - y(u - h)) / (2 h),   h = FD_STEP max(1, |u|)

(the input set back to u afterwards, the state untouched: outputs are read, never stepped). The error of
that quotient has two parts, both bounded in the tolerance:

* truncation, h^2 |y'''| / 6: with FD_STEP = 1e-5 it is 1e-10 of the slope's size for an output that
  curves on the input's own scale; ``RTOL`` = 1e-6 leaves room for curvature on a scale 100 times
  shorter (the Stribeck curve near v_r = v_s) and is still far below what a wrong or missing term of an
  analytic partial makes (>= 1e-3 relative in every model here);
* rounding of the two outputs, each within ``ROUND_ULPS`` ulps of |y|: ROUND_ULPS eps |y| / h.

Where an output's direct dependency on an input is 0 by declaration (not listed), the FMU answers 0
without asking the model; that is the declaration's business (the fmpy-validate check, the loop
detection), not tested here. An FMU that declares "false" passes if it refuses the call.
"""

from __future__ import annotations

import math
import shutil
import tempfile
from pathlib import Path

import numpy as np

#: relative step of the central differences (about eps^(1/3): truncation and rounding balanced)
FD_STEP = 1e-5
#: relative tolerance for the truncation error (module docstring)
RTOL = 1e-6
#: ulps of |y| each output may be off by (rounding of its computation)
ROUND_ULPS = 64
#: communication points of the default experiment where the partials are compared
POINTS = 8


def declared_pairs(md) -> list[tuple]:
    """(output variable, input variable) of every direct dependency on a Real input."""
    return [(unknown.variable, dep) for unknown in md.outputs for dep in (unknown.dependencies or [])
            if dep.causality == "input" and dep.type == "Real" and unknown.variable.type == "Real"]


def compare_at(slave, pairs, ranges) -> list[tuple[float, float, float, float, str]]:
    """(analytic, difference quotient, allowed error, |error|, "d y / d u") of every pair, now."""
    rows = []
    for output, known in pairs:
        u = slave.getReal([known.valueReference])[0]
        lo, hi = ranges[known.name]
        h = FD_STEP * max(1.0, abs(u))
        h = min(h, 0.5 * (u - lo) if lo is not None else h, 0.5 * (hi - u) if hi is not None else h)
        if not h > 0.0:
            continue  # at a bound of its range: no central difference inside it
        y0 = slave.getReal([output.valueReference])[0]
        slave.setReal([known.valueReference], [u + h])
        y_plus = slave.getReal([output.valueReference])[0]
        slave.setReal([known.valueReference], [u - h])
        y_minus = slave.getReal([output.valueReference])[0]
        slave.setReal([known.valueReference], [u])
        analytic = slave.getDirectionalDerivative([output.valueReference], [known.valueReference], [1.0])[0]
        quotient = (y_plus - y_minus) / (2.0 * h)
        allowed = RTOL * abs(quotient) + ROUND_ULPS * np.finfo(float).eps * max(abs(y_plus), abs(y_minus),
                                                                                 abs(y0)) / h
        rows.append((analytic, quotient, allowed, abs(analytic - quotient), f"d{output.name}/d{known.name}"))
    return rows


def check(fmu: Path, work: Path | None = None) -> tuple[bool, str]:
    """(passed, detail) of the check on ``fmu`` (module docstring)."""
    from fmpy import extract, read_model_description
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi2 import FMU2Slave

    from ..build.exercise import exercise_for

    md = read_model_description(str(fmu))
    provides = bool(md.coSimulation.providesDirectionalDerivative)
    pairs = declared_pairs(md)
    ranges = {v.name: (_number(v.min), _number(v.max)) for v in md.modelVariables}
    unzipped = tempfile.mkdtemp(prefix="abs_cosim_dd_")
    try:
        extract(str(fmu), unzipped)
        slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                          instanceName="derivatives")
        slave.instantiate(callbacks=_quiet_callbacks())  # the refusal asked for is expected, not news
        try:
            ex = exercise_for(fmu)
            slave.setupExperiment(startTime=ex.start_time)
            slave.enterInitializationMode()
            if not provides:
                return _refuses(slave, md, FMICallException)
            for ramp in ex.inputs:
                slave.setReal([ramp.vr], [ramp.start])
            rows = [(0, row) for row in compare_at(slave, pairs, ranges)]
            slave.exitInitializationMode()
            marks = set(np.linspace(0, ex.n_steps, POINTS).round().astype(int).tolist())
            for k in range(ex.n_steps + 1):
                t = ex.start_time + k * ex.step
                for ramp in ex.inputs:
                    slave.setReal([ramp.vr], [ramp.at(t, ex.start_time)])
                if k in marks:
                    rows += [(t, row) for row in compare_at(slave, pairs, ranges)]
                if k < ex.n_steps:
                    slave.doStep(currentCommunicationPoint=t, communicationStepSize=ex.step)
        finally:
            slave.freeInstance()
    finally:
        shutil.rmtree(unzipped, ignore_errors=True)
    if not rows:
        return False, "declares providesDirectionalDerivative but no output depends directly on a Real input"
    bad = [(t, r) for t, r in rows if not r[3] <= r[2]]
    if bad:
        t, (analytic, quotient, allowed, error, name) = bad[0]
        return False, (f"{name} at t = {t:g} s: {analytic!r}, central differences {quotient!r} "
                       f"(|error| {error:.3g} > {allowed:.3g}); {len(bad)} of {len(rows)} off")
    worst = max(r[3] / r[2] if r[2] > 0 else 0.0 for _, r in rows)
    return True, (f"{len(pairs)} partials at {len(rows) // max(1, len(pairs))} points equal central differences "
                  f"(worst error {worst:.2g} of its bound)")


_KEEP = []  # the callbacks' ctypes objects live as long as the process (FMPy's logger proxy keeps them)


def _quiet_callbacks():
    from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2CallbackAllocateMemoryTYPE, \
        fmi2CallbackFreeMemoryTYPE, calloc, free

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(lambda *args: None)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    _KEEP.append(callbacks)
    return callbacks


def _refuses(slave, md, error_type) -> tuple[bool, str]:
    """An FMU that declares providesDirectionalDerivative="false" must refuse the call."""
    outputs = [v for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    inputs = [v for v in md.modelVariables if v.causality == "input" and v.type == "Real"]
    if not outputs or not inputs:
        return True, 'providesDirectionalDerivative="false" (no Real output and input to ask)'
    try:
        slave.getDirectionalDerivative([outputs[0].valueReference], [inputs[0].valueReference], [1.0])
    except error_type:
        return True, 'providesDirectionalDerivative="false" and the call is refused'
    return False, 'declares providesDirectionalDerivative="false" but fmi2GetDirectionalDerivative succeeded'


def _number(text) -> float | None:
    try:
        value = float(text)
    except (TypeError, ValueError):
        return None
    return value if math.isfinite(value) else None
