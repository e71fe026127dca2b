"""The quarter car: its physics (friction brake: lock, hold, release; no negative omega; stops; presets),
its physics object, and its FMU through FMPy (steps as the physics, state save/restore, refused inputs)."""

import math

import numpy as np
import pytest

from abs_cosim.fmi.fmu import FmuError
from abs_physics import quarter_car as car
from abs_physics.errors import ParameterError
from abs_physics.presets import QUARTER_CAR_PRESETS


def params(preset, **changes):
    values = {**QUARTER_CAR_PRESETS[preset].values, **changes}
    return car.QuarterCarParams(**{k: values[k] for k in car.QuarterCarParams.__dataclass_fields__}).validated()


CH5 = params("thesis-ch5-as-coded")


def test_presets_hold_the_thesis_numbers():
    ch4, ch5, consistent = (params(p) for p in ("thesis-ch4-as-coded", "thesis-ch5-as-coded", "consistent"))
    assert ch4.J == pytest.approx(13.75) and ch5.J == pytest.approx(2.905)          # erratum 2
    assert ch4.Ca == pytest.approx(0.25 * 0.539 * 2.04) and ch5.Ca == 0.2749        # erratum 3
    assert consistent.Ca == pytest.approx(0.25 * 0.5 * 1.23 * 0.539 * 2.04)
    assert ch4.m_eq == pytest.approx(75.0) and ch4.axle == 1                        # erratum 5
    assert consistent.m_eq == pytest.approx(150.0) and ch5.axle == 0 and ch5.rolling == 0
    assert ch4.m == consistent.m == 415.0


def test_wheel_locks_exactly_when_the_torques_say():
    """Constant torques: omega falls linearly and sticks at 0 at t = omega0 J / (Tb - R|Fx|)."""
    Fx, Tb, omega0 = -2000.0, 3000.0, 50.0
    rate = (Tb - CH5.R * abs(Fx)) / CH5.J
    t_lock = omega0 / rate
    before = car.step(car.CarState(20.0, omega0, 0.0), Fx, Tb, 4071.0, 0.9 * t_lock, CH5)
    assert before.omega == pytest.approx(omega0 - rate * 0.9 * t_lock, rel=1e-12)
    after = car.step(car.CarState(20.0, omega0, 0.0), Fx, Tb, 4071.0, 0.1, CH5)
    assert after.omega == 0.0


def test_locked_wheel_is_held_then_released():
    state = car.CarState(15.0, 0.0, 0.0)
    Fx = -3000.0  # tire torque R|Fx| = 978 N m
    held = car.step(state, Fx, 1000.0, 4071.0, 0.01, CH5)
    assert held.omega == 0.0  # the brake holds: 1000 >= 978
    released = car.step(state, Fx, 500.0, 4071.0, 0.01, CH5)
    assert released.omega == pytest.approx(0.01 * (CH5.R * 3000.0 - 500.0) / CH5.J, rel=1e-12)


def test_omega_and_v_never_negative_and_never_nan():
    rng = np.random.default_rng(1)
    p = params("thesis-ch4-as-coded")
    state = car.CarState(1.0, 3.0, 0.0)
    for _ in range(3000):
        Fx = rng.uniform(-6000.0, 500.0)
        Tb = rng.uniform(0.0, 3000.0)
        state = car.step(state, Fx, Tb, 4000.0, rng.choice([1e-4, 1e-3, 1e-2]), p)
        assert state.omega >= 0.0 and state.v >= 0.0
        assert all(math.isfinite(x) for x in (state.v, state.omega, state.x))


def test_body_that_stops_within_a_step_stays_stopped():
    p = params("thesis-ch5-as-coded", Ca=0.0)
    v0, Fx = 0.3, -4000.0
    a = Fx / p.m
    stopped = car.step(car.CarState(v0, 0.0, 0.0), Fx, 3000.0, 4071.0, 0.1, p)
    assert stopped.v == 0.0
    assert stopped.x == pytest.approx(v0**2 / (2 * abs(a)), rel=1e-9)


