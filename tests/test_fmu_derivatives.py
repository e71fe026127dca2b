"""fmi2GetDirectionalDerivative (issue 12 item 3): the FMUs whose physics has partials give them through
their binary, equal to central differences and to the closed forms of the thesis equations; hostile
arguments are refused with a message; the master's loop Newton step uses them (at most 2 loop evaluations a
step on panic-dry) and falls back to differencing for an FMU that does not declare them, with the same
answers."""

from __future__ import annotations

import math
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from abs_cosim import simulate
from abs_cosim.conformance import derivatives as dd_check
from abs_cosim.system.loading import load
from abs_fmu.derivatives import provides
from abs_physics.registry import MODELS
from abs_physics.quarter_car import QuarterCar

from conftest import ALL_MODELS
from helpers import said, shim_case as child

#: the models whose physics has the ``partials`` hook
PROVIDING = ("QuarterCar", "LuGreLumpedTire", "LuGreDistributedTire", "TwoAxleCar", "TwoAxleCarLagged",
             "LuGre2DTire", "MagicFormulaTire")




def test_exactly_the_models_with_partials_declare_directional_derivatives(built_fmus):
    assert {m for m in ALL_MODELS if provides(MODELS[m])} == set(PROVIDING)
    for model in ALL_MODELS:
        declared = read_model_description(str(built_fmus[model])).coSimulation.providesDirectionalDerivative
        assert declared == (model in PROVIDING), model


@pytest.mark.parametrize("model", PROVIDING)
def test_the_derivatives_equal_central_differences_through_the_binary(built_fmus, model):
    passed, detail = dd_check.check(built_fmus[model])
    assert passed, detail
    assert "at 9 points" in detail  # initialisation mode and 8 communication points


class _Open:
    """One initialised instance through FMPy, stepped once at these inputs."""

    def __init__(self, fmu, inputs):
        self.md = read_model_description(str(fmu))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.slave = FMU2Slave(guid=self.md.guid, unzipDirectory=extract(str(fmu)),
                               modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName="dd")
        self.slave.instantiate()
        self.slave.setupExperiment(startTime=0.0)
        self.slave.enterInitializationMode()
        self.set(**inputs)
        self.slave.exitInitializationMode()
        self.slave.doStep(0.0, 1e-3)

    def set(self, **values):
        self.slave.setReal([self.vr[n] for n in values], list(values.values()))

    def get(self, name):
        return self.slave.getReal([self.vr[name]])[0]

    def partial(self, output, input_):
        return self.slave.getDirectionalDerivative([self.vr[output]], [self.vr[input_]], [1.0])[0]

    def close(self):
        self.slave.terminate()
        self.slave.freeInstance()


def test_the_car_gives_eq_4_8s_load_transfer_slope(built_fmus):
    car = _Open(built_fmus["QuarterCar"], {"Fx": -3000.0})
    values = QuarterCar.PRESETS[QuarterCar.DEFAULT_PRESET]
    try:
        # F_z = c m g - s m_eq a_x, a_x = (F_x - F_a) / m: dF_z/dF_x = -s m_eq / m, da_x/dF_x = 1/m, exactly
        assert car.partial("Fz", "Fx") == -values["axle"] * values["m_eq"] / values["m"]
        assert car.partial("ax", "Fx") == 1.0 / values["m"]
    finally:
        car.close()


@pytest.mark.parametrize("model", ["LuGreLumpedTire", "LuGreDistributedTire"])
def test_the_tires_load_slope_is_their_mu(built_fmus, model):
    tire = _Open(built_fmus[model], {"v": 20.0, "omega": 50.0, "Fz": 4000.0})
    try:
        tire.set(Fz=5200.0)
        assert tire.partial("Fx", "Fz") == tire.get("mu")  # F_x = mu F_z with mu independent of F_z
        assert tire.partial("mu", "Fz") == 0.0  # not a declared dependency: 0 by declaration
        # kappa = (R omega - v) / |v| for |v| > v_eps
        R = tire.slave.getReal([tire.vr["R"]])[0]
        assert tire.partial("kappa", "omega") == pytest.approx(R / 20.0, rel=1e-15)
        assert tire.partial("kappa", "v") == pytest.approx(-1.0 / 20.0 - (R * 50.0 - 20.0) / 400.0, rel=1e-15)
    finally:
        tire.close()


