"""Controller laws (physics) and controller FMUs: sampling with zero-order hold, state, errors."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from abs_cosim.fmi.fmu import FmuError
from abs_physics import actuator as act
from abs_physics import bang_bang as bb
from abs_physics import modulation, slip
from abs_physics import pi_controller as pi
from abs_physics import rule_based as rb
from abs_physics import sliding_mode as smc
from abs_physics.lugre_steady import peak_table
from abs_physics.presets import LUGRE_PRESETS, PI_PRESETS, SMC_PRESETS, lugre_params

AS_CODED = pi.PIParams.from_values({**PI_PRESETS["thesis-as-coded"].values, "Tb_max": 4000.0, "modulating": False,
                                    "R": 0.326})


def test_pi_sample_is_appendix_c():
    """Tb = K_P e + I with I += K_I e per 5 ms sample (K_I = 320 per sample, erratum 6)."""
    s = pi.sample(pi.PIState(), 30.0, 30.0 / 0.326, 0.0, 0.1633, AS_CODED)  # free rolling: e = 0.1633
    assert s.Tb_cmd == pytest.approx(5800 * 0.1633 + 320 * 0.1633, rel=1e-12)
    s2 = pi.sample(s, 29.0, 0.9 * 29.0 / 0.326, 0.0, 0.165, AS_CODED)  # slip 0.1: e = 0.065
    assert s2.integral == pytest.approx(320 * 0.1633 + 320 * 0.065, rel=1e-9)
    assert s2.Tb_cmd == pytest.approx(5800 * 0.065 + s2.integral, rel=1e-9)


def test_pi_modulating_never_exceeds_the_driver_and_tracks_it():
    p = pi.PIParams.from_values({**PI_PRESETS["consistent"].values, "Tb_max": 4000.0, "modulating": True, "R": 0.326})
    s = pi.sample(pi.PIState(), 30.0, 30.0 / 0.326, 800.0, 0.15, p)  # PI wants 5800*0.15 = 870 + I > 800
    assert s.Tb_cmd == 800.0 and not s.active
    assert s.integral == pytest.approx(800.0 - 5800 * 0.15)  # bumpless: Kp e + I = the driver's demand
    s = pi.sample(s, 30.0, 0.6 * 30.0 / 0.326, 800.0, 0.15, p)  # slip 0.4 > 0.15: it takes torque away
    assert s.active and s.Tb_cmd < 800.0


def test_pi_holds_below_its_speed_floor():
    """A car at rest (or FMPy's first step, every input 0.0): no slip is measurable, so the sample
    neither integrates nor acts: autonomous holds its command, modulating passes the driver's demand."""
    running = pi.sample(pi.PIState(), 30.0, 30.0 / 0.326, 0.0, 0.1633, AS_CODED)
    held = pi.sample(running, 0.0, 0.0, 0.0, 0.4, AS_CODED)
    assert (held.integral, held.Tb_cmd, held.slip_ref) == (running.integral, running.Tb_cmd, running.slip_ref)
    assert not held.active
    assert pi.sample(pi.PIState(), 0.05, 0.0, 0.0, 0.4, AS_CODED).Tb_cmd == 0.0  # below v_eps = 0.1 m/s
    assert pi.sample(pi.PIState(), 0.1, 0.1 / 0.326, 0.0, 0.4, AS_CODED).Tb_cmd > 0.0  # at the floor it acts
    p = pi.PIParams.from_values({**PI_PRESETS["consistent"].values, "Tb_max": 4000.0, "modulating": True, "R": 0.326})
    s = pi.sample(pi.PIState(), 0.0, 0.0, 700.0, 0.4, p)
    assert s.Tb_cmd == 700.0 and s.integral == 700.0 and not s.active  # bumpless from standstill


def test_pi_anti_windup_and_slip_bound():
    p = pi.PIParams.from_values({**PI_PRESETS["consistent"].values, "Tb_max": 1000.0, "modulating": False,
                                 "R": 0.326})
    s = pi.PIState()
    for _ in range(50):  # locked wheel: e < 0, the command saturates at 0
        s = pi.sample(s, 20.0, 0.0, 0.0, 0.9, p)
    assert s.Tb_cmd == 0.0 and s.slip_ref == 0.4  # lambda_bar = 0.4 bounds the reference
    assert s.integral == pytest.approx(0.0)  # no windup below zero


def test_smc_sample_is_appendix_d_at_a_hand_state():
    values = {**SMC_PRESETS["thesis-as-coded"].values, "modulating": False}
    p = smc.SMCParams.from_values(values)
    z, v, omega = -0.003, 25.0, 0.85 * 25.0 / 0.326
    lam = 0.15
    s = smc.sample(smc.SMCState(lam_prev=lam), z, v, omega, 0.0, lam, p)
    # hand evaluation of eq. 5.17-5.22 with the code's names (h_Vr, f0.., beta1, beta2)
    x3 = 0.326 * omega - v
    h = 0.35 + 0.15 * math.exp(-math.sqrt(abs(x3) / 10.0))
    alpha = -(9.81 + 415 * 9.81 * 0.326**2 / 2.905)
    f1 = 100 * abs(x3) / h * z
    f2 = 9.81 * (100 * z + (0.7 + 0.011) * x3) - (0.2749 / 415) * v**2
    f3 = alpha * 100 * z + (alpha * 0.7 - 9.81 * 0.011) * x3 + (0.2749 / 415) * v**2
    sliding = x3 + 1.58 * lam * v
    beta1 = -(alpha * 0.7 * f1 + 1.58 * 9.81 * 0.7 * f1 * lam)
    beta2 = f3 + 1.58 * lam * f2
    Pb = 675 * sliding + beta1 * 0.285 * np.clip(sliding * beta1, -1, 1) + beta2 * 0.155 * np.clip(sliding * beta2, -1, 1)
    assert s.surface == pytest.approx(sliding, rel=1e-12)
    assert s.Pb == pytest.approx(min(Pb, 3000.0), rel=1e-12)
    assert s.Tb_cmd == pytest.approx(0.9 * max(min(Pb, 3000.0), 0.0), rel=1e-12)
    assert s.slip_ref == pytest.approx(1.58 * lam)  # the coded surface aims at 1.58 lambda_max (erratum 11)


def test_rule_based_cycle_on_a_synthetic_wheel():
    p = rb.RuleParams(Ts=0.005, a_minus=15.0, a_plus=8.0, A_plus=40.0, slip_1=0.12, a_ref=12.0, tau_f=0.0,
                      v_off=1.5, R=0.326)
    s = rb.initial(30.0 / 0.326, p)
    phases = []
    rim = 30.0
    for k, accel in enumerate([-5.0] * 10 + [-40.0] * 40 + [25.0] * 40 + [-3.0] * 20):
        rim += accel * p.Ts
        s = rb.sample(s, rim / p.R, 2000.0, p)
        phases.append(s.phase)
    # build while stable; the hard deceleration holds then dumps; re-acceleration holds; then slow re-apply
    assert phases[5] == rb.BUILD
    assert rb.HOLD1 in phases[10:20] and rb.DUMP in phases[10:50]
    assert rb.SLOW in phases[90:]
    assert rb.VALVE[rb.DUMP] == -2 and rb.VALVE[rb.SLOW] == 1


def test_rule_based_thresholds_out_of_order_are_refused():
    with pytest.raises(rb.ParameterError, match="A_plus = 5 is out of range: allowed \\(a_plus, inf\\)"):
        rb.RuleParams(Ts=0.005, a_minus=15.0, a_plus=8.0, A_plus=5.0, slip_1=0.12, a_ref=12.0, tau_f=0.01,
                      v_off=1.5, R=0.326).validated()


def test_bang_bang_flow_is_exact():
    p = bb.BangBangParams(0.2, 135.58, 0.01, 2033.7, 1.0, 0.001, True, 0.381)
    for u in (1.0, -1.0):
        start = bb.BangBangState(u, 40.0, 500.0)
        exact = bb.flow(start, 0.03, p)
        ref = solve_ivp(lambda t, x: bb.rates(bb.BangBangState(u, x[0], x[1]), p), (0, 0.03), [40.0, 500.0],
                        rtol=1e-12, atol=1e-10)
        assert (exact.y, exact.P) == pytest.approx(tuple(ref.y[:, -1]), rel=1e-9)


def test_peak_table_matches_the_continuous_peak():
    from abs_physics.lugre_steady import braking_mu
    from abs_physics.peak import peak

    p = lugre_params(LUGRE_PRESETS["table-4.2"].values)
    table = peak_table(p, 2, 1.0)
    for v in (7.3, 18.04, 29.99):
        slip, _ = peak(lambda s, vv: braking_mu(s, vv, 1.0, p, 2), v)
        assert table.slip(v) == pytest.approx(float(slip), abs=2e-5)


def test_the_braking_slip_is_the_one_law_bit_for_bit(monkeypatch):
    """The PI and bang-bang controllers measure lambda = (v - R omega)/max(|v|, v_eps) with
    slip.braking_slip, which equals the expression they had written out to the last bit."""
    rng = np.random.default_rng(10)
    v = np.concatenate([rng.uniform(-40.0, 40.0, 200_000), [0.0, -0.0, 0.05, -0.05, 0.1]])
    omega = rng.uniform(-150.0, 150.0, v.size)
    R, v_eps = rng.uniform(0.2, 0.5, v.size), rng.choice([0.1, 1e-3, 0.5], v.size)
    written_out = (v - R * omega) / np.maximum(np.abs(v), v_eps)
    assert np.array_equal(slip.braking_slip_array(v, omega, R, v_eps), written_out)
    one_at_a_time = [slip.braking_slip(*args) for args in zip(v.tolist(), omega.tolist(), R.tolist(), v_eps.tolist())]
    assert np.array_equal(one_at_a_time, written_out)
    calls = []
    monkeypatch.setattr(slip, "braking_slip", lambda *a: calls.append(a) or 0.3)
    s = pi.sample(pi.PIState(), 30.0, 0.9 * 30.0 / 0.326, 0.0, 0.15, AS_CODED)
    assert s.Tb_cmd == pytest.approx((5800.0 + 320.0) * (0.15 - 0.3)) or s.Tb_cmd == 0.0
    assert s.integral == pytest.approx(320.0 * (0.15 - 0.3))  # the error is the patched slip's
    p = bb.BangBangParams(0.2, 135.58, 0.01, 2033.7, 1.0, 0.001, True, 0.381)
    assert bb.sample(bb.BangBangState(), 30.0, 0.9 * 30.0 / 0.381, p).u == -1.0  # 0.3 > slip_d; true slip 0.1
    assert calls == [(30.0, 0.9 * 30.0 / 0.326, 0.326, 0.1), (30.0, 0.9 * 30.0 / 0.381, 0.381, 0.1)]


def test_a_wheel_sliding_backwards_reads_locked():
    """A spinning car's wheel can slide backwards (v < 0, issue 14's car-split-mu). Wheel-speed sensors and
    a reference speed are unsigned, so the controllers measure slip.measured_braking_slip: locked reads 1
    (braking_slip's sign gives -1, which asked the PI and bang-bang controllers for full pressure), a wheel
    rolling backwards 0, and for v, omega >= 0 it is braking_slip to the last bit."""
    R, v_eps = 0.326, 0.1
    assert slip.measured_braking_slip(-8.0, 0.0, R, v_eps) == 1.0
    assert slip.braking_slip(-8.0, 0.0, R, v_eps) == -1.0
    assert slip.measured_braking_slip(-8.0, -8.0 / R, R, v_eps) == 0.0
    rng = np.random.default_rng(3)
    for v, omega in zip(rng.uniform(0.0, 40.0, 1000).tolist(), rng.uniform(0.0, 130.0, 1000).tolist()):
        assert slip.measured_braking_slip(v, omega, R, v_eps) == slip.braking_slip(v, omega, R, v_eps)
    held = pi.sample(pi.PIState(integral=2000.0, Tb_cmd=2000.0), -8.0, 0.0, 2400.0, 0.15, AS_CODED)
    assert held.Tb_cmd < 2000.0  # slip 1 > 0.15: take torque off, not full pressure
    p = bb.BangBangParams(0.2, 135.58, 0.01, 2033.7, 1.0, 0.001, True, 0.381)
    assert bb.sample(bb.BangBangState(), -8.0, 0.0, p).u == -1.0  # release


def test_every_modulating_cap_is_the_one_law(monkeypatch):
    """"The ABS can only take torque away" is modulation.driver_limit / cap_by_driver for the PI, sliding-mode
    and bang-bang controllers and the actuator; on the demands the FMUs accept (>= 0) it is min(T, T_driver),
    and a negative demand (which only an unchecked caller can give) brakes with 0, not a negative torque."""
    assert modulation.cap_by_driver(2500.0, 1200.0) == 1200.0 and modulation.cap_by_driver(800.0, 1200.0) == 800.0
    assert modulation.cap_by_driver(800.0, -5.0) == 0.0
    monkeypatch.setattr(modulation, "driver_limit", lambda Tb_driver: 123.0)
    pi_mod = pi.PIParams.from_values({**PI_PRESETS["consistent"].values, "Tb_max": 4000.0, "modulating": True,
                                      "R": 0.326})
    assert pi.sample(pi.PIState(), 30.0, 30.0 / 0.326, 2000.0, 0.15, pi_mod).Tb_cmd == 123.0
    assert pi.sample(pi.PIState(), 0.0, 0.0, 2000.0, 0.15, pi_mod).Tb_cmd == 123.0  # below the speed floor
    p = smc.SMCParams.from_values({**SMC_PRESETS["thesis-as-coded"].values, "modulating": True})
    s = smc.sample(smc.SMCState(lam_prev=0.15), 0.0, 25.0, 25.0 / 0.326, 2000.0, 0.15, p)  # rolling: brake
    assert s.Tb_cmd == 123.0
    p = bb.BangBangParams(0.2, 135.58, 0.01, 2033.7, 2.0, 0.001, True, 0.381)
    assert bb.pressure_cap(2000.0, True, p) == 123.0 / 2.0
    a = act.ActuatorParams(0, 0.0, 0.0, 0.0, 4000.0, True, 25.0, 1000.0, 300.0, 300.0, 1500.0)
    assert act.cap_by_driver(2500.0, 1200.0, a) == 123.0 and act.pressure_limit(2000.0, a) == 123.0 / 25.0


# ------------------------------------------------------------------------------- through FMPy
def test_controller_samples_and_holds(instance):
    """Ts = 5 ms under a 1 ms master: the command changes only at t = k Ts, and at a sample instant
    it already reflects the inputs of that instant (read before doStep)."""
    inst = instance("PIController", "abs")
    inst.initialize(v=30.0, omega=30.0 / 0.326, preset="thesis-as-coded")
    commands = []
    for k in range(20):
        omega = (1 - 0.01 * k) * 30.0 / 0.326
        inst.set(omega=omega)
        commands.append(inst.get("Tb_cmd"))
        inst.step(k * 1e-3, 1e-3)
    blocks = np.array(commands).reshape(4, 5)
    assert np.all(blocks == blocks[:, :1])
    assert len(set(blocks[:, 0])) == 4


@pytest.mark.parametrize("model, inputs", [
    ("PIController", dict(v=25.0)),
    ("SlidingModeController", dict(v=25.0, z=-0.002)),
    ("RuleBasedABS", dict(v=25.0)),
    ("BangBangABS", dict(v=25.0)),
])
def test_controller_state_save_restore(instance, model, inputs):
    inst = instance(model, "abs")
    inst.initialize(omega=25.0 / 0.326, Tb_driver=2000.0, **inputs)
    out = "valve" if model == "RuleBasedABS" else "Tb_cmd"
    for k in range(12):
        inst.set(omega=(1 - 0.02 * k) * 25.0 / 0.326)
        inst.step(k * 1e-3, 1e-3)
    saved = inst.get_state()
    blob = inst.serialize_state(saved)
    runs = []
    for restore in (None, saved, "blob"):
        if restore == "blob":
            inst.set_state(inst.deserialize_state(blob))
        elif restore is not None:
            inst.set_state(restore)
        rows = []
        for k in range(12, 60):
            inst.set(omega=(0.75 + 0.2 * math.sin(k / 5)) * 25.0 / 0.326)
            inst.step(k * 1e-3, 1e-3)
            rows.append(inst.get(out, "slip_ref", "active"))
        runs.append(rows)
    assert runs[0] == runs[1] == runs[2]


@pytest.mark.parametrize("model, values, message", [
    ("PIController", dict(Kp=-1.0), "Kp = -1 is out of range: allowed [0, 1e+08]"),
    ("PIController", dict(Ts=0.0), "Ts = 0 is out of range: allowed [1e-06, 1]"),
    ("PIController", dict(preset="aggressive"), "preset = 'aggressive' is not a known value"),
    ("SlidingModeController", dict(Ka=-675.0), "Ka = -675 is out of range"),
    ("SlidingModeController", dict(Ts=-0.005), "Ts = -0.005 is out of range"),
    ("RuleBasedABS", dict(A_plus=4.0), "A_plus = 4 is out of range: allowed (a_plus, inf) = (8, inf) "
                                       "(thresholds out of order: +A must exceed +a)"),
    ("RuleBasedABS", dict(slip_1=1.2), "slip_1 = 1.2 is out of range"),
    ("BangBangABS", dict(T_B=0.0), "T_B = 0 is out of range"),
    ("BangBangABS", dict(slip_d=1.5), "slip_d = 1.5 is out of range"),
    ("PIController", dict(patch_edges=3), "patch_edges = 3 is not a known value: allowed one of 1, 2"),
    ("SlidingModeController", dict(theta_hat=0.0), "theta_hat = 0 is out of range: allowed (0, 1000]"),
])
def test_bad_controller_parameters_give_fmi2error(instance, model, values, message):
    inst = instance(model, "abs")
    with pytest.raises(FmuError) as caught:
        inst.initialize(**values)
    assert caught.value.status == 3
    assert any(message in m for m in caught.value.messages), caught.value.messages


# ------------------------------------------------------------------ one physics object per controller
SAMPLED = ("PIController", "SlidingModeController", "RuleBasedABS", "BangBangABS")


def _defaults(model, **changes):
    """The effective parameter values of a fresh FMU of ``model`` (start values, its default preset)."""
    from abs_cosim.build.builder import load_slave_class
    from abs_physics.presets import apply_preset

    slave = load_slave_class(model)
    values = {v.name: v.start for v in slave.VARIABLES if v.kind == "parameter"} | changes
    return apply_preset(values, slave.PRESETS, slave.DEFAULT_PRESET) if slave.PRESETS else values


@pytest.mark.parametrize("model", SAMPLED)
def test_the_fmu_is_its_registered_physics_object(instance, model):
    """The adapter's PHYSICS is the registered class (the one the reference engine builds),
    and the FMU's outputs are that object's, driven by hand at its samples, to the last bit."""
    from abs_cosim.build.builder import load_slave_class
    from abs_physics.registry import MODELS

    assert load_slave_class(model).PHYSICS is MODELS[model]
    h = 2.0 ** -10  # s: step and sample instants exact in binary, so the by-hand run steps the same h
    settings = {"Ts": 2 * h, **({"modulating": True} if MODELS[model].HAS_MODULATING else {})}
    physics = MODELS[model].from_values(_defaults(model, **settings))
    inst = instance(model, "abs")
    u = {"omega": 25.0 / 0.326, "v": 25.0, "Tb_driver": 1500.0} | ({"z": -0.002} if model == "SlidingModeController" else {})
    inst.initialize(**settings, **u)
    outputs = list(physics.outputs(0.0, physics.initial(u), u))
    x, d = physics.initial(u), physics.initial_discrete(u)
    fmu_rows, hand_rows = [], []
    for k in range(60):
        u = dict(u, omega=(0.8 + 0.15 * math.sin(k / 4)) * 25.0 / 0.326, Tb_driver=1500.0 + 20.0 * k)
        inst.set(**u)
        fmu_rows.append(inst.get(*outputs))
        if k % 2 == 0:
            d = physics.sample(k * h, x, u, d)
        hand_rows.append([physics.outputs(k * h, x, u, d)[name] for name in outputs])
        inst.step(k * h, h)
        x = physics.step(k * h, h, x, u, d)
    assert fmu_rows == hand_rows
    assert len({tuple(r) for r in fmu_rows}) > 10  # the inputs really moved the outputs


@pytest.mark.parametrize("model, values, message", [
    ("PIController", dict(theta_hat=0.0), "theta_hat = 0 is out of range: allowed (0, 1000]"),
    ("PIController", dict(patch_edges=3), "patch_edges = 3 is not a known value: allowed one of 1, 2"),
    ("PIController", dict(Ts=0.0), "Ts = 0 is out of range: allowed [1e-06, 1]"),
    ("SlidingModeController", dict(theta_hat=-1.0), "theta_hat = -1 is out of range: allowed (0, 1000]"),
    ("SlidingModeController", dict(patch_edges=0), "patch_edges = 0 is not a known value"),
    ("RuleBasedABS", dict(Ts=-1.0), "Ts = -1 is out of range"),
    ("BangBangABS", dict(R=0.0), "R = 0 is out of range"),
])
def test_the_physics_object_refuses_what_the_fmu_refuses(model, values, message):
    """Every check is in from_values, so the reference engine (which builds the same object from a
    scenario's values without any FMU taking them) refuses them too."""
    from abs_physics.errors import ParameterError
    from abs_physics.registry import MODELS

    with pytest.raises(ParameterError) as caught:
        MODELS[model].from_values(_defaults(model, **values))
    assert message in str(caught.value)


def test_the_reference_engine_refuses_a_bad_controller_parameter(built_fmus):
    from abs_cosim.engines.reference import Reference
    from abs_cosim.system.loading import load
    from abs_cosim.system.assembly import build_system
    from abs_physics.errors import ParameterError

    system = build_system(load("thesis-pi"))
    try:
        with pytest.raises(ParameterError, match=r"theta_hat = 0 is out of range: allowed \(0, 1000\]"):
            Reference(system).run({"abs": {"theta_hat": 0.0}})
    finally:
        system.close()


def test_pi_resumes_braking_after_a_wheel_slid_backwards():
    # a wheel whose rim runs at twice its centre's speed (lambda = (v - R omega) / |v| = -1; in a spinning car, as
    # a wheel that slid backwards read before slip.measured_braking_slip) is far below the reference: the driver's
    # demand passes and the bumpless integrator tracks cap - K_P e = 2400 - 5800 * 1.4. Rolling again (lambda 0 <
    # lambda*), the command must come back: anti-windup that holds the integrator whenever the command is below 0
    # kept it at 0 N m for good (issue 14, car-split-mu with individual control).
    p = pi.PIParams.from_values({**PI_PRESETS["consistent"].values, "Tb_max": 4000.0, "modulating": True, "R": 0.326})
    s = pi.PIState()
    for _ in range(40):
        s = pi.sample(s, 15.0, 2.0 * 15.0 / 0.326, 2400.0, 0.4, p)
    assert s.Tb_cmd == 2400.0 and s.integral == pytest.approx(2400.0 - 5800.0 * 1.4)
    for _ in range(200):
        s = pi.sample(s, 10.0, 10.0 / 0.326, 2400.0, 0.2, p)
    assert s.Tb_cmd == 2400.0 and not s.active  # the wheel rolls below lambda*: the driver's demand passes again
