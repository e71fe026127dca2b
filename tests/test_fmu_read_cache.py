"""The slaves' fast paths (issue 12 item 2): outputs computed once per change, read from a cache.

``AbsSlave`` keeps every output's value from the first read after a change until the next change of
inputs, parameters or state. Every way of changing them must empty that cache: each setter, doStep,
fmi2SetFMUstate, fmi2Reset, fmi2SetupExperiment and fmi2ExitInitializationMode. The test drives one
instance through all of them, reading every output after each, and compares each read, bit for bit,
with a fresh instance that made the same calls without reading in between (so it never had a cache to
keep). The range check of fmi2SetReal's fast path (one chained comparison against closed bounds) must
accept and refuse exactly what the declared range does, open bounds included.
"""

from __future__ import annotations

import math

import pytest

from abs_cosim.build.builder import load_slave_class
from abs_cosim.fmi.fmu import FmuError

from conftest import ALL_MODELS

H = 1e-3
#: models whose outputs the test's input changes do not move (a sampled output held between samples)
HOLDING = ("BangBangABS", "SlipRLSEstimator", "LuGreObserverEstimator")
#: a parameter of some models, set in initialisation mode (fmi2SetReal of a parameter: the full way)
PARAMETER_NUDGE = {"Driver": {"profile": "step", "initial": 100.0}, "LuGreLumpedTire": {"R": 0.3},
                   "MagicFormulaTire": {"R": 0.3}, "Road": {"theta_constant": 2.0},
                   "SlipRLSEstimator": {"theta_initial": 2.0}, "LuGreObserverEstimator": {"theta_initial": 2.0}}


def _inputs(model):
    """The model's Real inputs as its adapter declares them (start, range)."""
    return [v for v in load_slave_class(model).VARIABLES if v.kind == "input" and v.type == "Real"]


def _nudged(var, k: int) -> float:
    """A value of input ``var`` inside its range, different from its start and from the k-1th nudge."""
    start, lo, hi = float(var.start), float(var.lo), float(var.hi)
    x = start + (0.013 + 0.007 * k) * (hi - lo)
    return x if x < hi else start - (0.013 + 0.007 * k) * (hi - lo)


def _read(inst) -> tuple:
    """Every output and local, each type in one call (as a master reads them)."""
    by_type = {}
    for v in inst.fmu.variables.values():
        if v.causality in ("output", "local"):
            by_type.setdefault(v.type, []).append(v.vr)
    getters = {"Real": "getReal", "Integer": "getInteger", "Boolean": "getBoolean"}
    values = []
    for kind, getter in getters.items():
        if kind in by_type:
            values.extend(inst._call(getter, by_type[kind]))
    return tuple(repr(v) for v in values)  # bit for bit (repr of a float is exact)


def _operations(model):
    """(what it is, call(inst, memo), read after it?) in the order one run makes them."""
    ins = _inputs(model)
    ops = [("setupExperiment", lambda i, m: i.setup(0.0), False),
           ("enterInitializationMode", lambda i, m: i.enter_initialization(), True)]
    if model in PARAMETER_NUDGE:
        ops += [(f"set parameter {name}", lambda i, m, name=name, value=value: i.set(**{name: value}), True)
                for name, value in PARAMETER_NUDGE[model].items()]
    ops += [(f"set {v.name} (initialisation)", lambda i, m, v=v: i.set(**{v.name: _nudged(v, 0)}), True) for v in ins]
    ops += [("exitInitializationMode", lambda i, m: i.exit_initialization(), True),
            ("doStep 1", lambda i, m: i.step(0.0, H), True)]
    ops += [(f"set {v.name}", lambda i, m, v=v: i.set(**{v.name: _nudged(v, 1)}), True) for v in ins]
    ops += [("doStep 2", lambda i, m: i.step(H, H), True),
            ("getFMUstate", lambda i, m: m.__setitem__("state", i.get_state()), False),
            ("doStep 3", lambda i, m: i.step(2 * H, H), True)]
    ops += [(f"set {v.name} (after the state)", lambda i, m, v=v: i.set(**{v.name: _nudged(v, 2)}), True)
            for v in ins]
    ops += [("setFMUstate", lambda i, m: i.set_state(m["state"]), True),
            ("doStep 3 again", lambda i, m: i.step(2 * H, H), True),
            ("reset", lambda i, m: i.reset(), False),
            ("setupExperiment after reset", lambda i, m: i.setup(0.0), False),
            ("enterInitializationMode after reset", lambda i, m: i.enter_initialization(), True),
            ("exitInitializationMode after reset", lambda i, m: i.exit_initialization(), True),
            ("doStep after reset", lambda i, m: i.step(0.0, H), True)]
    return ops


@pytest.mark.parametrize("model", ALL_MODELS)
def test_every_change_empties_the_read_cache(model, fmus, instance):
    ops = _operations(model)
    reader, memo, reads = instance(model, "reader"), {}, []
    for what, call, read in ops:
        call(reader, memo)
        reads.append(_read(reader) if read else None)
        if read:
            assert _read(reader) == reads[-1], what  # a second read of the cache gives the same
    changed = set()
    for n, (what, _, read) in enumerate(ops):
        if not read:
            continue
        fresh, fresh_memo = instance(model, f"fresh{n}"), {}
        for _, call, _ in ops[:n + 1]:
            call(fresh, fresh_memo)
        assert _read(fresh) == reads[n], f"{model}: the outputs read after {what} are stale"
        fresh.free()
        previous = next((r for r in reversed(reads[:n]) if r is not None), None)
        if previous is not None and reads[n] != previous:
            changed.add(what.split(" ")[0])
    # the comparison has teeth: the outputs did change across the calls that change them
    assert changed, model
    if _inputs(model) and model not in HOLDING:
        assert "set" in changed, (model, changed)


