"""Type-approval criteria (issue 14 item 3), each on a hand-made trace whose value is known."""

import math

import numpy as np
import pytest

from abs_cosim.measure import approval


def test_the_braking_rate_of_a_constant_deceleration_is_that_deceleration_in_g():
    """v = 27.78 - a t with a = 7.0 m/s2: 40 -> 20 km/h takes (5.556 m/s) / a, so z = a / g exactly."""
    t = np.arange(0.0, 4.0, 1e-3)
    v = np.maximum(27.78 - 7.0 * t, 0.0)
    assert approval.braking_rate(t, v) == pytest.approx(7.0 / approval.G, rel=1e-9)
    assert approval.braking_rate(t, np.full_like(t, 10.0)) is None  # starts below 40 km/h
    assert approval.braking_rate(t, np.maximum(27.78 - 2.0 * t, 8.0)) is None  # never down to 20 km/h


@pytest.mark.parametrize("z_al, k_m, eps, passed", [(0.70, 0.80, 0.875, True), (0.50, 0.80, 0.625, False),
                                                    (0.84, 0.80, 1.05, True), (None, 0.80, None, None)])
def test_adhesion_utilisation_is_z_al_over_k_m_and_passes_at_three_quarters(z_al, k_m, eps, passed):
    c = approval.adhesion_utilisation(z_al, k_m)
    assert (c.value == pytest.approx(eps) if eps is not None else c.value is None) and c.passed is passed
    assert c.limit == 0.75


def test_the_longest_lock_counts_only_above_15_kmh_and_only_unbroken():
    """A wheel locked from 1.0 to 1.3 s (0.3 s) and again from 2.0 s to the stop; the car falls below
    15 km/h at 2.2 s, so the second lock counts 0.2 s; a 40 ms lock of another wheel is shorter."""
    h = 1e-3
    t = np.arange(0.0, 3.0, h)
    v = 20.0 - (20.0 - 15.0 / 3.6) * t / 2.2  # 15 km/h at 2.2 s
    fl = np.where(((t >= 1.0) & (t < 1.3)) | (t >= 2.0), 1.0, 0.1)
    rr = np.where((t >= 0.5) & (t < 0.54), 1.0, 0.1)
    assert approval.longest_lock_above(t, v, {"fl": fl, "rr": rr}) == pytest.approx(0.3, abs=1.5 * h)
    assert approval.longest_lock_above(t, v, {"fl": np.where(t >= 2.0, 1.0, 0.1)}) == pytest.approx(0.2, abs=1.5 * h)
    short = approval.no_lock(t, v, {"rr": rr})
    assert short.passed and short.value == pytest.approx(0.04, abs=1.5 * h)
    assert not approval.no_lock(t, v, {"fl": fl}).passed


def test_the_steering_corrections_are_the_largest_angles_in_and_after_the_first_2_s():
    t = np.arange(0.0, 6.0, 1e-3)
    delta = np.radians(np.where(t < 1.5, 100.0 * np.sin(2 * math.pi * t), -250.0 * (t > 4.0)))
    early, overall = approval.steering_corrections(t, delta, onset=0.5)
    assert early == pytest.approx(100.0, rel=1e-6) and overall == pytest.approx(250.0)
    first, total = approval.steering(t, delta, onset=0.5)
    assert first.passed and not total.passed and (first.limit, total.limit) == (120.0, 240.0)


def test_the_lane_excursion_of_a_car_offset_and_yawed():
    """A 4.5 m long, 1.8 m wide body (2.5 m ahead of its reference point, 2.0 behind) 0.4 m left of the
    line and yawed 10 deg: its front-left corner is 0.4 + 2.5 sin(10 deg) + 0.9 cos(10 deg) from the line."""
    psi = math.radians(10.0)
    far = approval.lane_excursion([0.0, 5.0], [0.0, 0.4], [0.0, psi], 2.5, 2.0, 0.9)
    assert far == pytest.approx(0.4 + 2.5 * math.sin(psi) + 0.9 * math.cos(psi), rel=1e-12)
    lane = approval.in_lane([0.0, 5.0], [0.0, 0.4], [0.0, psi], 2.5, 2.0, 0.9)
    assert lane.limit == 1.75 and lane.passed == (far <= 1.75)
    # the lane's line need not be the X axis: the same car about a line at 30 deg through (1, 2)
    line = (1.0, 2.0, math.radians(30.0))
    c, s = math.cos(line[2]), math.sin(line[2])
    X, Y = 1.0 + 5.0 * c - 0.4 * s, 2.0 + 5.0 * s + 0.4 * c
    assert approval.lane_excursion([X], [Y], [line[2] + psi], 2.5, 2.0, 0.9, line) == pytest.approx(far, rel=1e-12)


def test_run_approval_searches_k_m_and_judges_the_run(built_fmus, tmp_path, capsys):
    """car-straight-dry with PI at every wheel, --approval: k_M is searched without ABS on the same dry road,
    and it never exceeds what the Magic Formula tires' peak friction allows (mu_peak is at most 1.123, at
    1 kN, and falls with the load: 1.059 at 4 kN), nor falls far below it; a trial above k_M's demand locked
    a wheel and none at or below it did; the PI car's adhesion utilisation passes (measured 0.905)."""
    import json

    from abs_cosim.apps.cli import main

    out = tmp_path / "run"
    assert main(["run", "car-straight-dry", "--controller", "pi", "--approval", "--no-plots", "--json",
                 "--out", str(out)]) == 0
    said = json.loads(capsys.readouterr().out)
    card = json.loads((out / "scorecard.json").read_text())
    k_m = card["k_M"]
    assert 0.9 * 1.0588 < k_m < 1.1227
    assert all(locked for level, _, locked in card["k_M_trials"] if level > card["k_M_level_Nm"])
    assert not any(locked for level, _, locked in card["k_M_trials"] if level <= card["k_M_level_Nm"])
    by_name = {c["name"]: c for c in said["scorecard"]}
    eps = by_name["adhesion utilisation"]
    assert eps["passed"] and eps["value"] == pytest.approx(0.905, abs=0.01)
    assert by_name["longest wheel lock above 15 km/h"] == {"name": "longest wheel lock above 15 km/h",
                                                         "value": 0.0, "limit": 0.1, "unit": "s", "passed": True}


def test_approval_needs_a_car(built_fmus, tmp_path, capsys):
    from abs_cosim.apps.cli import main

    assert main(["run", "panic-dry", "--approval", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--approval: scenario panic-dry has no four-wheel car" in err


def test_the_scorecard_of_a_metrics_dict():
    """Two criteria on every car run, three more on a mu-split; a run without the car's metrics has none."""
    m = {"braking_rate_z": 0.81, "lock_above_15kmh_s": 0.12, "steering_correction_2s_deg": 90.0,
         "steering_wheel_peak_deg": 250.0, "lane_excursion_m": 1.6}
    plain = approval.scorecard(m, k_m=0.9)
    assert [(c.name, round(c.value, 6), c.passed) for c in plain] == [
        ("adhesion utilisation", 0.9, True), ("longest wheel lock above 15 km/h", 0.12, False)]
    split = approval.scorecard(m, k_m=None, split=True)
    assert [c.passed for c in split] == [None, False, True, False, True]
    assert approval.scorecard({"stopping_distance_m": 40.0}) == []
