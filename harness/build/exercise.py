"""The experiment every conformance check runs on an FMU: its default experiment, with input ramps.

An FMU's default experiment (modelDescription.xml) gives start, stop and step. Inputs start at
their start values and change at the slopes the model declares (``EXAMPLE_INPUTS`` of its
slave class, recorded in the FMU as ``resources/example-inputs.json`` by the build), so that
the outputs move and a wrong importer shows. An FMU without that file keeps its inputs at
their start values.
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import read_model_description

EXAMPLE_INPUTS_FILE = "resources/example-inputs.json"


@dataclass
class Ramp:
    """u(t) = start + slope (t - t0)."""

    name: str
    vr: int
    start: float
    slope: float

    def at(self, t: float, t0: float) -> float:
        return self.start + self.slope * (t - t0)


@dataclass
class Exercise:
    """What to run: times, real input ramps, outputs to compare."""

    model: str
    guid: str
    start_time: float
    stop_time: float
    step: float
    inputs: list[Ramp] = field(default_factory=list)
    outputs: list[tuple[str, int]] = field(default_factory=list)

    @property
    def n_steps(self) -> int:
        return int(round((self.stop_time - self.start_time) / self.step))

    def times(self) -> np.ndarray:
        """The communication points t_0 .. t_n."""
        return self.start_time + self.step * np.arange(self.n_steps + 1)

    def input_table(self) -> np.ndarray:
        """The inputs at every communication point, as FMPy's structured input array."""
        t = self.times()
        dtype = [("time", np.float64)] + [(r.name, np.float64) for r in self.inputs]
        table = np.zeros(len(t), dtype=dtype)
        table["time"] = t
        for r in self.inputs:
            table[r.name] = [r.at(ti, self.start_time) for ti in t]
        return table


def example_slopes(fmu: Path) -> dict[str, float]:
    """The input slopes recorded in the FMU ({} if it has none)."""
    try:
        with zipfile.ZipFile(fmu) as z:
            return json.loads(z.read(EXAMPLE_INPUTS_FILE))["slopes"]
    except (KeyError, OSError, zipfile.BadZipFile, json.JSONDecodeError):
        return {}


def exercise_for(fmu: Path) -> Exercise:
    """The default experiment of ``fmu`` with its example input ramps and every Real output."""
    fmu = Path(fmu)
    md = read_model_description(str(fmu))
    de = md.defaultExperiment
    start = float(de.startTime) if de is not None and de.startTime is not None else 0.0
    stop = float(de.stopTime) if de is not None and de.stopTime is not None else start + 1.0
    step = float(de.stepSize) if de is not None and de.stepSize is not None else (stop - start) / 500
    slopes = example_slopes(fmu)
    ramps = [Ramp(v.name, v.valueReference, float(v.start or 0.0), float(slopes.get(v.name, 0.0)))
             for v in md.modelVariables if v.causality == "input" and v.type == "Real"]
    outputs = [(v.name, v.valueReference) for v in md.modelVariables
               if v.causality == "output" and v.type == "Real"]
    return Exercise(md.coSimulation.modelIdentifier, md.guid, start, stop, step, ramps, outputs)