def test_constant_deceleration_is_exact():
    p = params("thesis-ch5-as-coded", Ca=0.0)
    s = car.step(car.CarState(20.0, 60.0, 0.0), -2000.0, 0.0, 4071.0, 0.5, p)
    a = -2000.0 / p.m
    assert s.v == pytest.approx(20.0 + a * 0.5, rel=1e-13)
    assert s.x == pytest.approx(20.0 * 0.5 + 0.5 * a * 0.25, rel=1e-13)


def test_load_transfer_loop_closed_form():
    p = params("consistent")
    for mu in (-1.1, -0.6, 0.0, 0.3):
        Fz = car.coupled_normal_load(mu, 25.0, p)
        ax = car.body_acceleration(mu * Fz, 25.0, p)
        assert Fz == pytest.approx(car.normal_load(ax, p), rel=1e-13)
    assert car.coupled_normal_load(-0.8, 25.0, p) > p.m * p.g  # braking loads the front wheel


def test_rolling_moments():
    ch4, consistent = params("thesis-ch4-as-coded"), params("consistent")
    v = 20.0
    coded = 0.326 * (0.01 + 3.24 * 0.005 * (2.237 * v) ** 2.5)       # Appendix C's term, N m
    eq_4_5 = 0.326 * (0.01 + 3.24 * 0.005 * (2.237 * v / 100) ** 2.5) * 4000.0
    assert car.rolling_moment(v, 4000.0, ch4) == pytest.approx(coded, rel=1e-14)
    assert car.rolling_moment(v, 4000.0, consistent) == pytest.approx(eq_4_5, rel=1e-14)
    assert coded == pytest.approx(70.8, abs=0.1) and eq_4_5 == pytest.approx(15.9, abs=0.1)


@pytest.mark.parametrize("bad", [dict(J=0.0), dict(m=-1.0), dict(m_eq=500.0), dict(axle=2), dict(rolling=3)])
def test_bad_parameters(bad):
    values = {**QUARTER_CAR_PRESETS["consistent"].values, **bad}
    with pytest.raises(ParameterError, match=next(iter(bad))):
        car.QuarterCarParams(**{k: values[k] for k in car.QuarterCarParams.__dataclass_fields__}).validated()


def car_model(preset="thesis-ch5-as-coded", **changes):
    return car.QuarterCar.from_values({**QUARTER_CAR_PRESETS[preset].values, "v0": 20.0, "slip0": 0.0, **changes})


@pytest.mark.parametrize("changes, message", [
    (dict(v0=-1.0), r"v0 = -1 is out of range: allowed \[0, 100\]"),
    (dict(slip0=1.5), r"slip0 = 1.5 is out of range: allowed \[0, 1\]"),
    (dict(J=0.0), "J = 0 is out of range"),
])
def test_quarter_car_object_checks_its_parameters(changes, message):
    with pytest.raises(ParameterError, match=message):
        car_model(**changes)


def test_the_stick_and_stop_rules():
    assert car.wheel_turns(1e-9, 0.0, 500.0)                         # turning: whatever the torques
    assert not car.wheel_turns(0.0, 500.0, 500.0)                    # standing, held: the friction holds
    assert car.wheel_turns(0.0, 500.1, 500.0)                        # the tire torque outgrows it
    assert car.body_stopped(0.0, 0.0) and car.body_stopped(0.0, -3000.0)
    assert not car.body_stopped(0.0, 10.0) and not car.body_stopped(1e-9, -3000.0)


