"""Four-wheel car scenarios (issue 13 items 5-6): per-corner templates in scenario files, the car's metrics
against closed forms (ECE R13-H's MFDD under constant deceleration), the shipped car scenarios against the
reference engine, and an ABS controller per wheel."""

import math
import re
import textwrap

import numpy as np
import pytest

from abs_cosim.analysis.controllers import CONTROLLERS, with_controller
from abs_cosim.measure import car_metrics
from abs_cosim.system import corners
from abs_cosim.system.assembly import build_system
from abs_cosim.system.loading import load
from abs_cosim.system.scenario import ScenarioError, from_dict


# ------------------------------------------------------------------ templates
def test_a_template_stands_for_one_line_per_corner():
    data = {"connections": ["car.vx_{c} -> tire_{c}.v", "driver.Tb_driver -> car.Tb"],
            "simulation": {"record": ["tire_{c}.kappa", "car.X"], "open_inputs": ["act_{c}.valve"]},
            "components": {"tire_{c}": {"fmu": "MagicFormulaTire", "parameters": {"R": 0.3}},
                           "act_{c}": {"fmu": "BrakeActuator",
                                       "parameters": {"demand_share": {"fl": 1.0, "fr": 1.0, "rl": 0.4, "rr": 0.4},
                                                      "tau": 0.01}},
                           "car": {"fmu": "TwoAxleCar"}}}
    out = corners.expand(data, "test")
    assert out["connections"] == ["car.vx_fl -> tire_fl.v", "car.vx_fr -> tire_fr.v", "car.vx_rl -> tire_rl.v",
                                  "car.vx_rr -> tire_rr.v", "driver.Tb_driver -> car.Tb"]
    assert out["simulation"]["record"] == ["tire_fl.kappa", "tire_fr.kappa", "tire_rl.kappa", "tire_rr.kappa", "car.X"]
    assert list(out["components"]) == ["tire_fl", "tire_fr", "tire_rl", "tire_rr",
                                       "act_fl", "act_fr", "act_rl", "act_rr", "car"]
    assert [out["components"][f"act_{c}"]["parameters"]["demand_share"] for c in corners.CORNERS] == [1, 1, .4, .4]
    assert out["components"]["act_rl"]["parameters"]["tau"] == 0.01
    front = corners.expand({"corners": ["fl", "fr"], "connections": ["a.x_{c} -> b_{c}.y"]}, "test")
    assert front["connections"] == ["a.x_fl -> b_fl.y", "a.x_fr -> b_fr.y"]


@pytest.mark.parametrize("data, message", [
    ({"components": {"tire_{c}": {"fmu": "X", "parameters": {"R": {"fl": 1, "fr": 1}}}}},
     "parameter R per corner needs a value for each of fl, fr, rl, rr; it has fl, fr"),
    ({"components": {"tire_{c}": {"fmu": "X"}, "tire_rl": {"fmu": "Y"}}},
     "component 'tire_rl' is given both by itself and by 'tire_{c}'"),
    ({"corners": ["fl", "fl"]}, "corners must be a list of distinct names"),
])
def test_a_malformed_template_is_refused_with_what_is_wrong(data, message):
    with pytest.raises(ScenarioError, match=re.escape(message)):
        from_dict(data, "mine")


