"""The brake coordinator (issue 14 item 1): per-axle strategies on hand-made commands, the yaw-moment
build-up delay against its closed form, the axles' worse wheels, and the FMU equal to its physics."""

import math

import pytest

from abs_physics import brake_coordinator as bc
from abs_physics.errors import ParameterError

MU_SPLIT = {"Tb_cmd_fl": 2400.0, "Tb_cmd_fr": 300.0, "Tb_cmd_rl": 960.0, "Tb_cmd_rr": 120.0}
ZERO = {**{f"{p}_{c}": 0.0 for p in ("Tb_cmd", "v", "omega") for c in bc.CORNERS},
        **{f"valve_{c}": 0 for c in bc.CORNERS}}


def coordinator(**values):
    return bc.BrakeCoordinator.from_values({**bc.BrakeCoordinator.DEFAULTS, **values})


def out(model, tau=0.0, **inputs):
    return model.outputs(0.0, [tau], {**ZERO, **inputs})


@pytest.mark.parametrize("strategy, expected, mode", [
    ("individual", (2400.0, 300.0, 960.0, 120.0), 0b0000),
    ("select-low", (300.0, 300.0, 120.0, 120.0), 0b0101),
    ("select-high", (2400.0, 2400.0, 960.0, 960.0), 0b1010),
    ("individual-front-select-low-rear", (2400.0, 300.0, 120.0, 120.0), 0b0100),
])
def test_each_strategy_on_a_mu_split_command(strategy, expected, mode):
    o = out(coordinator(strategy=strategy), **MU_SPLIT)
    assert tuple(o[f"Tb_cmd_out_{c}"] for c in bc.CORNERS) == expected
    assert o["mode"] == mode  # the wheels whose command it changed


def test_an_axle_strategy_overrides_the_strategys():
    o = out(coordinator(strategy="individual", front_axle="select-high", rear_axle=""), **MU_SPLIT)
    assert tuple(o[f"Tb_cmd_out_{c}"] for c in bc.CORNERS) == (2400.0, 2400.0, 960.0, 120.0)


def test_valve_states_take_the_more_releasing_under_select_low():
    valves = {"valve_fl": 2, "valve_fr": -1, "valve_rl": 0, "valve_rr": -2}
    low = out(coordinator(strategy="select-low"), **valves)
    high = out(coordinator(strategy="select-high"), **valves)
    assert [low[f"valve_out_{c}"] for c in bc.CORNERS] == [-1, -1, -2, -2]
    assert [high[f"valve_out_{c}"] for c in bc.CORNERS] == [2, 2, 0, 0]
    assert low["mode"] == 0b0101 and high["mode"] == 0b1010  # fl, rl lowered; fr, rr raised


@pytest.mark.parametrize("strategy", list(bc.STRATEGIES))
@pytest.mark.parametrize("ymb", [False, True])
def test_equal_commands_pass_unchanged_whatever_the_strategy(strategy, ymb):
    """A uniform road: both wheels of an axle ask the same, and no strategy or delay changes anything."""
    same = {"Tb_cmd_fl": 1700.0, "Tb_cmd_fr": 1700.0, "Tb_cmd_rl": 650.0, "Tb_cmd_rr": 650.0,
            "valve_fl": 1, "valve_fr": 1, "valve_rl": -2, "valve_rr": -2}
    for tau in (0.0, 0.05, 0.3, 2.0):
        o = out(coordinator(strategy=strategy, ymb=ymb), tau, **same)
        assert all(o[f"Tb_cmd_out_{c}"] == same[f"Tb_cmd_{c}"] for c in bc.CORNERS)
        assert all(o[f"valve_out_{c}"] == same[f"valve_{c}"] for c in bc.CORNERS)
        assert o["mode"] == 0


