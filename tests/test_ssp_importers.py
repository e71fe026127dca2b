"""An exported SSP gives the right stop in SSP importers used as their users use them: plain
libcosim (``CosimExecution.from_ssp_file``), plain ecospy (``EcosSimulation``) and plain FMPy
(``simulate_ssp``), none of them bridged. FMPy and ecospy ignore the SSD's parameter bindings,
so these pass only because the archive's FMU copies carry the scenario's values as their start
values (ssp_starts). The stopping distance is each importer's own car.x where its car.v first
reaches 0.5 m/s; the reference is our master at the same step."""

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from abs_cosim.build.builder import DEFAULT_DEST
from abs_cosim.engines.importers.common import stop_position
from abs_cosim.engines.importers.libcosim import run_job
from abs_cosim import simulate
from abs_cosim.engines.simulation import prepare
from abs_cosim.engines.ssp_export import export_ssp
from abs_cosim.system.ssp_check import check
from abs_cosim.system.assembly import build_system

RUN_TO = {"thesis-pi": 5.5, "thesis-smc": 5.0, "panic-dry": 4.5}  # s: past each stop at 30 m/s


def _ours(scenario, step=1e-3):
    with build_system(prepare(scenario, step_size=step)) as system:
        result = simulate(system, output=["car.x"])
    return stop_position(result["car.v"], result["car.x"])


@pytest.fixture(scope="module")
def ours(built_fmus):
    # our master first: this process then holds dist/'s model modules, which the copies must not reuse
    return {s: _ours(s) for s in RUN_TO}


@pytest.fixture(scope="module")
def archives(ours, tmp_path_factory):
    folder = tmp_path_factory.mktemp("exports")
    made = {}
    for s in RUN_TO:
        with build_system(prepare(s)) as system:
            made[s] = export_ssp(system, folder / f"{s}.ssp")
    return made


@pytest.fixture(scope="module")
def old_style(archives, tmp_path_factory):
    """panic-dry exported as before: the SSD's bindings, but dist/'s FMUs at their defaults."""
    path = tmp_path_factory.mktemp("old") / "panic-dry-old.ssp"
    with zipfile.ZipFile(archives["panic-dry"]) as src, zipfile.ZipFile(path, "w") as dst:
        for item in src.infolist():
            original = DEFAULT_DEST / Path(item.filename).name
            dst.writestr(item, original.read_bytes() if item.filename.endswith(".fmu") else src.read(item))
    return path


def _ecospy():
    try:
        from ecospy import EcosSimulation
    except OSError as err:  # its libecosc.so links Debian's libtbb12
        # the README's test command must pass on a fresh machine without it; CI (.ci/run installs it) must not skip
        if os.environ.get("CI") == "true":
            raise AssertionError(f"ecospy cannot load its library ({err}): apt-get install -y libtbb12") from None
        pytest.skip(f"ecospy needs Debian's libtbb12 ({err}); .ci/run installs it")
    return EcosSimulation


def run_ecospy(path, step=1e-3, until=10.0):
    """Plain ecospy, as its README runs an SSP, stepped until the car is below 0.5 m/s."""
    sim = _ecospy()(step_size=step, ssp_path=str(path))
    try:
        sim.init()
        v, x = [sim.get_real("car::v")], [sim.get_real("car::x")]
        # ecospy's init() succeeds even when an FMU fails to load (from a Python without numpy, say:
        # our FMUs run in the host's interpreter); it logs that at debug level and reads 0.0
        assert v[0] > 0.5, "ecospy's car is not moving at t = 0: an FMU did not load (EcosLib.set_log_level('debug'))"
        while v[-1] > 0.5 and sim.get_time() < until:
            sim.step(1)
            v.append(sim.get_real("car::v"))
            x.append(sim.get_real("car::x"))
    finally:
        sim.terminate()
    return stop_position(v, x)


def run_libcosim(path, step=1e-3, until=10.0):
    """Plain libcosim, CosimExecution.from_ssp_file (in a child process: libcosim aborts on errors)."""
    data, error = run_job({"mode": "ssp", "ssp": str(path), "step": step, "start_time": 0.0, "stop_time": until,
                           "signals": ["car.v", "car.x"], "stop_when": ["car.v", "<=", 0.5]})
    assert error is None, error
    return stop_position(data["car.v"], data["car.x"])


def run_fmpy(path, stop_time, step=1e-3):
    from fmpy.ssp.simulation import simulate_ssp

    rows = simulate_ssp(str(path), stop_time=stop_time, step_size=step)
    return stop_position(rows["car.v"], rows["car.x"])


