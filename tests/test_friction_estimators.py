"""Road-friction estimators (issue 15): convergence on a hand-made trace with a known theta step, only
measurable inputs, the controllers' optional estimate input, and the closed loop on a wrong belief."""

import math

import pytest
from fmpy import read_model_description, simulate_fmu

from abs_cosim.analysis.estimators import with_estimator
from abs_cosim.engines.simulation import simulate
from abs_cosim.system.loading import load
from abs_physics import pi_controller as pi
from abs_physics import sliding_mode as smc
from abs_physics.errors import ParameterError
from abs_physics.lugre_observer import LuGreObserverEstimator
from abs_physics.lugre_steady import peak_table
from abs_physics.presets import LUGRE_PRESETS, PI_PRESETS, SMC_PRESETS, lugre_params
from abs_physics.registry import MODELS, by_role
from abs_physics.slip_rls import SlipRLSEstimator
from abs_physics.theta_peaks import ThetaPeaks

ESTIMATORS = by_role("estimator")
#: what a car measures at a wheel: the wheel-speed sensor, the reference speed, the brake command, a_x
MEASURABLE = {"omega", "v", "Tb", "ax"}


def _estimator(cls, **overrides):
    return cls.from_values({**_ADAPTER_DEFAULTS, **overrides})


# the parameters as the FMUs start them (abs_fmu.estimator), for the quarter car's wheel with J = 1.7 kg m^2
_ADAPTER_DEFAULTS = dict(
    theta_initial=1.0, theta_min=0.5, theta_max=20.0, forgetting_time=0.03, Ts=1e-3,
    J=1.7, R=0.326, Fn=415 * 9.81, load_transfer=150.0, f0=0.01, fs=0.005, K_mph=2.237,
    excitation_torque=20.0, excitation_speed=2.0, excitation_slip=0.005, excitation_sensitivity=0.1, lock_slip=0.95,
    tau=0.0, rate_apply=0.0, rate_release=0.0, **{**LUGRE_PRESETS["table-4.2"].values, "theta_scales_sigma2": True})


def _trace(estimator, tire_model="LuGreDistributedTire", t_jump=1.0, theta=(1.0, 8.0), T=2.0):
    """A hand-made braking trace: a wheel of the consistent quarter car (415 kg, J = 1.7, load transfer
    150 kg) from 30 m/s whose slip is made to sweep 3 to 15 % at 5 Hz on a road that jumps from theta[0] to
    theta[1] at t_jump. The tire (distributed LuGre) gives the force; the brake torque is what the wheel
    equation (eq. 4.1 with eq. 4.5's rolling moment) needs for that slip. The estimator sees omega, v, the
    torque and a_x only. Returns [(t, theta, theta_hat, confidence)]."""
    from abs_physics.quarter_car import rolling_coefficient

    tire_cls = MODELS[tire_model]
    tire = tire_cls.from_values({**tire_cls.default_values(), "theta_scales_sigma2": True})
    m, J, R, g, m_eq = 415.0, 1.7, 0.326, 9.81, 150.0
    h, t, v, ax = 1e-3, 0.0, 30.0, 0.0
    lam = lambda t: 0.09 - 0.06 * math.cos(2 * math.pi * 5 * t)  # noqa: E731
    omega = (1 - lam(0.0)) * v / R
    Fz = m * g
    xt = tire.initial({"v": v, "omega": omega, "Fz": Fz, "theta": theta[0], "vy": 0.0})
    d = estimator.initial_discrete({})
    out = []
    for _ in range(int(round(T / h))):
        road = theta[0] if t < t_jump else theta[1]
        Fz = m * g - m_eq * ax
        tu = {"v": v, "omega": omega, "Fz": Fz, "theta": road, "vy": 0.0}
        Fx = tire.outputs(t, xt, tu)["Fx"]
        v_next = v + h * Fx / m
        omega_next = (1 - lam(t + h)) * v_next / R
        rolling = R * rolling_coefficient(v, 0.01, 0.005, 2.237) * Fz
        Tb = -R * Fx - rolling - J * (omega_next - omega) / h  # what makes the wheel follow the slip
        d = estimator.sample(t, None, {"omega": omega, "v": v, "Tb": Tb, "ax": ax}, d)
        held = estimator.held(None, {}, d)
        out.append((t, road, held["theta_hat"], held["confidence"]))
        xt = tire.step(t, h, xt, tu)
        ax, v, omega, t = Fx / m, v_next, omega_next, t + h
    return out