HOSTILE = ("vUnknown_ref NULL", "vKnown_ref NULL", "dvKnown NULL", "dvUnknown NULL", "nUnknown huge", "nKnown huge",
           "unknown vr", "hidden partial vr as unknown", "input as unknown", "output as known", "parameter as known")


@pytest.mark.parametrize("model", [*PROVIDING, "Road"])
def test_hostile_arguments_are_refused_with_a_message_and_good_calls_are_linear(built_fmus, model):
    got = child("directional", built_fmus[model])
    assert got["before initialisation"]["status"] == 3
    assert said(got["before initialisation"]["messages"], "not allowed in state Instantiated")
    for label in HOSTILE:
        assert got[label]["status"] == 3 and got[label]["messages"], (label, got[label])
        assert not any(got[label]["written"]), label  # a refused call writes nothing
    assert got["getReal of a hidden vr"]["status"] == 3  # the partials' channel is the shim's alone
    assert said(got["getReal of a hidden vr"]["messages"], "unknown value reference")
    assert got["doStep still works"] == 0
    if model not in PROVIDING:  # refused whatever the arguments
        assert said(got["all seeds"]["messages"], 'providesDirectionalDerivative="false"')
        assert got["nUnknown 0, all NULL"]["status"] == 3
        return
    assert got["nUnknown 0, all NULL"] == {"status": 0, "messages": [], "written": [False] * len(got["outputs"])}
    assert said(got["nUnknown huge"]["messages"], "nUnknown = 4611686018427387904")
    assert said(got["input as unknown"]["messages"], "is a Real, an input, not a Real output")
    assert said(got["parameter as known"]["messages"], "not a Real input")
    assert got["in initialisation"]["status"] == 0 and got["all seeds"]["status"] == 0
    # dvUnknown = J dvKnown: all seeds at once is the seeded sum of the unit columns
    expected = np.array(got["columns"]).T @ np.array(got["seed"])
    assert got["together"] == pytest.approx(expected.tolist(), rel=1e-14, abs=0.0)
    assert any(value != 0.0 for value in got["together"])


class _FakeSlave:
    """y = exp(2 u) and a directional derivative off by ``error`` (relative): what compare_at sees."""

    def __init__(self, error):
        self.u, self.error = 0.3, error

    def getReal(self, vrs):
        return [self.u if vrs[0] == 0 else math.exp(2.0 * self.u)]

    def setReal(self, vrs, values):
        self.u = values[0]

    def getDirectionalDerivative(self, unknowns, knowns, seed):
        return [2.0 * math.exp(2.0 * self.u) * (1.0 + self.error) * seed[0]]


class _V:
    def __init__(self, name, vr):
        self.name, self.valueReference = name, vr


@pytest.mark.parametrize("error, passes", [(0.0, True), (1e-9, True), (1e-5, False), (1e-3, False)])
def test_the_validate_check_tells_a_wrong_partial_from_difference_noise(error, passes):
    rows = dd_check.compare_at(_FakeSlave(error), [(_V("y", 1), _V("u", 0))], {"u": (-1.0, 1.0)})
    (analytic, quotient, allowed, off, name), = rows
    assert name == "dy/du" and quotient == pytest.approx(2.0 * math.exp(0.6), rel=1e-9)
    assert (off <= allowed) == passes