def test_a_child_changes_one_wheel_of_its_base(built_fmus, tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text(textwrap.dedent("""
        extends = "car-straight-dry"
        [components.road_fr]
        parameters = { preset = "ice" }
    """))
    sc = load(str(path))
    assert sc.components["road_fr"].parameters == {"preset": "ice"}
    assert sc.components["road_fl"].parameters == {"preset": "dry"}


# -------------------------------------------------------------------- metrics
def test_mfdd_under_constant_deceleration_is_that_deceleration():
    """ECE R13-H's d_m = (v_b^2 - v_e^2) / (2 (s_e - s_b)) between 0.8 v0 and 0.1 v0: under constant a it is a,
    whatever the samples' spacing (s is exact, v linear in t)."""
    a, v0 = 7.3, 27.78
    t = np.linspace(0.0, v0 / a, 977)
    v = v0 - a * t
    s = v0 * t - 0.5 * a * t * t
    assert car_metrics.mfdd(v, s, v0) == pytest.approx(a, rel=1e-5)
    # a deceleration that builds up over the first 0.5 s does not count: MFDD is the fully developed part
    ramp = np.minimum(t / 0.5, 1.0)
    dt = t[1] - t[0]
    v2 = v0 - np.concatenate([[0.0], np.cumsum(0.5 * (ramp[1:] + ramp[:-1]) * a * dt)])
    s2 = np.concatenate([[0.0], np.cumsum(0.5 * (v2[1:] + v2[:-1]) * dt)])
    assert car_metrics.mfdd(v2, s2, v0) == pytest.approx(a, rel=2e-3)
    assert car_metrics.mfdd(v[:10], s[:10], v0) is None  # never slowed to 0.1 v0


def test_the_car_metrics_of_a_straight_stop(built_fmus):
    from abs_cosim import simulate

    r = simulate("car-straight-dry")
    m = r.metrics
    assert m["stopped"] and set(m) >= {k.key for k in car_metrics.METRICS}
    t, v, ax = r.time, r["car.v"], r["car.ax"]
    # v dv = a ds: the MFDD is the distance-weighted mean of the deceleration between 0.8 v0 and 0.1 v0
    w = (v <= 0.8 * v[0]) & (v >= 0.1 * v[0])
    assert m["mfdd_mps2"] == pytest.approx(np.trapezoid(-ax[w] * v[w], t[w]) / np.trapezoid(v[w], t[w]), rel=2e-3)
    assert m["stopping_distance_m"] == pytest.approx(np.trapezoid(v[t <= m["stop_time_s"]], t[t <= m["stop_time_s"]]),
                                                     rel=1e-3)
    for key in ("yaw_rate_peak_dps", "heading_change_deg", "lateral_deviation_m", "sideslip_peak_deg",
                "steering_wheel_peak_deg", "steering_correction_2s_deg"):
        assert abs(m[key]) < 1e-9, key  # a symmetric car braking straight
    assert m["slip_rms_error_fl"] == m["slip_rms_error_fr"] and m["slip_rms_error_rl"] == m["slip_rms_error_rr"]
    assert 0.5 < m["locked_time_s"] < m["stop_time_s"]  # no ABS: wheels lock


# ------------------------------------------------------------- per-wheel ABS
@pytest.mark.parametrize("choice", [c for c in CONTROLLERS if c != "pi-as-coded"])
def test_a_controller_goes_to_every_wheel(built_fmus, choice):
    sc = with_controller(load("car-straight-dry"), choice)
    build_system(sc).close()  # every input fed or declared
    if choice == "none":
        assert not any(name.startswith("abs_") for name in sc.components)
        return
    for c in corners.CORNERS:
        assert sc.components[f"abs_{c}"].fmu == CONTROLLERS[choice].fmu
        wires = {str(w) for w in sc.connections}
        assert f"car.omega_{c} -> abs_{c}.omega" in wires
        assert f"driver.Tb_driver -> act_{c}.Tb_cmd" not in wires


def test_run_writes_the_car_figures_and_film_and_says_so_in_json(built_fmus, tmp_path, capsys):
    import json

    from PIL import Image

    from abs_cosim.apps.cli import main

    assert main(["run", "car-straight-dry", "--out", str(tmp_path), "--json", "--animate"]) == 0
    said = json.loads(capsys.readouterr().out)
    with Image.open(said["files"]["animation"]) as film:  # 10 frames a simulated second, t = 0 included
        assert film.n_frames == math.floor(said["t_end_s"] * 10) + 1
    figures = sorted(p.rsplit("/", 1)[1] for p in said["files"]["figures"])
    assert figures == ["dynamics.png", "top_view.png", "wheels.png"]
    for name in figures:
        assert (tmp_path / name).stat().st_size > 20_000  # a drawn figure, not an empty canvas
    assert said["mfdd_mps2"] > 5.0 and said["stopped"] and said["scenario"] == "car-straight-dry"


def test_animate_needs_a_car(built_fmus, tmp_path, capsys):
    from abs_cosim.apps.cli import main

    assert main(["run", "panic-dry", "--animate", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--animate: scenario panic-dry has no four-wheel car" in err
    assert not (tmp_path / "out").exists()  # refused before anything ran


# ------------------------------------------------------- against the reference
def _with_car(name: str, car: str):
    """The shipped scenario with its car's FMU replaced (the shipped one is TwoAxleCarLagged)."""
    sc = load(name)
    sc.components["car"].fmu = car
    return sc


#: both cars: the lagged one the scenarios ship, and the quasi-static one whose loop the master solves
CARS = ("TwoAxleCarLagged", "TwoAxleCar")


@pytest.mark.parametrize("car", CARS)
def test_the_mu_split_yaw_agrees_with_the_reference_engine(built_fmus, car):
    """car-split-mu at 1 ms against the same physics as one stiff ODE (Radau, rtol 1e-6: it moves psi(1 s) by
    1e-7 against rtol 1e-9): the yaw angle at 1 s within 2 % (the issue's bound; measured 2.5e-4 on either
    car), the car yawing left, to the dry side (ISO 8855)."""
    from abs_cosim import simulate

    co = simulate(_with_car("car-split-mu", car), stop_time=1.0)
    ref = simulate(_with_car("car-split-mu", car), engine="reference", stop_time=1.0, relative_tolerance=1e-6)
    assert co.time[-1] == pytest.approx(1.0) and ref.time[-1] == pytest.approx(1.0)
    psi_co, psi_ref = co["car.psi"][-1], ref["car.psi"][-1]
    assert psi_ref > 0.3  # a real yaw to the left: 35 degrees in the first second without a driver
    assert psi_co == pytest.approx(psi_ref, rel=2e-3)
    assert co["car.X"][-1] == pytest.approx(ref["car.X"][-1], rel=1e-4)


@pytest.mark.parametrize("car", CARS)
def test_the_straight_stop_agrees_with_the_reference_engine(built_fmus, car):
    """car-straight-dry at 1 ms against the reference engine (Radau, rtol 1e-6): the stopping distance within
    0.2 % (the issue's bound; measured 3.6e-5) and the stop time within 2 ms. The issue names car-split-mu, but
    without ABS that car spins and does not stop in its 8 s (docs/car.md): its yaw is compared above, the
    stop here."""
    from abs_cosim import simulate

    co = simulate(_with_car("car-straight-dry", car))
    ref = simulate(_with_car("car-straight-dry", car), engine="reference", relative_tolerance=1e-6)
    assert co.metrics["stopped"] and ref.metrics["stopped"]
    assert co.metrics["stopping_distance_m"] == pytest.approx(ref.metrics["stopping_distance_m"], rel=2e-3)
    assert abs(co.metrics["stopping_distance_m"] / ref.metrics["stopping_distance_m"] - 1) < 1e-4  # what it is
    assert co.metrics["stop_time_s"] == pytest.approx(ref.metrics["stop_time_s"], abs=2e-3)


def test_run_with_a_controller_at_every_wheel(built_fmus, tmp_path, capsys):
    """`run --controller pi` puts the PI controller at each of the four wheels: no wheel locks and the car stops
    shorter than without ABS (45.7 m against 51.0 m from 100 km/h on dry asphalt)."""
    import json

    from abs_cosim.apps.cli import main

    assert main(["run", "car-straight-dry", "--controller", "pi", "--no-plots", "--json", "--out", str(tmp_path)]) == 0
    with_abs = json.loads(capsys.readouterr().out)
    assert with_abs["locked_time_s"] == 0.0 and with_abs["stopped"]
    assert with_abs["stopping_distance_m"] == pytest.approx(45.71, abs=0.05)
    assert main(["run", "car-straight-dry", "--controller", "foo", "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "controller = 'foo' is not known: allowed one of none, pi" in err


def test_the_top_view_draws_the_iso_3888_1_cones_of_the_drivers_track(built_fmus):
    """The lane change's cones: the three coned lanes of ISO 3888-1 (entry 15 m, side lane 25 m from 45 m,
    exit 15 m from 95 m) at both edges, one at least every 5 m, widths 1.1 b + 0.25, 1.2 b + 0.25 and
    1.3 b + 0.25 about centrelines 0, 3.5 m and 0; none on a straight-line scenario."""
    from abs_cosim.measure import car_plots

    b = 1.8
    with build_system(load("car-lane-change-wet")) as system:
        points = car_plots.cones(system, b)
    assert len(points) == 2 * (4 + 6 + 4)
    for x_from, x_to, centre, width in ((0.0, 15.0, 0.0, 1.1 * b + 0.25), (45.0, 70.0, 3.5, 1.2 * b + 0.25),
                                        (95.0, 110.0, 0.0, 1.3 * b + 0.25)):
        lane = points[(points[:, 0] >= x_from - 1e-9) & (points[:, 0] <= x_to + 1e-9)]
        assert sorted(set(np.round(lane[:, 1], 12))) == pytest.approx([centre - width / 2, centre + width / 2], abs=1e-12)
        assert np.diff(np.unique(lane[:, 0])).max() <= car_plots.CONE_SPACING
    with build_system(load("car-split-mu")) as system:
        assert car_plots.cones(system, b).shape == (0, 2)