# --------------------------------------------------------------------------- the copies
def test_each_copy_carries_its_components_values_and_stays_valid(archives, tmp_path):
    with zipfile.ZipFile(archives["panic-dry"]) as z:
        z.extractall(tmp_path)
    car = tmp_path / "resources" / "QuarterCar.fmu"
    starts = {v.name: v.start for v in read_model_description(str(car)).modelVariables}
    assert float(starts["v0"]) == 30.0 and float(starts["J"]) == 1.7  # the FMU's own: 20 m/s, 13.75
    assert float(starts["Fx"]) == 0.0 and float(starts["Tb"]) == 0.0  # consistent at t = 0
    tire = {v.name: v.start for v in read_model_description(str(tmp_path / "resources" /
                                                                  "LuGreDistributedTire.fmu")).modelVariables}
    assert float(tire["v"]) == 30.0 and tire["n_cells"] == "40"
    for fmu in (tmp_path / "resources").glob("*.fmu"):
        assert validate_fmu(str(fmu)) == [], fmu.name
        original = DEFAULT_DEST / fmu.name
        with zipfile.ZipFile(fmu) as copy, zipfile.ZipFile(original) as dist:
            same = [n for n in dist.namelist() if n not in ("modelDescription.xml", "resources/slavemodule.txt")]
            assert all(copy.read(n) == dist.read(n) for n in same), fmu.name  # binaries, shim, digest, docs
            if copy.read("modelDescription.xml") != dist.read("modelDescription.xml"):
                assert read_model_description(str(fmu)).guid != read_model_description(str(original)).guid
                assert copy.read("resources/slavemodule.txt") == fmu.stem.encode() + b"_ssp_starts"
    # the road is the FMU's own default (preset dry, theta from x): dist/'s file, unchanged
    assert (tmp_path / "resources" / "Road.fmu").read_bytes() == (DEFAULT_DEST / "Road.fmu").read_bytes()


def test_a_copy_passes_every_fmu_check(archives, tmp_path):
    """abs-cosim validate on the car's and the tire's copies: fmpy validate, fmutool, fmpy simulate
    (which extracts no modelDescription.xml: the copy reads its values from resources/), the C host,
    libcosim, the cross-check, the page and the directional derivatives (both provide them)."""
    with zipfile.ZipFile(archives["panic-dry"]) as z:
        z.extractall(tmp_path)
    copies = [str(tmp_path / "resources" / f"{m}.fmu") for m in ("QuarterCar", "LuGreDistributedTire")]
    done = _cli("validate", *copies, "--json")
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr
    results = json.loads(done.stdout)
    assert results["passed"] and len(results["checks"]) == 18, results
    assert sorted(c["fmu"] for c in results["checks"] if c["check"] == "directional-derivatives") == \
        ["LuGreDistributedTire", "QuarterCar"]


def test_the_copy_starts_at_its_values_without_any_setting(archives, tmp_path):
    """What an importer that sets nothing sees: the copy's car starts at 30 m/s, dist/'s at 20."""
    from abs_cosim.fmi.fmu import Fmu

    with zipfile.ZipFile(archives["thesis-pi"]) as z:
        z.extractall(tmp_path)
    for path, v0, preset in ((tmp_path / "resources" / "QuarterCar.fmu", 30.0, "thesis-ch4-as-coded"),
                             (DEFAULT_DEST / "QuarterCar.fmu", 20.0, "consistent")):
        with Fmu(path) as fmu:
            inst = fmu.instantiate("car")
            inst.setup(0.0)
            inst.enter_initialization()
            # thesis-ch4-as-coded's mass through the preset rule, whoever resolves it
            assert (inst.get("v0"), inst.get("preset")) == (v0, preset)
            inst.exit_initialization()
            assert inst.get("v") == v0
            inst.free()


def test_an_export_is_reproducible_and_exporting_it_again_changes_nothing(archives, tmp_path):
    from abs_cosim import System

    with build_system(prepare("thesis-smc")) as system:
        again = export_ssp(system, tmp_path / "again.ssp")
    with System.load(str(archives["thesis-smc"])) as from_ssp:
        twice = export_ssp(from_ssp, tmp_path / "twice.ssp")
    assert again.read_bytes() == archives["thesis-smc"].read_bytes() == twice.read_bytes()