def _settling_time(trace, t0, target, band=0.1):
    """The time after t0 from which theta_hat stays within band of target (None: never)."""
    after = [r for r in trace if r[0] >= t0]
    for i, r in enumerate(after):
        if all(abs(s[2] - target) <= band * target for s in after[i:]):
            return r[0] - t0
    return None


@pytest.mark.parametrize("cls", [SlipRLSEstimator, LuGreObserverEstimator])
@pytest.mark.parametrize("theta", [(1.0, 8.0), (8.0, 1.0), (1.0, 2.5)])
def test_the_estimate_follows_a_theta_step_within_a_third_of_a_second(cls, theta):
    trace = _trace(_estimator(cls), theta=theta)
    before = [r[2] for r in trace if 0.8 <= r[0] < 1.0]
    after = [r[2] for r in trace if 1.7 <= r[0] < 2.0]
    # on the road it has seen for 0.8 s, and after the step, within 2 %. Not exact, for two measured reasons
    # that scale with 1/T_f (T_f = 0.03 s: 1.1-1.5 %, 0.05 s: 0.7-1.1 %): the sweep moves the slip by 0.2 % per
    # 1 ms sample, and the trace holds each step's force from its start (as a co-simulation step does) while
    # the estimator takes the interval's mid-point slip; and the distributed tire's bristles lag the steady
    # curve (the observer's lumped dynamics lag a steady tire as much: 1.9 % on LuGreSteadyTire)
    assert max(abs(b / theta[0] - 1) for b in before) < 0.02
    assert max(abs(a / theta[1] - 1) for a in after) < 0.02
    settle = _settling_time(trace, 1.0, theta[1])
    assert settle is not None and settle < 0.3
    # the confidence: the mean squared relative sensitivity; on ice the force is theta's nearly everywhere
    confidence = sum(r[3] for r in trace if r[0] >= 1.5) / sum(1 for r in trace if r[0] >= 1.5)
    assert 0.15 < confidence < 1.0


def test_before_any_braking_the_estimate_is_the_initial_belief_and_no_confidence():
    est = _estimator(SlipRLSEstimator, theta_initial=2.0)
    d = est.initial_discrete({})
    assert est.held(None, {}, d) == {"theta_hat": 2.0, "confidence": 0.0}
    for k in range(100):  # a free-rolling wheel, no brake
        d = est.sample(k * 1e-3, None, {"omega": 20 / 0.326, "v": 20.0 - 0.01 * k * 1e-3, "Tb": 0.0}, d)
    assert est.held(None, {}, d) == {"theta_hat": 2.0, "confidence": 0.0}
    assert 0.0 < _trace(_estimator(SlipRLSEstimator), T=0.3)[-1][3] < 1.0


def test_where_the_force_does_not_show_theta_nothing_is_learnt():
    est = _estimator(SlipRLSEstimator)
    d = est.initial_discrete({})
    for k in range(200):  # 0.4 % slip at 20 m/s, braked: below excitation_slip, however wrong the force looks
        d = est.sample(k * 1e-3, None, {"omega": 0.996 * 20 / 0.326, "v": 20.0, "Tb": 800.0}, d)
    assert 1.0 / d.q == 1.0 and d.confidence == 0.0
    for k in range(200, 400):  # 2 % slip on the dry road it believes in: r^2 = 0.05, below the gate's 0.1
        d = est.sample(k * 1e-3, None, {"omega": 0.98 * 20 / 0.326, "v": 20.0, "Tb": 1500.0}, d)
    assert 1.0 / d.q == 1.0 and d.confidence == 0.0
    # believing ice, a wheel that grips at 1 % slip shows the road is not ice: r^2 is large there, it learns
    est = _estimator(SlipRLSEstimator, theta_initial=8.0)
    d = est.initial_discrete({})
    for k in range(100):
        d = est.sample(k * 1e-3, None, {"omega": 0.99 * 20 / 0.326, "v": 20.0, "Tb": 0.183 * 0.326 * 415 * 9.81}, d)
    assert 1.0 < 1.0 / d.q < 3.5  # most of the way: nearer dry, 1 % slip stops showing theta (r^2 < 0.1)


def test_the_observer_s_steady_curve_is_eq_3_4_11():
    """kappa chosen so that the lumped steady state is the distributed one (lugre_observer's docstring)."""
    obs, rls = _estimator(LuGreObserverEstimator), _estimator(SlipRLSEstimator)
    for theta in (0.6, 1.0, 8.0):
        for s in (1e-4, 0.01, 0.05, 0.16, 0.5, 0.99):
            assert obs.steady_mu(s, 20.0, theta) == pytest.approx(rls.fitted_curve([s], 20.0, theta)[0], rel=1e-9)