def test_quarter_car_object_one_car_for_both_engines():
    """x = [distance, v, omega]; omega0 = (1 - slip0) v0 / R once; step is quarter_car.step with F_z from
    the state; the reference's lock is the discrete state that events switch by the same stick rule."""
    m = car_model(slip0=0.25)
    u = {"Fx": -3000.0, "Tb": 1200.0}
    assert m.initial(u) == [0.0, 20.0, 0.75 * 20.0 / CH5.R] and m.initial_discrete(u) is False
    out = m.outputs(0.0, [1.0, 20.0, 50.0], u)
    ax = car.body_acceleration(-3000.0, 20.0, CH5)
    assert out == {"x": 1.0, "v": 20.0, "omega": 50.0, "ax": ax, "Fz": car.normal_load(ax, CH5)}
    s = car.step(car.CarState(20.0, 50.0, 1.0), -3000.0, 1200.0, out["Fz"], 2e-3, CH5)
    assert m.step(0.0, 2e-3, [1.0, 20.0, 50.0], u) == [s.x, s.v, s.omega]
    tire, resist = m.torques([1.0, 20.0, 50.0], u)
    assert m.derivatives(0.0, [1.0, 20.0, 50.0], u, False) == [20.0, ax, (tire - resist) / CH5.J]
    assert m.derivatives(0.0, [1.0, 20.0, 0.0], u, True) == [20.0, ax, 0.0]          # locked: held
    assert m.derivatives(0.0, [1.0, 0.0, 0.0], u, True) == [0.0, 0.0, 0.0]           # stopped: stays
    lock, unlock = m.events()
    assert (lock.direction, unlock.direction) == (-1, 1)
    assert lock.fn(0.0, [1.0, 20.0, 3.0], u, False) == 3.0 and lock.fn(0.0, [1.0, 20.0, 0.0], u, True) == 1.0
    # the brake (1200 N m) holds the tire torque R * 3000 = 900 N m: it locks and stays locked
    assert lock.on(0.0, [1.0, 20.0, 1e-12], u, False) == ([1.0, 20.0, 0.0], True)
    assert unlock.fn(0.0, [1.0, 20.0, 0.0], u, True) == tire - resist < 0 and unlock.fn(0, [1, 20, 0], u, False) == -1
    # a brake too weak for the tire torque: the wheel reaches 0 and turns on at once
    assert lock.on(0.0, [1.0, 20.0, 0.0], {**u, "Tb": 100.0}, False) == ([1.0, 20.0, 0.0], False)
    assert unlock.on(0.0, [1.0, 20.0, 0.0], u, True) == ([1.0, 20.0, 0.0], False)
    locked_start = car_model(slip0=1.0)
    assert locked_start.initial(u)[2] == 0.0 and locked_start.initial_discrete(u) is True
    assert car_model(slip0=1.0).initial_discrete({"Fx": -3000.0, "Tb": 0.0}) is False  # it spins up at once


def car_params(preset):
    values = QUARTER_CAR_PRESETS[preset].values
    return car.QuarterCarParams(**{k: values[k] for k in car.QuarterCarParams.__dataclass_fields__})


def test_quarter_car_steps_as_the_physics(instance):
    inst = instance("QuarterCar", "car")
    inst.initialize(preset="thesis-ch4-as-coded", v0=25.0)
    p = car_params("thesis-ch4-as-coded")
    state = car.CarState(25.0, 25.0 / p.R, 0.0)
    t = 0.0
    for k in range(1000):
        Fx, Tb = -2500.0 - k, 1500.0 + 3 * k
        inst.set(Fx=Fx, Tb=Tb)
        Fz = inst.get("Fz")
        assert Fz == pytest.approx(car.normal_load(car.body_acceleration(Fx, state.v, p), p), rel=1e-13)
        inst.step(t, 1e-3)
        t += 1e-3
        state = car.step(state, Fx, Tb, Fz, 1e-3, p)
    assert inst.get("v", "omega", "x") == pytest.approx([state.v, state.omega, state.x], rel=1e-13)
    assert inst.get("omega") == 0.0  # the brake torque outgrew the tire's: locked before 1 s


def test_quarter_car_state_save_restore(instance):
    inst = instance("QuarterCar", "car")
    inst.initialize(v0=20.0)
    inst.set(Fx=-3000.0, Tb=1200.0)
    for k in range(10):
        inst.step(k * 1e-3, 1e-3)
    saved = inst.get_state()
    runs = []
    for _ in range(2):
        inst.set_state(saved)
        rows = []
        for k in range(10, 40):
            inst.set(Tb=1200.0 + 50 * k)
            inst.step(k * 1e-3, 1e-3)
            rows.append(inst.get("v", "omega", "x", "Fz"))
        runs.append(rows)
    assert runs[0] == runs[1]


def test_negative_brake_torque_is_refused(instance):
    inst = instance("QuarterCar")
    inst.initialize()
    with pytest.raises(FmuError) as caught:
        inst.set(Tb=-10.0)
    assert "Tb = -10 is out of range: allowed [0, 1e+06]" in caught.value.messages[-1]