@pytest.mark.parametrize("scenario", ["thesis-pi", "thesis-smc"])
def test_our_run_of_the_archive_is_bit_identical(scenario, archives):
    """The copies' start values change nothing for a host that applies the bindings (tests/test_ssp.py
    checks panic-dry): thesis-smc's theta = 0.6 is baked into an input's start value."""
    from abs_cosim import System

    runs = []
    for source in (scenario, str(archives[scenario])):
        with System.load(source) as system:
            runs.append(simulate(system, output=["car.x"]))
    assert len(runs[0].time) == len(runs[1].time)
    assert (runs[0]["car.x"] == runs[1]["car.x"]).all() and (runs[0]["car.v"] == runs[1]["car.v"]).all()


def test_two_components_of_one_model_each_run_their_own_values(built_fmus, tmp_path):
    """Two copies of one model in one process share the copy's module, not its values."""
    from abs_cosim import System
    from fmpy.ssp.simulation import simulate_ssp

    drivers = {name: {"fmu": "Driver", "parameters": {"profile": "step", "level": level, "rise_time": 0.0}}
               for name, level in (("soft", 800.0), ("hard", 2500.0))}
    with System.from_components(drivers, [], stop_time=0.5, stop_when="none") as system:
        path = export_ssp(system, tmp_path / "drivers.ssp")
    assert sorted(n for n in zipfile.ZipFile(path).namelist() if n.endswith(".fmu")) == \
        ["resources/Driver-2.fmu", "resources/Driver.fmu"]
    rows = simulate_ssp(str(path), stop_time=0.5, step_size=1e-3)
    assert (rows["soft.Tb_driver"][-1], rows["hard.Tb_driver"][-1]) == (800.0, 2500.0)


# --------------------------------------------------------------------------- the importers
@pytest.mark.parametrize("scenario", list(RUN_TO))
def test_plain_libcosim_stops_within_half_a_percent(scenario, archives, ours):
    assert run_libcosim(archives[scenario]) == pytest.approx(ours[scenario], rel=5e-3)


@pytest.mark.parametrize("scenario", list(RUN_TO))
def test_plain_ecospy_stops_within_half_a_percent_and_as_libcosim(scenario, archives, ours):
    distance = run_ecospy(archives[scenario])
    assert distance == pytest.approx(ours[scenario], rel=5e-3)
    # both Jacobi with outputs read after doStep, both from the same archive: one answer
    assert distance == pytest.approx(run_libcosim(archives[scenario]), rel=1e-9)


def test_plain_fmpy_thesis_smc_within_half_a_percent(archives, ours):
    assert run_fmpy(archives["thesis-smc"], RUN_TO["thesis-smc"]) == pytest.approx(ours["thesis-smc"], rel=5e-3)


def run_fmpy_from_start_values(path, stop_time, step=1e-3):
    """FMPy's simulate_ssp with one change: its connectors start at the FMUs' start values (the
    copies' consistent inputs) instead of 0.0 -- what a host that reads start values would do."""
    import fmpy.ssp.simulation as sim

    original = sim.instantiate_fmu

    def instantiate(component, *args, **kwargs):
        original(component, *args, **kwargs)
        for connector in component.connectors:
            if connector.kind == "input":
                connector.value = float(component.variables[connector.name].start)

    sim.instantiate_fmu = instantiate
    try:
        return run_fmpy(path, stop_time, step)
    finally:
        sim.instantiate_fmu = original


def test_plain_fmpy_thesis_pi_within_half_a_percent_and_its_gap_is_the_first_step(archives, ours):
    """FMPy starts every connector at 0.0: at its first step the PI controller sees a car at rest
    (v = omega = 0). Below its speed floor it holds (no slip is measurable), so FMPy's stop is one
    5 ms sample late: +0.24 % at 1 ms. (Before that rule it integrated a 0.4 slip error for that
    sample and stopped 0.57 % short.) Started from the copies' consistent start values instead,
    FMPy agrees with libcosim and ecospy to the digit."""
    path, stop = archives["thesis-pi"], RUN_TO["thesis-pi"]
    plain, started = run_fmpy(path, stop), run_fmpy_from_start_values(path, stop)
    assert plain == pytest.approx(ours["thesis-pi"], rel=5e-3)
    assert started == pytest.approx(ours["thesis-pi"], rel=5e-3)
    assert started == pytest.approx(run_libcosim(path), rel=1e-9)
    assert abs(plain - started) > 0.9 * abs(plain - ours["thesis-pi"])  # the first step is the whole gap