def test_a_steady_wheel_gives_the_theta_whose_curve_has_its_force(built_fmus):
    """Through FMPy: a wheel held at 10 % slip at 20 m/s under 1000 N m reads mu = (T_b + M_roll)/(R F_z);
    the estimate is the theta at which eq. 3.4.11 has that mu at 10 % slip (solved by bisection here)."""
    start = {"Tb": 1000.0, "v": 20.0, "omega": 0.9 * 20.0 / 0.326, "J": 1.7, "Fn": 4071.15,
             "theta_scales_sigma2": True}
    result = simulate_fmu(str(built_fmus["SlipRLSEstimator"]), stop_time=0.5, output_interval=1e-3,
                          start_values=start, output=["theta_hat", "confidence"])
    est = _estimator(SlipRLSEstimator, Fn=4071.15)
    from abs_physics.quarter_car import rolling_coefficient

    mu = (1000.0 + 0.326 * rolling_coefficient(20.0, 0.01, 0.005, 2.237) * 4071.15) / (0.326 * 4071.15)
    lo, hi = 0.5, 20.0
    for _ in range(100):  # the curve falls with theta at 10 % slip
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if est.fitted_curve([0.1], 20.0, mid)[0] > mu else (lo, mid)
    assert result["theta_hat"][-1] == pytest.approx(lo, rel=1e-6)
    # confidence: 10 forgetting times of the same sample, so the squared relative sensitivity there
    q = 1.0 / lo
    mu_hat, s, _ = est.sensitivity(None, -0.1 * 20.0, 0.9 * 20.0, q)
    assert result["confidence"][-1] == pytest.approx((s * q / mu_hat) ** 2, rel=1e-3)


@pytest.mark.parametrize("model", ESTIMATORS)
def test_no_estimator_reads_a_signal_a_car_cannot_measure(built_fmus, model):
    md = read_model_description(str(built_fmus[model]))
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}
    assert inputs <= MEASURABLE
    assert {"omega", "v", "Tb"} <= inputs
    outputs = {v.name for v in md.modelVariables if v.causality == "output"}
    assert outputs == {"theta_hat", "confidence"}
    # the outputs do not depend on the torque: a controller reading theta_hat closes no loop through Tb
    deps = {md.modelVariables[o.index - 1].name: {d.name for d in o.dependencies} for o in md.outputs}
    assert all("Tb" not in d for d in deps.values())


@pytest.mark.parametrize("scenario,choice", [("panic-ice", "rls"), ("car-split-mu", "observer")])
def test_a_scenario_s_estimators_read_the_car_and_the_controller_only(built_fmus, scenario, choice):
    base = load(scenario)
    if scenario.startswith("car"):
        from abs_cosim.analysis.controllers import with_controller

        base = with_controller(base, "pi")
    sc = with_estimator(base, choice)
    estimators = [n for n, c in sc.components.items() if c.fmu in ESTIMATORS]
    assert len(estimators) == (4 if scenario.startswith("car") else 1)
    for name in estimators:
        fed = {c.input: (sc.components[c.src].fmu, c.output) for c in sc.connections if c.dst == name}
        assert set(fed) == MEASURABLE
        vehicle = "QuarterCar" if scenario == "panic-ice" else "TwoAxleCarLagged"
        assert fed["Tb"] == ("PIController", "Tb_cmd")
        assert {fed[k][0] for k in ("omega", "v", "ax")} == {vehicle}


def _pi_model(theta_hat=1.0):
    values = {**PI_PRESETS["consistent"].values, "Tb_max": 4000.0, "modulating": True, "R": 0.326,
              "theta_hat": theta_hat, "theta_scales_sigma2": True}
    return pi.PIController.from_values(values)


def test_an_unconnected_estimate_is_today_s_controller_to_the_last_digit():
    model = _pi_model()
    d = model.initial_discrete({})
    for v, omega in ((30.0, 80.0), (20.0, 50.0), (5.0, 14.0)):
        u = {"v": v, "omega": omega, "Tb_driver": 2500.0}
        without = model.sample(0.0, None, u, d)
        assert model.sample(0.0, None, {**u, "theta_est": 0.0}, d) == without
        # the estimate equal to the belief: the same table, the same numbers
        assert model.sample(0.0, None, {**u, "theta_est": 1.0}, d) == without
        d = without
    values = {**SMC_PRESETS["thesis-as-coded"].values, "modulating": False}
    sm = smc.SlidingModeController.from_values(values)
    u = {"v": 20.0, "omega": 55.0, "Tb_driver": 0.0, "z": 1e-3}
    d = sm.initial_discrete(u)
    assert sm.sample(0.0, None, {**u, "theta_est": 0.0}, d) == sm.sample(0.0, None, u, d)


