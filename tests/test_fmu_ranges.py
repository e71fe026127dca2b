"""Every input and parameter has a closed, physical range, checked when it is set (issue 11 row 6;
findings section 3.2.3).

A value outside it (NaN, an infinity, an absurd magnitude) makes the set call itself fmi2Error, and the
variable keeps its old value; modelDescription.xml's min/max say the same range; every start value,
preset value and shipped scenario value is inside it.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from abs_cosim.build.builder import load_slave_class
from abs_physics.presets import Preset

from conftest import ALL_MODELS

HOSTILE = (math.nan, math.inf, -math.inf, 1e300, -1e300)


def settable(model, types=("Real",)):
    return [v for v in load_slave_class(model).VARIABLES if v.kind in ("input", "parameter") and v.type in types]


def make(model, tmp_path):
    slave = load_slave_class(model)(instance_name="ranges", resources=str(tmp_path))
    return slave, {var.name: vr for vr, var in slave.vars.items()}


@pytest.mark.parametrize("model", ALL_MODELS)
def test_every_real_and_integer_input_and_parameter_has_a_finite_range(model):
    for var in settable(model, ("Real", "Integer")):
        if var.choices is not None:
            assert var.type == "Integer" and len(var.choices) >= 1, var
            continue
        assert math.isfinite(var.lo) and math.isfinite(var.hi) and var.lo < var.hi, var
        assert var.allowed.startswith(("[", "(")) and var.allowed.endswith(("]", ")")), var


@pytest.mark.parametrize("model", ALL_MODELS)
def test_the_physics_refuses_what_the_fmu_refuses_so_every_engine_does(model):
    """A Real parameter's range is abs_physics.bounds's, and every model's from_values checks it (the
    reference engine builds the model from a scenario's values without any FMU taking them)."""
    from abs_physics.bounds import PARAMETERS
    from abs_physics.errors import ParameterError
    from abs_physics.registry import MODELS

    cls = load_slave_class(model)
    defaults = {v.name: v.start for v in cls.VARIABLES if v.kind == "parameter"}
    for var in settable(model):
        if var.kind != "parameter":
            continue
        bound = PARAMETERS[var.name]
        assert (var.lo, var.hi, var.lo_open, var.hi_open) == (bound.lo, bound.hi, bound.lo_open, bound.hi_open)
        beyond = bound.hi * (1.0 + 1e-9) if bound.hi > 0 else bound.hi + 1e-9
        for value in (*HOSTILE, beyond):
            with pytest.raises(ParameterError, match=f"^{var.name} = "):
                MODELS[model].from_values(defaults | {var.name: value})


@pytest.mark.parametrize("model", ALL_MODELS)
def test_start_and_preset_values_are_inside_the_ranges(model):
    cls = load_slave_class(model)
    presets = {name: (p.values if isinstance(p, Preset) else p) for name, p in (cls.PRESETS or {}).items()}
    for var in settable(model, ("Real", "Integer", "String")):
        assert var.check(var.start) == var.start, var
        for name, values in presets.items():
            if var.name in values:
                var.check(values[var.name])  # raises ParameterError if a preset left its range


@pytest.mark.parametrize("model", ALL_MODELS)
def test_hostile_reals_are_refused_when_set_and_the_old_value_stays(model, tmp_path):
    slave, vr = make(model, tmp_path)
    for var in settable(model):
        before = slave.get_real([vr[var.name]])
        for value in HOSTILE:
            n = len(slave.log_queue)
            slave.set_real([vr[var.name]], [value])
            logged = [m.msg for m in slave.log_queue[n:]]
            assert len(logged) == 1 and logged[0].startswith(f"{var.name} = ") and \
                f"is out of range: allowed {var.allowed}" in logged[0], (var.name, value, logged)
            assert slave.get_real([vr[var.name]]) == before, (var.name, value)
        for edge in ((var.lo, var.lo_open), (var.hi, var.hi_open)):  # the bounds themselves, as declared
            n = len(slave.log_queue)
            slave.set_real([vr[var.name]], [edge[0]])
            assert (len(slave.log_queue) > n) == edge[1], (var.name, edge)
        slave.set_real([vr[var.name]], before)


@pytest.mark.parametrize("model", ALL_MODELS)
def test_integer_parameters_outside_their_range_are_refused_when_set(model, tmp_path):
    slave, vr = make(model, tmp_path)
    for var in settable(model, ("Integer",)):
        before = slave.get_integer([vr[var.name]])
        for value in (2 ** 31 - 1, -2 ** 31, 10 ** 6, -10 ** 6, 7, -7):
            if var.choices is not None and value in var.choices or var.choices is None and var.lo <= value <= var.hi:
                continue
            n = len(slave.log_queue)
            slave.set_integer([vr[var.name]], [value])
            assert len(slave.log_queue) == n + 1, (var.name, value)
            assert slave.get_integer([vr[var.name]]) == before