def _slave(model, tmp_path):
    slave = load_slave_class(model)(instance_name="cache", resources=str(tmp_path))
    return slave, {var.name: vr for vr, var in slave.vars.items()}


def test_the_fast_range_check_is_the_declared_range_open_bounds_included(tmp_path):
    """theta of a tire: (0, 1000]; the fast path's closed bound is the float just above 0."""
    slave, vr = _slave("LuGreLumpedTire", tmp_path)
    theta = vr["theta"]
    accepted = [5e-324, 1e-300, 1.0, 1000.0]
    refused = [0.0, -0.0, -5e-324, math.nextafter(1000.0, math.inf), math.nan, math.inf, -math.inf]
    for value in accepted:
        before = len(slave.log_queue)
        slave.set_real([theta], [value])
        assert len(slave.log_queue) == before and slave.get_real([theta]) == [value], value
    slave.set_real([theta], [1.0])
    for value in refused:
        before = len(slave.log_queue)
        slave.set_real([theta], [value])
        (message,) = [m.msg for m in slave.log_queue[before:]]
        assert message.startswith("theta = ") and "allowed (0, 1000]" in message, message
        assert slave.get_real([theta]) == [1.0], value  # refused: the old value stays


def test_a_refused_value_among_good_ones_sets_the_others_and_logs_it(tmp_path):
    slave, vr = _slave("LuGreLumpedTire", tmp_path)
    fx_before = slave.get_real([vr["Fx"]])
    slave.set_real([vr["v"], vr["theta"], vr["Fz"]], [10.0, -1.0, 2000.0])
    assert [m.msg for m in slave.log_queue] == ["theta = -1 is out of range: allowed (0, 1000]"]
    assert slave.get_real([vr["v"], vr["theta"], vr["Fz"]]) == [10.0, 1.0, 2000.0]
    assert slave.get_real([vr["Fx"]]) != fx_before  # the outputs follow the inputs that were set


def test_an_int_or_bool_value_takes_the_full_way(tmp_path):
    """The fast path takes floats only; an int is converted as before, a bool refused as before."""
    slave, vr = _slave("QuarterCar", tmp_path)
    slave.set_real([vr["Tb"]], [100])
    assert slave.get_real([vr["Tb"]]) == [100.0] and type(slave.get_real([vr["Tb"]])[0]) is float
    slave.set_real([vr["Tb"]], [True])
    assert slave.get_real([vr["Tb"]]) == [100.0] and len(slave.log_queue) == 1


def test_a_refused_step_time_takes_the_full_way_and_names_it(tmp_path):
    slave, _ = _slave("QuarterCar", tmp_path)
    slave.setup_experiment(0.0, None, None)
    slave.enter_initialization_mode()
    slave.exit_initialization_mode()
    assert slave.do_step(0.0, H) is True
    for t, h, text in [(0.0, H, "currentCommunicationPoint = 0 is not where the previous step ended"),
                       (H, -H, "communicationStepSize = -0.001 is out of range: allowed (0, inf)"),
                       (H, math.nan, "communicationStepSize = nan"), (math.inf, H, "currentCommunicationPoint = inf")]:
        before = len(slave.log_queue)
        assert slave.do_step(t, h) is False
        (message,) = [m.msg for m in slave.log_queue[before:]]
        assert message.startswith("fmi2DoStep: " + text), message
    assert slave.do_step(H, H) is True


def test_a_setter_that_fails_in_the_binary_keeps_the_cache_right(fmus, instance):
    """A refused fmi2SetReal (out of range) changes nothing, and the outputs read after it are still right."""
    inst = instance("LuGreLumpedTire")
    inst.initialize()
    inst.step(0.0, H)
    before = _read(inst)
    with pytest.raises(FmuError):
        inst.set(theta=-1.0)
    assert _read(inst) == before


@pytest.mark.parametrize("model", ALL_MODELS)
def test_var_check_accepts_and_refuses_what_require_range_does(model):
    """Var.check compares against closed bounds and formats a message only when it refuses: the verdict
    and the value are require_range's at every bound, one float beyond it, and for ints."""
    from abs_physics.errors import ParameterError, require_range

    for var in load_slave_class(model).VARIABLES:
        if var.kind not in ("input", "parameter") or var.type not in ("Real", "Integer") or var.choices:
            continue
        lo, hi = float(var.lo), float(var.hi)
        probes = [lo, hi, math.nextafter(lo, -math.inf), math.nextafter(lo, math.inf),
                  math.nextafter(hi, -math.inf), math.nextafter(hi, math.inf), (lo + hi) / 2, math.nan,
                  math.inf, -math.inf, int(lo), int(hi), int(lo) - 1, int(hi) + 1]
        for x in probes:
            try:
                expected = require_range(var.name, x, var.lo, var.hi, lo_open=var.lo_open, hi_open=var.hi_open)
                expected = int(expected) if var.type == "Integer" else expected
            except ParameterError as err:
                expected = str(err)
            try:
                got = var.check(x)
            except ParameterError as err:
                got = str(err)
            assert repr(got) == repr(expected) and type(got) is type(expected), (var.name, x, got, expected)
