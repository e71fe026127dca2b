"""Run our SSP in FMPy's SSP simulator, ``fmpy.ssp.simulate_ssp``.

FMPy's simulator is a plain Jacobi loop: every component steps from the connector values of
the previous step and its outputs are read after ``doStep``, as in libcosim. Three gaps of
FMPy 0.3.x stop it from running an SSP as written, and are bridged here for the duration of
one call (FMPy's module is restored afterwards):

1. it never applies the SSD's parameter bindings (only a ``parameter_set`` argument with
   hierarchical names): we pass the bindings as that argument (our own exports carry the
   values in their FMU copies' start values too, so plain FMPy runs the same car; another
   tool's SSP may not);
2. it cannot set String parameters and sets every Boolean given as text to true (``'false'``
   included): ``set_value`` learns both;
3. it starts every connector at 0.0 and never reads the FMUs' outputs after initialisation,
   so the first step sees zero inputs -- our tire refuses a road factor theta = 0, and no start
   value in an archive can help, because FMPy sets the 0.0 before the first step. After the
   last FMU is initialised, the connectors get the consistent values the SSP means: inputs
   set, outputs read and passed on until nothing changes (a fixed point at the start time).

With these, FMPy's run of panic-dry and libcosim's agree to all printed digits.
"""

from __future__ import annotations

import contextlib
from pathlib import Path

import numpy as np

from ...system.results import Result
from ...system.assembly import System
from ...fmi.values import parse_bool
from .common import make_result


class _Parameter:
    def __init__(self, name: str, value):
        self.name, self.value = name, value


class _ParameterSet:
    """What simulate_ssp's ``parameter_set`` must look like: ``.parameters`` with name and value."""

    def __init__(self, parameters: list[_Parameter]):
        self.parameters = parameters


def parameter_set(system: System) -> _ParameterSet:
    """The SSD's bindings with the hierarchical names FMPy matches (``component.parameter``)."""
    return _ParameterSet([_Parameter(f"{name}.{k}", v) for name, c in system.components.items()
                          for k, v in c.parameters.items()])


@contextlib.contextmanager
def _fmpy_bridged(initial_values: dict):
    """FMPy's SSP simulator with gaps 2 and 3 of the module docstring bridged, restored after."""
    import fmpy.ssp.simulation as sim
    from fmpy.ssp.ssd import find_components, get_connections

    original_set, original_instantiate = sim.set_value, sim.instantiate_fmu

    def set_value(component, name, value):
        variable = component.variables[name]
        vr = [variable.valueReference]
        if variable.type == "String":
            component.fmu.setString(vr, [str(value)])
        elif variable.type == "Boolean" and isinstance(value, str):
            component.fmu.setBoolean(vr, [parse_bool(value)])
        elif variable.type == "Boolean":
            component.fmu.setBoolean(vr, [bool(value)])
        else:
            original_set(component, name, value)

    def instantiate(component, *args, **kwargs):
        original_instantiate(component, *args, **kwargs)
        component.abs_cosim_initialised = True
        root = component.parent
        while root.parent is not None:
            root = root.parent
        components = find_components(root)
        if all(getattr(c, "abs_cosim_initialised", False) for c in components):
            _consistent_connectors(sim, components, get_connections(root), initial_values)

    sim.set_value, sim.instantiate_fmu = set_value, instantiate
    try:
        yield sim
    finally:
        sim.set_value, sim.instantiate_fmu = original_set, original_instantiate


def _consistent_connectors(sim, components, connections, initial_values: dict, max_passes: int = 50) -> None:
    """Outputs after initialisation passed on until they stop changing; records the start values."""
    for c in components:
        for k in c.connectors:
            if k.kind == "output":
                k.value = sim.get_value(c, k.name)
    for _ in range(max_passes):
        for a, b in connections:
            b.value = a.value
        change = 0.0
        for c in components:
            for k in c.connectors:
                if k.kind == "input":
                    sim.set_value(c, k.name, k.value)
            for k in c.connectors:
                if k.kind == "output":
                    new = sim.get_value(c, k.name)
                    change = max(change, abs(float(new) - float(k.value)) / (1.0 + abs(float(new))))
                    k.value = new
        if change < 1e-12:
            break
    for a, b in connections:
        b.value = a.value
    for c in components:
        for k in c.connectors:
            initial_values[f"{c.name}.{k.name}"] = k.value


def run_fmpy_ssp(system: System, ssp: Path | None = None, stop_time: float | None = None) -> Result:
    """Export ``system`` as an SSP (or take ``ssp``) and simulate it with fmpy.ssp.simulate_ssp."""
    import tempfile

    from ..ssp_export import export_ssp

    sc = system.scenario
    stop = stop_time if stop_time is not None else sc.stop_time
    with tempfile.TemporaryDirectory(prefix="abs_cosim_fmpy_ssp_") as tmp:
        path = Path(ssp) if ssp is not None else export_ssp(system, Path(tmp) / f"{sc.name}.ssp")
        initial: dict = {}
        with _fmpy_bridged(initial) as sim:
            rows = sim.simulate_ssp(str(path), start_time=sc.start_time, stop_time=stop, step_size=sc.step,
                                    parameter_set=parameter_set(system))
    # a row is labelled with its step's start time but holds the values after the step
    names = [n for n in rows.dtype.names if n != "time"]
    time = np.concatenate([[sc.start_time], rows["time"] + sc.step])
    signals = {n: np.concatenate([[float(initial.get(n, np.nan))], rows[n].astype(float)]) for n in names}
    return make_result(system, "fmpy-ssp", time, signals, sc.step, info={"importer": "fmpy.ssp.simulate_ssp"})