def test_the_copies_input_start_values_are_the_consistent_ones(archives):
    """panic-dry, which plain FMPy cannot start: from the copies' input start values FMPy's own
    loop gives libcosim's stop to the digit (libcosim passes outputs on at initialisation)."""
    path = archives["panic-dry"]
    assert run_fmpy_from_start_values(path, RUN_TO["panic-dry"]) == pytest.approx(run_libcosim(path), rel=1e-9)


def test_plain_fmpy_panic_dry_fails_with_our_message(archives):
    """theta = 0 is no road: the copy refuses FMPy's first-step 0.0 and says why, in one line.
    In a fresh process, as a user runs it (FMPy prints the FMU's log there)."""
    code = ("from fmpy.ssp.simulation import simulate_ssp; "
            f"simulate_ssp({str(archives['panic-dry'])!r}, stop_time=4.5, step_size=1e-3)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert done.returncode == 1 and "fmi2SetReal failed with status 3 (error)" in done.stderr
    lines = [ln for ln in done.stdout.splitlines() if "theta" in ln]
    assert len(lines) == 1, done.stdout
    assert "tire.theta = 0 before the first step is out of range, allowed (0, 1000] for the road factor" in lines[0]
    assert "FMPy's simulate_ssp starts every connector at 0.0 (this FMU starts it at 1.0)" in lines[0]
    assert "libcosim, ecospy or 'abs-cosim run FILE.ssp --engine fmpy-ssp'" in lines[0]


def test_the_jacobi_delay_halves_with_the_step(archives, ours):
    """panic-dry's 0.2 % in ecospy (and libcosim) is their one-step delay of a direct-feedthrough
    output: it halves with the step (the same archive, run at 0.5 ms)."""
    h = 5e-4
    gap_1ms = abs(run_ecospy(archives["panic-dry"]) - ours["panic-dry"])
    gap_half = abs(run_ecospy(archives["panic-dry"], step=h) - _ours("panic-dry", step=h))
    assert gap_half < 0.6 * gap_1ms


def test_an_old_style_archive_runs_another_car_in_ecospy(old_style, ours):
    """Before the copies: the bindings alone, which ecospy ignores (24.6 m instead of 49.3)."""
    assert run_ecospy(old_style) < 0.6 * ours["panic-dry"]


# --------------------------------------------------------------------------- validate-ssp
def _cli(*args):
    return subprocess.run([sys.executable, "-m", "abs_cosim", *args], capture_output=True, text=True, timeout=600)


def test_validate_ssp_on_a_good_export(archives):
    report = check(archives["panic-dry"])
    assert report.ok and report.problems == []
    v0 = next(v for v in report.values if v.name == "car.v0")
    assert v0.seen() == {"abs-cosim": 30.0, "libcosim": 30.0, "fmpy-simulate-ssp": 30.0, "ecospy": 30.0}
    assert report.zero_inputs == ["tire.theta"]
    done = _cli("validate-ssp", str(archives["panic-dry"]))
    assert done.returncode == 0, done.stderr
    assert "self-sufficient" in done.stdout and "refused at its first step" in done.stdout
    assert max(len(line) for line in done.stdout.splitlines()[1:]) <= 80  # below the path


def test_validate_ssp_on_an_old_style_archive(old_style):
    done = _cli("validate", str(old_style), "--json")  # 'validate FILE.ssp' is validate-ssp
    assert done.returncode == 1, done.stderr
    report = json.loads(done.stdout)
    assert report["ok"] is False
    values = {v["name"]: v for v in report["values"]}
    assert values["car.v0"]["seen"] == {"abs-cosim": 30.0, "libcosim": 30.0, "fmpy-simulate-ssp": 20.0,
                                        "ecospy": 20.0}
    assert values["car.v0"]["start"] == 20.0 and not values["car.v0"]["ok"]
    assert values["car.v0"]["sees_intended"] == {"abs-cosim": True, "libcosim": True, "fmpy-simulate-ssp": False,
                                                 "ecospy": False}
    assert values["road.preset"]["ok"]  # dry is the road's default: every importer sees it
    text = _cli("validate-ssp", str(old_style))
    assert text.returncode == 1 and "car.v0" in text.stdout and "DIFFERS" in text.stdout
    assert "NOT self-sufficient" in text.stdout


@pytest.mark.parametrize("args, message", [
    (["validate-ssp", "missing.ssp"], "SSP file missing.ssp not found"),
    (["validate", "a.ssp", "b.fmu"], "validate FILE.ssp takes one .ssp file"),
])
def test_validate_ssp_mistakes_are_one_line(args, message):
    done = _cli(*args)
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and message in done.stderr, done.stderr
