"""The master algorithm against the monolithic reference and against closed forms."""

from pathlib import Path

import numpy as np
import pytest

from abs_cosim.measure import metrics
from abs_cosim.build.builder import build_model
from abs_cosim.engines.master import CoSimulation, SimulationError
from abs_cosim.engines.reference import Reference
from abs_cosim.system.results import read_csv
from abs_cosim.system.loading import load
from abs_cosim.system.scenario import from_dict
from abs_cosim.system.assembly import build_system
from abs_physics import magic_formula
from abs_physics.errors import ParameterError
from abs_physics.presets import MAGIC_FORMULA_PRESETS

HERE = Path(__file__).resolve().parent


def run_both(scenario, rtol=1e-9, **settings):
    for key, value in settings.items():
        setattr(scenario, key, value)
    system = build_system(scenario)
    try:
        needed = metrics.signals_needed(system)
        with CoSimulation(system, needed) as master:
            cosim = master.run()
        reference = Reference(system, needed, rtol=rtol).run()
        cosim.metrics = metrics.compute(cosim, system)
        reference.metrics = metrics.compute(reference, system)
        return cosim, reference, system
    finally:
        system.close()


@pytest.mark.parametrize("name", ["thesis-open-loop", "thesis-open-loop-ch5"])
def test_open_loop_cosimulation_agrees_with_the_reference(name, built_fmus):
    """Distance and speed at 2.5 s within 0.1 % at a 1 ms step (both variants of Fig. 4.2 / 5.1)."""
    cosim, ref, _ = run_both(load(name))
    for signal in ("car.x", "car.v"):
        a, b = cosim.at(signal, 2.5), ref.at(signal, 2.5)
        assert abs(a - b) <= 1e-3 * abs(b), (signal, a, b)
    assert cosim.time[-1] == pytest.approx(2.5) and ref.time[-1] == pytest.approx(2.5)
    assert len(cosim.time) == 2501  # the exact grid: t_k = k h, no drift
    assert np.array_equal(cosim.time, 1e-3 * np.arange(2501))


def locked_mf_scenario(v0=20.0):
    """Ch. V car without drag, wheel locked from the start, Magic Formula tire: closed-form stop."""
    return from_dict({
        "name": "locked-mf",
        "connections": ["driver.Tb_driver -> car.Tb", "car.v -> tire.v", "car.omega -> tire.omega",
                        "car.Fz -> tire.Fz", "tire.Fx -> car.Fx"],
        "simulation": {"step": 1e-3, "stop_time": 5.0, "stop_when": "car.v <= 0.5", "open_inputs": ["tire.theta"]},
        "components": {
            "driver": {"fmu": "Driver", "parameters": {"profile": "step", "t_start": 0.0, "level": 3000.0,
                                                        "rise_time": 0.0}},
            "car": {"fmu": "QuarterCar", "parameters": {"preset": "thesis-ch5-as-coded", "Ca": 0.0, "v0": v0,
                                                         "slip0": 1.0}},
            "tire": {"fmu": "MagicFormulaTire"},
        },
    })


def test_locked_wheel_stop_matches_the_closed_form(built_fmus):
    """A locked wheel on the Magic Formula slides at mu(-100 %) whatever the speed: v = v0 - mu g t.

    Both engines are exact for a constant deceleration up to round-off and solver tolerance: the
    co-simulation's RK4 and its trapezoid interpolation of the stop are exact for it, the reference
    stops on the event itself."""
    cosim, ref, _ = run_both(locked_mf_scenario())
    coeffs = magic_formula.coefficients(MAGIC_FORMULA_PRESETS["table-b.5"].values)
    mu = -float(magic_formula.mu(-1.0, 415.0 * 9.81, 1.0, coeffs))
    a = mu * 9.81
    t_stop = (20.0 - 0.5) / a
    x_stop = (20.0**2 - 0.5**2) / (2 * a)
    for result, tol in ((ref, 1e-9), (cosim, 1e-10)):
        m = result.metrics
        assert m["stop_time_s"] == pytest.approx(t_stop, rel=tol)
        assert m["stopping_distance_m"] == pytest.approx(x_stop, rel=tol)
        assert m["locked_time_s"] == pytest.approx(t_stop, abs=2e-3)
    assert mu == pytest.approx(0.72312, abs=1e-5)