def test_an_estimate_moves_lambda_star_to_that_road_s_peak():
    """lambda* at theta_est between the nodes theta_hat * 1.1^k: within 2e-4 of the peak computed there where
    the curve has one clear peak (sigma2 scaled, as the shipped scenarios have it), and always within 1e-4 of
    the peak's force (eq. 3.4.1 as printed puts a near-tie between the peak and a locked wheel's floor)."""
    from abs_physics.lugre_steady import braking_mu

    for scaled in (True, False):
        lugre = lugre_params({**LUGRE_PRESETS["table-4.2"].values, "theta_scales_sigma2": scaled}).validated()
        peaks = ThetaPeaks(lugre, 2, 1.0)
        for theta in (0.63, 1.0, 1.5, 2.7, 5.55, 8.0, 13.0):
            exact = peak_table(lugre, 2, theta)
            for v in (1.0, 3.0, 10.0, 20.0, 30.0):
                lam = peaks.slip(v, theta)
                assert not scaled or abs(lam - exact.slip(v)) < 2e-4
                assert float(braking_mu(lam, v, theta, lugre, 2)) > (1 - 1e-4) * exact.mu(v)
    lugre = lugre_params({**LUGRE_PRESETS["table-4.2"].values, "theta_scales_sigma2": True}).validated()
    model = _pi_model()
    u = {"v": 20.0, "omega": 50.0, "Tb_driver": 2500.0}
    on_ice = model.sample(0.0, None, {**u, "theta_est": 8.0}, model.initial_discrete(u))
    assert on_ice.slip_ref == pytest.approx(peak_table(lugre, 2, 8.0).slip(20.0), abs=2e-4)


def test_an_estimator_refuses_an_initial_belief_outside_its_bounds():
    with pytest.raises(ParameterError, match="theta_initial"):
        _estimator(SlipRLSEstimator, theta_initial=30.0)


def test_an_estimator_corrects_the_cost_of_believing_dry_on_ice(built_fmus):
    """docs/robustness.md: believing dry on ice costs the PI ~11 m (209.4 against 198.6 m given the true
    theta). With either estimator the stop is within 3 % of the true-theta stop and the cost is cut by at
    least three quarters (issue 15's goals)."""
    base = load("panic-ice")
    fixed = simulate(base).metrics["stopping_distance_m"]
    oracle = simulate(with_estimator(base, "oracle")).metrics["stopping_distance_m"]
    assert fixed == pytest.approx(209.4, abs=0.1) and oracle == pytest.approx(198.6, abs=0.1)
    for choice in ("rls", "observer"):
        run = simulate(with_estimator(base, choice))
        estimated = run.metrics["stopping_distance_m"]
        assert abs(estimated / oracle - 1) < 0.03
        assert (estimated - oracle) <= 0.25 * (fixed - oracle)
        assert run["est.theta_hat"][-1] == pytest.approx(8.0, rel=0.02)


def test_run_estimator_writes_the_estimate_and_refuses_a_scenario_without_a_model_based_controller(
        built_fmus, tmp_path, capsys):
    from abs_cosim.apps.cli import main

    assert main(["run", "panic-dry", "--estimator", "observer", "--no-plots", "--out", str(tmp_path / "run")]) == 0
    header = (tmp_path / "run" / "results.csv").read_text().splitlines()[0]
    assert "est.theta_hat" in header and "est.confidence" in header
    capsys.readouterr()
    # the car as shipped brakes without ABS: no controller to serve
    assert main(["run", "car-split-mu", "--estimator", "rls", "--no-plots", "--out", str(tmp_path / "car")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "theta_est" in err[0] and "--controller pi" in err[0]


def test_behind_a_coordinator_each_estimator_reads_the_command_that_reaches_its_brake(built_fmus):
    from abs_cosim.analysis.car_controllers import with_strategy
    from abs_cosim.analysis.controllers import with_controller

    sc = with_estimator(with_strategy(with_controller(load("car-split-mu-sides"), "pi"), "select-low"), "rls")
    feeds = {c.dst: (c.src, c.output) for c in sc.connections if c.dst.startswith("est_") and c.input == "Tb"}
    assert feeds == {f"est_{c}": ("coord", f"Tb_cmd_out_{c}") for c in ("fl", "fr", "rl", "rr")}
    assert {(c.src, c.dst) for c in sc.connections if c.input == "theta_est"} == \
        {(f"est_{c}", f"abs_{c}") for c in ("fl", "fr", "rl", "rr")}
