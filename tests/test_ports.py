"""The master's staged inputs and cached outputs (ports.py) change no result, only the number of
FMI calls: against a pass-through that sends every set and makes every get, bit for bit."""

import numpy as np
import pytest

from abs_cosim.fmi import fmu as fmi
from abs_cosim.measure import metrics
from abs_cosim.engines import master as master_module
from abs_cosim.fmi.fmu import FmuError
from abs_cosim.engines.master import CoSimulation
from abs_cosim.fmi.ports import InstanceIO
from abs_cosim.engines.simulation import prepare
from abs_cosim.system.assembly import build_system


class PassThroughIO(InstanceIO):
    """No staging, no cache: every set and get is its own FMI call, as FMPy's API makes them."""

    def reader(self, name):
        return lambda: self.instance.get(name)

    def writer(self, name):
        return lambda value: self.instance.set(**{name: value})

    def step(self, t, h):
        self.instance.step(t, h)

    def flush(self):
        pass


def _run(scenario, io_class, monkeypatch, algorithm="gauss-seidel"):
    monkeypatch.setattr(master_module, "InstanceIO", io_class)
    sc = prepare(scenario, stop_time=1.2, algorithm=algorithm)
    system = build_system(sc)
    timer = fmi.CallTimer()
    fmi.time_calls(timer)
    try:
        with CoSimulation(system, metrics.signals_needed(system)) as m:
            m.run()
            timer.calls = 0
            result = m.run()  # the second run: instances reset, as in a sweep
    finally:
        fmi.time_calls(None)
        system.close()
    return result, timer.calls / (len(result.time) - 1)


@pytest.mark.parametrize("scenario", ["panic-dry", "thesis-smc", "dry-to-ice"])
@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
def test_staging_and_caching_change_no_result(built_fmus, monkeypatch, scenario, algorithm):
    cached, calls = _run(scenario, InstanceIO, monkeypatch, algorithm)
    plain, plain_calls = _run(scenario, PassThroughIO, monkeypatch, algorithm)
    assert cached.signals.keys() == plain.signals.keys()
    for name in plain.signals:
        assert np.array_equal(cached[name], plain[name], equal_nan=True), name
    # measured: Gauss-Seidel 0.49 (it re-reads what stepped before), Jacobi 0.68
    assert calls < (0.55 if algorithm == "gauss-seidel" else 0.72) * plain_calls, (calls, plain_calls)


def test_panic_dry_makes_about_27_fmi_calls_a_step(built_fmus, monkeypatch):
    """6 doStep, the loop's Newton solve, the rest one batched read per component. With the car's and the
    tire's directional derivatives (issue 12) the loop takes 2 evaluations a step and 2 derivative calls:
    27.4 calls a step (measured 2026-12-19); with finite differences it took 5.1 evaluations, ~34 calls."""
    _, calls = _run("panic-dry", InstanceIO, monkeypatch)
    assert 25 < calls < 30


def _initialised(fmus, model: str, name: str, **parameters):
    """An instance of ``model`` whose FMI calls ``timer`` counts, set up and initialised with ``parameters``."""
    timer = fmi.CallTimer()
    fmi.time_calls(timer)
    try:
        inst = fmus[model].instantiate(name)
    finally:
        fmi.time_calls(None)
    inst.setup(0.0)
    inst.enter_initialization()
    inst.set(**parameters)
    inst.exit_initialization()
    return inst, timer


def _car_io(fmus):
    inst, timer = _initialised(fmus, "QuarterCar", "car", v0=20.0, preset="consistent")
    io = InstanceIO(inst, ["Fx", "Tb"], ["v", "Fz", "ax", "Tb"], {"v": (), "Fz": ("Fx",), "ax": ("Fx",)})
    timer.calls = 0
    return inst, io, timer


def test_an_output_is_read_again_only_when_an_input_it_depends_on_changes(fmus):
    inst, io, timer = _car_io(fmus)
    try:
        v, fz = io.get("v"), io.get("Fz")
        assert timer.calls == 1  # every output stale: one fmi2GetReal for all of them
        assert (v, fz) == (inst.get("v"), inst.get("Fz"))  # what the FMU says
        timer.calls = 1
        io.set("Fx", -2000.0)
        assert io.get("v") == v and timer.calls == 1  # v does not depend on Fx: no call at all
        fz_braking = io.get("Fz")
        assert timer.calls == 3 and fz_braking != fz  # the staged Fx sent, then Fz alone read
        io.set("Fx", -2000.0)
        assert io.get("Fz") == fz_braking and timer.calls == 3  # the same value again: nothing sent
        io.set("Tb", 500.0)
        assert io.get("Tb") == 500.0 and io.get("Fz") == fz_braking and timer.calls == 5
        io.step(0.0, 1e-3)
        assert timer.calls == 6
        assert io.get("v") < v and timer.calls == 7  # after a step everything is read again, at once
        io.get("ax"), io.get("Fz")
        assert timer.calls == 7
    finally:
        inst.free()


def test_a_refused_input_fails_where_it_is_sent_with_the_fmus_message(fmus):
    inst, io, _ = _car_io(fmus)
    try:
        io.set("Tb", -5.0)  # staged; the FMU sees it (and refuses it) when next read or stepped
        with pytest.raises(FmuError) as err:
            io.get("Fz")
        assert err.value.function == "fmi2SetReal" and "Tb = -5 is out of range" in str(err.value)
    finally:
        inst.free()


def test_a_boolean_output_is_cached_and_read_bare(fmus):
    """A controller's ``active``: one fmi2GetBoolean while it is stale, none while it is not."""
    inst, timer = _initialised(fmus, "BangBangABS", "abs", modulating=True, v=20.0, omega=20.0 / 0.3)
    try:
        io = InstanceIO(inst, ["Tb_driver"], ["Tb_cmd", "active"], {"Tb_cmd": None, "active": None})
        timer.calls = 0
        io.set("Tb_driver", 0.0)
        assert io.get("active") == 0 and timer.calls == 2  # the staged input sent, then the read
        assert io.get("active") == 0 and timer.calls == 2
        io.set("Tb_driver", 500.0)  # the relay's torque (0 at the start) is now below the driver's
        assert io.get("active") == 1 and timer.calls == 4
        assert type(io.get("active")) is type(inst.get("active"))  # what FMPy's getBoolean gives: an int
        timer.calls = 0
        io.step(0.0, 1e-3)
        io.get("active"), io.get("active")
        assert timer.calls == 2  # the step, then one read
    finally:
        inst.free()