def test_gauss_seidel_and_jacobi_both_run_and_converge_to_the_reference(built_fmus):
    sc = load("thesis-open-loop-ch5")
    gs, ref, _ = run_both(sc.copy(), algorithm="gauss-seidel")
    jacobi, _, _ = run_both(sc.copy(), algorithm="jacobi")
    assert gs.info["algorithm"] == "gauss-seidel" and jacobi.info["algorithm"] == "jacobi"
    x_ref = ref.at("car.x", 2.5)
    for result in (gs, jacobi):
        assert abs(result.at("car.x", 2.5) - x_ref) < 1e-3 * x_ref
    assert not np.array_equal(gs["car.v"], jacobi["car.v"])  # they are different schemes


def test_multi_rate_holds_a_slow_components_outputs(built_fmus):
    sc = load("thesis-open-loop")
    sc.components["driver"].step = 5e-3  # the driver steps every 5 base steps
    system = build_system(sc)
    try:
        assert system.components["driver"].step_multiple == 5
        with CoSimulation(system, ["car.Tb"]) as master:
            r = master.run()
    finally:
        system.close()
    torque = r["car.Tb"]
    # during the 0.5-0.6 s ramp the car sees the driver's value held over each 5 ms block
    block = torque[500:600].reshape(20, 5)
    assert np.all(block == block[:, :1])
    assert np.allclose(block[:, 0], 200.0 + 18000.0 * (np.arange(500, 600, 5) * 1e-3 - 0.5))


def test_initialisation_starts_from_consistent_values(built_fmus):
    """Slip at t = 0 gives a tire force at once; with load transfer F_z depends on it, and F_x on F_z:
    the master iterates that to a fixed point before the first step (FMPy's simulate_ssp would start
    every connection at 0)."""
    sc = load("thesis-open-loop")
    sc.components["car"].parameters.update(preset="consistent", slip0=0.15)
    system = build_system(sc)
    try:
        with CoSimulation(system, ["car.Fx", "tire.Fz", "car.ax"]) as master:
            r = master.run()
        assert master.init_iterations == 2  # the first pass solves the load-transfer loop, the second confirms
    finally:
        system.close()
    Fx, Fz = r["tire.Fx"][0], r["car.Fz"][0]
    m, m_eq, Ca, v0 = 415.0, 150.0, 0.25 * 0.5 * 1.23 * 0.539 * 2.04, 20.0
    assert Fx < -2000.0                                  # braking at once
    assert r["car.Fx"][0] == pytest.approx(Fx, rel=1e-12)
    assert r["tire.Fz"][0] == pytest.approx(Fz, rel=1e-12)
    assert Fz == pytest.approx(m * 9.81 - m_eq * (Fx - Ca * v0**2) / m, rel=1e-9)  # eq. 4.8 holds at t = 0
    assert Fz > m * 9.81 + 500.0                        # not the static load


def test_wheel_locks_and_releases(built_fmus):
    """Ch. V variant: the wheel locks in the 2000 N m phase, stays at omega = 0 (never below),
    and turns again when the torque is released; lock and release as in the reference."""
    cosim, ref, _ = run_both(load("thesis-open-loop-ch5"))
    for r in (cosim, ref):
        omega = r["car.omega"]
        assert np.all(omega >= 0.0)
        locked = np.nonzero(omega == 0.0)[0]
        assert locked.size > 0
        t_lock, t_release = r.time[locked[0]], r.time[locked[-1]]
        assert 0.7 < t_lock < 0.8 and 1.1 < t_release < 1.2
        r.info["lock"] = (t_lock, t_release)
    assert cosim.info["lock"] == pytest.approx(ref.info["lock"], abs=2e-3)
    assert cosim["car.omega"][-1] > 10.0


def test_an_fmu_error_mid_run_is_reported_and_partial_results_kept(built_fmus, tmp_path):
    faulty = build_model("FaultyDriver", tmp_path / "dist", src=HERE / "fmus")
    sc = load("thesis-open-loop")
    sc.components["driver"].fmu = str(faulty.path)
    sc.components["driver"].parameters = {"fail_at": 0.5}
    system = build_system(sc)
    out = tmp_path / "out"
    try:
        with CoSimulation(system) as master, pytest.raises(SimulationError) as caught:
            master.run()
    finally:
        system.close()
    err = caught.value
    assert err.error["component"] == "driver" and err.error["status"] == "error"
    assert err.error["function"] == "fmi2DoStep"
    assert err.error["time"] == pytest.approx(0.5, abs=1.5e-3)
    assert "simulated sensor fault" in err.error["message"] and "driver" in str(err)
    err.result.write(out)
    t, signals = read_csv(out / "results.csv")
    assert t[-1] == pytest.approx(0.5, abs=1.5e-3) and len(t) > 400
    assert "error" in (out / "metrics.json").read_text()