def _without_directional_derivatives(fmu, tmp_path):
    """A copy of ``fmu`` whose modelDescription says providesDirectionalDerivative="false"."""
    copy = tmp_path / fmu.name
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(copy, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            data = src.read(item.filename)
            if item.filename == "modelDescription.xml":
                data = data.replace(b'providesDirectionalDerivative="true"', b'providesDirectionalDerivative="false"')
            dst.writestr(item, data)
    return copy


def test_the_loop_takes_newton_steps_with_the_derivatives_and_differences_without(built_fmus, tmp_path):
    newton = simulate("panic-dry")
    steps = len(newton.time) - 1
    assert steps > 3000 and newton.info["loop_evaluations"] <= 2 * steps  # the target: <= 2 a step
    sc = load("panic-dry")
    sc.components["car"].fmu = str(_without_directional_derivatives(built_fmus["QuarterCar"], tmp_path))
    differenced = simulate(sc)
    assert len(differenced.time) == len(newton.time)
    assert differenced.info["loop_evaluations"] >= 4 * steps  # start, G(x0), 2 differences, G(x1) at least
    for key in ("stopping_distance_m", "stop_time_s", "peak_torque_Nm", "max_decel_g", "mean_decel_g"):
        assert newton.metrics[key] == pytest.approx(differenced.metrics[key], rel=1e-9), key
    for name, values in newton.signals.items():  # both solve the loop to 1e-12: the runs agree far below 1e-9
        np.testing.assert_allclose(values, differenced.signals[name], rtol=1e-9, atol=1e-9, err_msg=name)


def _derivative_calls_per_step(scenario: str) -> tuple[float, int]:
    from abs_cosim.engines.master import CoSimulation
    from abs_cosim.fmi import fmu as fmi
    from abs_cosim.system.assembly import build_system

    timer = fmi.CallTimer()
    fmi.time_calls(timer)
    system = build_system(load(scenario))
    try:
        with CoSimulation(system) as master:
            result = master.run()
            calls = sum(c for (_, f), (_, c) in timer.by_call.items() if f == "fmi2GetDirectionalDerivative")
    finally:
        fmi.time_calls(None)
        system.close()
    return calls / (len(result.time) - 1), master.loop_evaluations


def test_a_loop_cut_by_the_model_costs_no_derivative_calls_after_the_first(built_fmus):
    """thesis-smc's Ch. V car has no load transfer: dFz/dFx = 0, so the loop is one only by the car's
    declared dependencies. The master asks the FMUs once, sees the loop cut (LoopJacobian.cut), and from
    then on takes its Newton step with that Jacobian; panic-dry's load transfer needs both calls a step."""
    cut, _ = _derivative_calls_per_step("thesis-smc")
    coupled, _ = _derivative_calls_per_step("panic-dry")
    assert cut < 0.01 and coupled == pytest.approx(2.0, abs=0.01), (cut, coupled)


def test_the_cut_test_is_nilpotency():
    from abs_cosim.engines.loop_jacobian import LoopJacobian

    j = LoopJacobian([("car", "Fz"), ("tire", "Fx")], [])
    assert j.cut() is None  # nothing known yet
    for last, cut in [([[0.0, 0.0], [0.8, 0.0]], True), ([[0.0, -0.36], [0.0, 0.0]], True),
                      ([[0.0, -0.36], [0.8, 0.0]], False), ([[0.0, 0.0], [0.0, 0.0]], True),
                      ([[0.1, 0.0], [0.0, 0.0]], False)]:
        j.last = last
        assert (j.cut() is not None) is cut, last
    three = LoopJacobian([("a", "y"), ("b", "y"), ("c", "y")], [])
    three.last = [[0.0, 1.0, 0.0], [0.0, 0.0, 2.0], [0.0, 0.0, 0.0]]  # a chain a <- b <- c: cut
    assert three.cut() is not None
    three.last = [[0.0, 1.0, 0.0], [0.0, 0.0, 2.0], [3.0, 0.0, 0.0]]  # a ring: not cut
    assert three.cut() is None
