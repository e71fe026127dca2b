"""QuarterCar, BrakeActuator, Road and Driver FMUs through FMPy: physics, state, errors."""

import fmpy
import numpy as np
import pytest

from abs_cosim.fmi.fmu import FmuError
from abs_physics import actuator as act
from abs_physics import quarter_car as car
from abs_physics.presets import QUARTER_CAR_PRESETS

from conftest import ALL_MODELS


@pytest.mark.parametrize("model", ALL_MODELS)
def test_every_fmu_simulates_with_no_argument(built_fmus, model):
    result = fmpy.simulate_fmu(str(built_fmus[model]))
    assert len(result) > 10
    assert all(np.all(np.isfinite(result[name])) for name in result.dtype.names)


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


@pytest.mark.parametrize("model, values, message", [
    ("QuarterCar", dict(J=0.0), "J = 0 is out of range"),
    ("QuarterCar", dict(m_eq=600.0), "m_eq = 600 is out of range: allowed [0, 415)"),
    ("QuarterCar", dict(slip0=1.5), "slip0 = 1.5 is out of range: allowed [0, 1]"),
    ("QuarterCar", dict(preset="sports"), "preset = 'sports' is not a known value"),
    ("BrakeActuator", dict(tau=-0.01), "tau = -0.01 is out of range"),
    ("BrakeActuator", dict(valve=3), "valve = 3 is not a known value: allowed one of -2, -1, 0, 1, 2"),
    ("Road", dict(table="0 1; 10"), "table = '0 1; 10' is out of range"),
    ("Road", dict(theta_constant=0.0), "theta_constant = 0 is out of range: allowed (0, inf)"),
    ("Driver", dict(profile="pulse"), "profile = 'pulse' is not a known value"),
    ("Driver", dict(profile="ramp", rate=0.0), "rate = 0 is out of range"),
])
def test_bad_values_give_fmi2error(instance, model, values, message):
    inst = instance(model)
    with pytest.raises(FmuError) as caught:
        inst.initialize(**values)
    assert caught.value.status == 3 and any(message in m for m in caught.value.messages), caught.value.messages


def test_negative_brake_torque_is_refused(instance):
    inst = instance("QuarterCar")
    inst.initialize()
    with pytest.raises(FmuError) as caught:
        inst.set(Tb=-10.0)
    assert "Tb = -10 is out of range: allowed [0, inf)" in caught.value.messages[-1]


def test_actuator_lag_and_driver_cap(instance):
    inst = instance("BrakeActuator")
    inst.initialize(tau=0.02, rate_apply=40000.0, modulating=True, Tb_cmd=2000.0, Tb_driver=3000.0)
    p = act.ActuatorParams(mode=0, tau=0.02, rate_apply=40000.0, rate_release=0.0, Tb_max=4000.0, modulating=True,
                           K_p=25.0, fast_build=1000.0, slow_build=300.0, slow_dump=300.0, fast_dump=1500.0)
    torque = 0.0
    for k in range(50):
        inst.step(k * 2e-3, 2e-3)
        torque = act.torque_step(torque, 2000.0, 2e-3, p)
        assert inst.get("Tb") == pytest.approx(torque, rel=1e-13)
    inst.set(Tb_driver=800.0)  # the driver eases off: the ABS may never exceed the demand
    assert inst.get("Tb") == 800.0 and inst.get("p") == pytest.approx(32.0)


def test_actuator_valve_mode(instance):
    inst = instance("BrakeActuator")
    inst.initialize(mode=1, valve=2, Tb_driver=4000.0)
    for k in range(10):
        inst.step(k * 1e-3, 1e-3)
    assert inst.get("p") == pytest.approx(10.0) and inst.get("Tb") == pytest.approx(250.0)
    inst.set(valve=-1)
    for k in range(10, 20):
        inst.step(k * 1e-3, 1e-3)
    assert inst.get("p") == pytest.approx(7.0)


def test_road_table_and_presets(instance):
    road = instance("Road")
    road.initialize(table="0 1; 20 8", interpolation=0)
    values = []
    for x in (0.0, 19.99, 20.0, 35.0):
        road.set(x=x)
        values.append(road.get("theta"))
    assert values == [1.0, 1.0, 8.0, 8.0]
    wet = instance("Road", "wet")
    wet.initialize(preset="wet")
    assert wet.get("theta") == pytest.approx(1.33)


def test_driver_fig_4_2_second_timing(instance):
    inst = instance("Driver")
    inst.initialize(fig42_timing=2)
    seen = {}
    for k in range(2000):
        t = k * 1e-3
        seen[round(t, 3)] = inst.get("Tb_driver")
        inst.step(t, 1e-3)
    assert [seen[t] for t in (0.55, 0.65, 1.0, 1.25, 1.5, 1.85)] == pytest.approx([200, 1100, 2000, 1000, 0, 500])