def test_instances_are_reset_between_runs(built_fmus):
    system = build_system(load("thesis-open-loop-ch5"))
    try:
        with CoSimulation(system, ["car.x"]) as master:
            first = master.run()
            instances = dict(master.instances)
            faster = master.run({"car": {"v0": 25.0}})
            again = master.run()
            assert master.instances == instances  # the same instances, reset
    finally:
        system.close()
    assert np.array_equal(first["car.v"], again["car.v"])
    assert faster["car.v"][0] == 25.0 and faster["car.x"][-1] > first["car.x"][-1]


@pytest.mark.parametrize("component, values, message", [
    ("road", {"theta_constant": 0.0}, "theta_constant = 0 is out of range: allowed (0, 1000]"),
    ("road", {"interpolation": 2}, "interpolation = 2 is not a known value"),
    ("actuator", {"valve": 3}, "valve = 3 is not a known value: allowed one of -2, -1, 0, 1, 2"),
    ("car", {"slip0": 1.5}, "slip0 = 1.5 is out of range: allowed [0, 1]"),
    ("car", {"v0": -1.0}, "v0 = -1 is out of range: allowed [0, 100]"),
])
def test_the_reference_refuses_what_the_fmu_refuses(built_fmus, component, values, message):
    """Reference(system).run() from Python checks every parameter through the model object, as the FMU
    does (it used to take them as they came: only `abs-cosim run` had the FMUs check them first)."""
    sc = load("dry-to-ice")
    sc.components[component].parameters.update(values)
    system = build_system(sc)
    try:
        with pytest.raises(ParameterError) as caught:
            Reference(system).run()
    finally:
        system.close()
    assert message in str(caught.value)


def release_and_reapply(step=1e-4):
    """A modulating lagged actuator whose driver eases off to 1000 N m for 5 ms at 0.3 s and presses
    again, under a 2000 N m command (issue 10 plan, section 3.1 row 2)."""
    return from_dict({
        "name": "release-and-reapply",
        "connections": ["driver.Tb_driver -> actuator.Tb_driver"],
        "simulation": {"step": step, "stop_time": 0.4, "open_inputs": ["actuator.Tb_cmd", "actuator.valve"]},
        "components": {
            "driver": {"fmu": "Driver", "parameters": {
                "profile": "table", "table": "0 2500; 0.3 2500; 0.3 1000; 0.305 1000; 0.305 2500"}},
            "actuator": {"fmu": "BrakeActuator", "parameters": {
                "tau": 0.01, "rate_apply": 30000.0, "rate_release": 60000.0, "modulating": True,
                "Tb_cmd": 2000.0}},
        },
    })


def test_a_modulating_lag_rises_again_through_the_lag_after_a_release_in_both_engines(built_fmus):
    """The driver's cap bounds the lag's state, not only its output: a modulator cannot hold pressure
    above the master cylinder. After the release the torque is 1000 N m and rises again at the apply
    limit (30 kN m/s until it is tau r = 300 N m from the command): 1030 N m at 0.306 s. The reference
    used to cap only the output: its state had fallen just 300 N m at the release limit, so its torque
    jumped back to 1703 N m at once (1728.5 at 0.306 s, 697 N m from the co-simulation at 0.305 s)."""
    system = build_system(release_and_reapply())
    try:
        with CoSimulation(system, ["actuator.Tb"]) as master:
            cosim = master.run()
        ref = Reference(system, ["actuator.Tb"]).run()
    finally:
        system.close()
    rising = {0.306: 1030.0, 0.31: 1150.0, 0.32: 1450.0}  # 1000 + 30000 (t - 0.305)
    for t, torque in rising.items():
        assert ref.at("actuator.Tb", t) == pytest.approx(torque, abs=1e-3), t
    assert ref.at("actuator.Tb", 0.302) == pytest.approx(1000.0, abs=1e-6)
    # the co-simulation (Gauss-Seidel: the actuator sees the driver's value at the end of its step) leads
    # by one communication step: at most the apply limit times 0.1 ms apart
    assert np.array_equal(cosim.time, ref.time)
    assert np.max(np.abs(cosim["actuator.Tb"] - ref["actuator.Tb"])) <= 30000.0 * 1e-4 + 1e-3