def test_the_yaw_moment_delay_follows_its_closed_form_through_a_stop():
    """Constant mu-split commands from t = 0 (differing from the start), stepped at 1 ms: the front high wheel
    gets the low one's
    300 N m plus D = 300 N m for the 0.1 s hold, then 2000 N m/s more, until the 2100 N m difference is
    reached at tau = 0.1 + 1800 / 2000 = 0.9 s; the low wheel and the rear are never touched."""
    m = coordinator(strategy="individual", ymb=True)
    u = {**ZERO, **MU_SPLIT}
    x, h = [0.0], 1e-3
    for k in range(1200):
        t = k * h
        o = m.outputs(t, x, u)
        expected = min(2400.0, 300.0 + 300.0 + 2000.0 * max(0.0, t - 0.1))
        assert o["Tb_cmd_out_fl"] == pytest.approx(expected, rel=1e-12, abs=1e-9), t
        assert (o["Tb_cmd_out_fr"], o["Tb_cmd_out_rl"], o["Tb_cmd_out_rr"]) == (300.0, 960.0, 120.0)
        assert o["braking_time"] == pytest.approx(t, abs=1e-12)
        x = m.step(t, h, x, u)
    assert o["mode"] == 0  # at 1.2 s the difference is allowed in full


def test_the_delay_clock_runs_only_while_the_front_commands_differ():
    m = coordinator(ymb=True, ymb_threshold=10.0)
    assert m.step(0.0, 0.5, [0.2], {**ZERO, "Tb_cmd_fl": 2000.0, "Tb_cmd_fr": 1991.0}) == [0.2]
    assert m.step(0.0, 0.5, [0.2], {**ZERO, "Tb_cmd_fl": 2000.0, "Tb_cmd_fr": 1989.0}) == [0.7]
    assert m.derivatives(0.0, [0.0], {**ZERO, "Tb_cmd_fr": 11.0}) == [1.0]
    assert m.derivatives(0.0, [0.3], {**ZERO}) == [0.0]  # equal again: the clock holds, never resets


def test_the_axles_worse_wheel_is_the_one_with_the_larger_braking_slip():
    R = bc.BrakeCoordinator.DEFAULTS["R"]
    o = out(coordinator(), v_fl=20.0, omega_fl=0.9 * 20.0 / R, v_fr=20.2, omega_fr=0.7 * 20.2 / R,
            v_rl=19.0, omega_rl=0.95 * 19.0 / R, v_rr=19.1, omega_rr=0.99 * 19.1 / R)
    assert (o["v_front"], o["omega_front"]) == (20.2, 0.7 * 20.2 / R)  # slip 0.3 against 0.1
    assert (o["v_rear"], o["omega_rear"]) == (19.0, 0.95 * 19.0 / R)  # 0.05 against 0.01
    o = out(coordinator(), v_fl=-3.0, omega_fl=0.0, v_fr=20.2, omega_fr=0.7 * 20.2 / R,
            v_rl=19.0, omega_rl=0.95 * 19.0 / R, v_rr=19.1, omega_rr=0.99 * 19.1 / R)
    assert (o["v_front"], o["omega_front"]) == (-3.0, 0.0)  # locked, sliding backwards: slip 1, not -1


@pytest.mark.parametrize("values, message", [
    ({"strategy": "select-middle"}, "strategy = 'select-middle'"),
    ({"rear_axle": "select-lowest"}, "rear_axle = 'select-lowest'"),
    ({"ymb_rate": -1.0}, "ymb_rate"),
])
def test_bad_parameters_are_refused_by_name(values, message):
    with pytest.raises(ParameterError) as err:
        coordinator(**values)
    assert message in str(err.value)


def test_the_fmu_is_its_physics(instance):
    """Through the binary: the mu-split commands with the delay on, stepped 0.4 s, equal the physics."""
    inst = instance("BrakeCoordinator")
    inst.setup(0.0)
    inst.enter_initialization()
    inst.set(ymb=True, strategy="individual-front-select-low-rear")
    inst.exit_initialization()
    inst.set(**MU_SPLIT)
    m = coordinator(ymb=True, strategy="individual-front-select-low-rear")
    u, x = {**ZERO, **MU_SPLIT}, [0.0]
    for k in range(400):
        inst.step(k * 1e-3, 1e-3)
        x = m.step(k * 1e-3, 1e-3, x, u)
    want = m.outputs(0.4, x, u)
    got = inst.get("Tb_cmd_out_fl", "Tb_cmd_out_fr", "Tb_cmd_out_rl", "Tb_cmd_out_rr", "mode", "braking_time")
    assert list(got) == pytest.approx([want[f"Tb_cmd_out_{c}"] for c in bc.CORNERS] + [want["mode"],
                                                                                        want["braking_time"]],
                                      rel=1e-12)
    assert math.isclose(got[0], 300.0 + 300.0 + 2000.0 * 0.3, rel_tol=1e-9)  # D at tau = 0.4 s