def test_n_cells_is_bounded_where_it_drives_memory():
    from abs_physics.errors import ParameterError
    from abs_physics.lugre_distributed import N_CELLS_MAX, patch_grid

    (var,) = [v for v in settable("LuGreDistributedTire", ("Integer",)) if v.name == "n_cells"]
    assert (var.lo, var.hi) == (1, N_CELLS_MAX) == (1, 10_000)
    with pytest.raises(ParameterError, match=r"n_cells = 10001 is out of range: allowed \[1, 10000\]"):
        patch_grid(N_CELLS_MAX + 1, 0.25)
    assert patch_grid(N_CELLS_MAX, 0.25).n_cells == N_CELLS_MAX


def test_a_string_parameter_has_a_length_bound(tmp_path):
    slave, vr = make("Road", tmp_path)
    n = len(slave.log_queue)
    slave.set_string([vr["table"]], ["0 1; " * 300_000])
    assert [m.msg for m in slave.log_queue[n:]] == [
        "length of table = 1500000 is out of range: allowed [0, 1000000] characters"]
    assert slave.get_string([vr["table"]]) == [""]


def test_shipped_scenarios_and_sweeps_stay_inside_the_ranges():
    """Every parameter value a shipped scenario or sweep sets is accepted by the FMU's setter (a binding,
    "@car.m", takes a value that is itself checked)."""
    import tomllib

    from abs_cosim.system import scenario
    from abs_cosim.sweep import grid

    checked = 0
    specs = {}
    for name, path in scenario.available().items():
        sc = scenario.load_toml(path)
        for cname, spec in sc.components.items():
            specs.setdefault(name, {})[cname] = spec.fmu
            variables = {v.name: v for v in load_slave_class(spec.fmu).VARIABLES}
            for pname, value in spec.parameters.items():
                if not (isinstance(value, str) and value.startswith("@")):
                    variables[pname].check(value)
                    checked += 1
    assert checked > 20
    for path in grid.available().values():
        data = tomllib.loads(path.read_text())
        for key, values in data.items():
            if "." not in key:
                continue
            if isinstance(values, dict):  # a distribution: the ends of a uniform one
                values = values.get("uniform", [])
            cname, pname = key.split(".", 1)
            model = specs[data["scenario"]][cname]
            var = {v.name: v for v in load_slave_class(model).VARIABLES}[pname]
            for value in values:
                var.check(value)
                checked += 1
    assert checked > 30


# ------------------------------------------------------------------ through the binary
CHILD = r'''
import json, math, sys
from abs_cosim.fmi.fmu import Fmu, FmuError

path, names = sys.argv[1], json.loads(sys.argv[2])
fmu = Fmu(path)
out = []
for name in names:
    inst = fmu.instantiate("ranges")
    inst.setup(0.0)
    inst.enter_initialization()
    before = inst.get(name)
    for value in (math.nan, math.inf, -math.inf, 1e300, -1e300):
        try:
            inst.set(**{name: value})
            status, messages = 0, []
        except FmuError as err:
            status, messages = err.status, err.messages
        out.append({"name": name, "value": repr(value), "status": status, "messages": messages,
                    "kept": inst.get(name) == before})
    inst.exit_initialization()  # the instance still initialises with the old values
    inst.free()
print(json.dumps(out))
'''


@pytest.mark.parametrize("model", ALL_MODELS)
def test_the_binary_refuses_hostile_reals_with_fmi2error_and_keeps_the_old_value(built_fmus, model):
    names = [v.name for v in settable(model)]
    try:
        done = subprocess.run([sys.executable, "-c", CHILD, str(built_fmus[model]), json.dumps(names)],
                              capture_output=True, text=True, timeout=120)
    except subprocess.TimeoutExpired:
        pytest.fail(f"{model}: the child hung")
    assert done.returncode == 0, f"{model}: child died with {done.returncode}\n{done.stderr[-2000:]}"
    calls = json.loads(done.stdout.strip().splitlines()[-1])
    assert len(calls) == 5 * len(names)
    for call in calls:
        assert call["status"] == 3 and call["kept"], call
        assert any(m.startswith(f"{call['name']} = ") and "is out of range" in m for m in call["messages"]), call


@pytest.mark.parametrize("model", ALL_MODELS)
def test_model_description_min_max_are_the_setters_ranges(built_fmus, model):
    from fmpy import read_model_description

    declared = {v.name: v for v in load_slave_class(model).VARIABLES}
    described = {v.name: v for v in read_model_description(str(built_fmus[model])).modelVariables}
    for name, var in declared.items():
        sv = described[name]
        if var.kind not in ("input", "parameter") or var.type not in ("Real", "Integer"):
            assert sv.min is None and sv.max is None, name
            continue
        lo, hi = (min(var.choices), max(var.choices)) if var.choices is not None else (var.lo, var.hi)
        kind = float if var.type == "Real" else int
        assert (kind(sv.min), kind(sv.max)) == (kind(lo), kind(hi)), name
        assert kind(lo) <= kind(sv.start) <= kind(hi), name
