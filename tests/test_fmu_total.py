"""Every method pythonfmu calls on a slave is total (issue 11 rows 1, 1b; findings section 3.2.1).

pythonfmu 0.7 turns a Python exception that leaves any of them into fmi2Fatal and a destroyed instance
with dangling pointers (a later SIGSEGV of the host). So each method, called with hostile arguments,
must return a value of the type pythonfmu converts blindly and log an error instead of raising.

The slave classes are called directly here, as pythonfmu does (``cls(instance_name=..., resources=...)``),
for every model; ``test_the_binary_*`` check the same rows through FMPy in a child process.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from abs_cosim.build.builder import load_slave_class
from abs_fmu.total import INT32_MAX, INVALID_STATE
from pythonfmu import Boolean, Integer, Real, String
from pythonfmu.enums import Fmi2Status

from conftest import ALL_MODELS

TYPES = {"Real": Real, "Integer": Integer, "Boolean": Boolean, "String": String}
PYTHON_TYPE = {"Real": float, "Integer": int, "Boolean": bool, "String": str}
HOSTILE_VRS = [999999, -1, 2 ** 40, "0", None, 1.5, True, (0,)]


def make(model, tmp_path):
    cls = load_slave_class(model)
    return cls, cls(instance_name="total", resources=str(tmp_path))


def errors(slave, since=0):
    """The error messages logged since index ``since`` of the log queue (which must stay one list)."""
    queue = slave._get_log_queue()
    assert queue is slave.log_queue
    assert all(m.status == Fmi2Status.error and m.category == "logStatusError" for m in queue[since:])
    return [m.msg for m in queue[since:]]


def vr_of(slave, name):
    return next(vr for vr, var in slave.vars.items() if var.name == name)


def check_values(values, n, type_name):
    assert isinstance(values, list) and len(values) == n, values
    assert all(type(v) is PYTHON_TYPE[type_name] for v in values), values
    if type_name == "Integer":
        assert all(-2 ** 31 <= v <= INT32_MAX for v in values)
    if type_name == "String":
        for v in values:
            v.encode("utf-8")


@pytest.mark.parametrize("model", ALL_MODELS)
def test_getters_give_one_value_of_the_c_type_per_reference_whatever_the_reference(model, tmp_path):
    cls, slave = make(model, tmp_path)
    for type_name, kind in TYPES.items():
        getter = getattr(slave, "get_" + type_name.lower())
        mine = [vr for vr, var in slave.vars.items() if isinstance(var, kind)]
        others = [vr for vr, var in slave.vars.items() if not isinstance(var, kind)]
        before = len(slave.log_queue)
        check_values(getter(mine), len(mine), type_name)
        assert errors(slave, before) == [], (type_name, errors(slave, before))  # the right type reads clean

        before = len(slave.log_queue)
        values = getter(HOSTILE_VRS + others)
        check_values(values, len(HOSTILE_VRS) + len(others), type_name)
        logged = errors(slave, before)
        assert len(logged) == len(HOSTILE_VRS) + len(others), logged  # one error per refused reference
        function = "fmi2Get" + type_name
        assert all(m.startswith(function + ": value reference = ") for m in logged), logged
        assert f"{function}: value reference = 999999 is unknown: allowed 0 .. {len(slave.vars) - 1}" in logged
        for vr in others:  # a message naming the variable and its own type
            assert any(f"value reference = {vr} is {slave.vars[vr].name}, a" in m for m in logged), (vr, logged)
        if type_name == "Real":  # the type's fallback for every refused reference
            assert all(math.isnan(v) for v in values)
        else:
            assert values == [{"Integer": 0, "Boolean": False, "String": ""}[type_name]] * len(values)
        # not a sequence at all: no values, an error, no exception
        before = len(slave.log_queue)
        assert getter(12345) == [] and len(errors(slave, before)) == 1


@pytest.mark.parametrize("model", ALL_MODELS)
def test_setters_refuse_hostile_references_types_and_lengths_and_log(model, tmp_path):
    cls, slave = make(model, tmp_path)
    state = slave._get_fmu_state()
    cases = [
        ("set_real", [999999], [1.0]), ("set_real", [None], [1.0]), ("set_real", [0], [1.0, 2.0]),
        ("set_real", [0], ["1.0"]), ("set_real", [0], [None]), ("set_real", 5, 5),
        ("set_integer", [999999], [1]), ("set_integer", [0], [1.5]),
        ("set_boolean", [999999], [True]), ("set_boolean", [0], [7]),
        ("set_string", [999999], ["x"]), ("set_string", [0], [b"\xff\xfe"]),
    ]
    for method, vrs, values in cases:
        before = len(slave.log_queue)
        assert getattr(slave, method)(vrs, values) is None
        assert errors(slave, before), (method, vrs, values)
    # references of another type: refused, one error each, nothing changed
    for type_name, kind in TYPES.items():
        others = [vr for vr, var in slave.vars.items() if not isinstance(var, kind)]
        fill = {"Real": 1.0, "Integer": 1, "Boolean": True, "String": "x"}[type_name]
        before = len(slave.log_queue)
        getattr(slave, "set_" + type_name.lower())(others, [fill] * len(others))
        assert len(errors(slave, before)) == len(others)
    assert slave._get_fmu_state() == state


@pytest.mark.parametrize("model", ALL_MODELS)
def test_the_life_cycle_methods_never_raise(model, tmp_path):
    cls, slave = make(model, tmp_path)
    hostile = [(), (math.nan,), ("a", None, None), (None, None, None), (0.0, "x", None), (0.0, None, -1.0)]
    for args in hostile:
        before = len(slave.log_queue)
        assert slave.setup_experiment(*args) is None
        assert errors(slave, before), args
    for args in [(), (math.nan, 1e-3), ("0", 1e-3), (0.0, None), (0.0, 1e-3, 7)]:
        before = len(slave.log_queue)
        assert slave.do_step(*args) is False
        assert errors(slave, before), args
    for method in ("enter_initialization_mode", "exit_initialization_mode", "terminate"):
        before = len(slave.log_queue)
        assert getattr(slave, method)(1, 2, 3) is None
        assert errors(slave, before) and errors(slave, before)[0].startswith("fmi2"), method
    # the instance still works: a normal experiment runs
    slave.setup_experiment(0.0, None, None)
    slave.enter_initialization_mode()
    slave.exit_initialization_mode()
    before = len(slave.log_queue)
    assert slave.do_step(0.0, 1e-3) is True and errors(slave, before) == []


@pytest.mark.parametrize("model", ALL_MODELS)
def test_states_that_are_none_are_refused_with_a_message(model, tmp_path):
    cls, slave = make(model, tmp_path)
    good = slave._get_fmu_state()
    data = cls._fmu_state_to_bytes(good)
    assert data == json.dumps(good).encode()  # pythonfmu's serialization, unchanged
    assert cls._fmu_state_from_bytes(data) == good
    for junk in (b"not a state", b"\xff\xfe", b"[1, 2]", b"[" * 100_000, None, "text", 42):
        marker = cls._fmu_state_from_bytes(junk)
        assert isinstance(marker, dict) and INVALID_STATE in marker, junk
        before = len(slave.log_queue)
        assert slave._set_fmu_state(marker) is None
        logged = errors(slave, before)
        assert len(logged) == 1 and logged[0].startswith("fmi2SetFMUstate refused, the instance is unchanged: "
                                                         "FMU state = '?' is none: "), logged
    for junk in (None, {}, [], "state", {"raw": 1}):
        before = len(slave.log_queue)
        assert slave._set_fmu_state(junk) is None and errors(slave, before)
    assert slave._get_fmu_state() == good
    cyclic = {}
    cyclic["self"] = cyclic
    for unserializable in ({"x": object()}, cyclic):
        marker = json.loads(cls._fmu_state_to_bytes(unserializable))
        assert marker[INVALID_STATE].startswith("the state could not be serialized")


@pytest.mark.parametrize("model", ALL_MODELS)
def test_an_interrupt_inside_the_model_is_an_error_not_a_destroyed_instance(model, tmp_path, monkeypatch):
    cls, slave = make(model, tmp_path)
    slave.setup_experiment(0.0, None, None)
    slave.enter_initialization_mode()
    slave.exit_initialization_mode()

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt("pressed inside the FMU")

    monkeypatch.setattr(slave, "advance", interrupted)
    monkeypatch.setattr(slave, "output_value", interrupted)
    monkeypatch.setattr(slave, "output_values", interrupted)  # every output at once (the read cache's)
    before = len(slave.log_queue)
    assert slave.do_step(0.0, 1e-3) is False
    outputs = [vr for vr, var in slave.vars.items() if var.causality.name == "output"]
    reals = [vr for vr in outputs if isinstance(slave.vars[vr], Real)]
    assert all(math.isnan(v) for v in slave.get_real(reals))
    logged = errors(slave, before)
    assert logged[0] == "fmi2DoStep: internal error KeyboardInterrupt: pressed inside the FMU", logged
    assert len(logged) == 1 + len(reals)
    monkeypatch.undo()
    assert slave.do_step(0.0, 1e-3) is True  # the instance carries on


@pytest.mark.parametrize("model", ALL_MODELS)
def test_an_instance_that_could_not_be_made_refuses_every_call(model, tmp_path, monkeypatch):
    cls = load_slave_class(model)

    def broken(self, var):
        raise RuntimeError("no variables today")

    monkeypatch.setattr(cls, "_register", broken)
    slave = cls(instance_name="broken", resources=str(tmp_path))  # no exception
    assert errors(slave)[0] == "fmi2Instantiate: internal error RuntimeError: no variables today"
    before = len(slave.log_queue)
    assert slave.get_real([0, 1]) == [pytest.approx(math.nan, nan_ok=True)] * 2
    assert slave.get_integer([0]) == [0] and slave.get_boolean([0]) == [False] and slave.get_string([0]) == [""]
    assert slave.do_step(0.0, 1e-3) is False
    assert INVALID_STATE in slave._get_fmu_state()
    logged = errors(slave, before)
    assert len(logged) == 6
    assert all("refused: the instance could not be made (internal error RuntimeError: no variables today)" in m
               for m in logged), logged


def test_row_1b_an_integer_output_of_a_model_that_cannot_be_built_is_0_with_an_error(tmp_path):
    """RuleBasedABS with A_plus below a_plus (each in range, the relation not): get_integer used to give
    int(nan) to pythonfmu, a Fatal and then a SIGSEGV."""
    cls, slave = make("RuleBasedABS", tmp_path)
    slave.set_real([vr_of(slave, "A_plus")], [5.0])
    before = len(slave.log_queue)
    assert slave.get_integer([vr_of(slave, "valve"), vr_of(slave, "phase")]) == [0, 0]
    assert slave.get_boolean([vr_of(slave, "active")]) == [False]
    logged = errors(slave, before)
    assert logged == ["fmi2GetInteger: A_plus = 5 is out of range: allowed (a_plus, inf) = (8, inf) "
                      "(thresholds out of order: +A must exceed +a)"] * 2 + [
        "fmi2GetBoolean: A_plus = 5 is out of range: allowed (a_plus, inf) = (8, inf) "
        "(thresholds out of order: +A must exceed +a)"], logged


def test_an_integer_too_large_for_fmi2integer_is_clamped_with_an_error(tmp_path, monkeypatch):
    cls, slave = make("RuleBasedABS", tmp_path)
    values = {v.name: 2 ** 40 if v.name == "valve" else -2 ** 40 for v in cls.VARIABLES if v.kind == "output"}
    monkeypatch.setattr(slave, "output_values", lambda model: values)  # every output at once, as it is read
    before = len(slave.log_queue)
    assert slave.get_integer([vr_of(slave, "valve"), vr_of(slave, "phase")]) == [INT32_MAX, -2 ** 31]
    assert errors(slave, before) == [
        "fmi2GetInteger: valve = 1099511627776 is out of range: allowed [-2147483648, 2147483647] (fmi2Integer)",
        "fmi2GetInteger: phase = -1099511627776 is out of range: allowed [-2147483648, 2147483647] (fmi2Integer)"]


@pytest.mark.parametrize("model", ALL_MODELS)
def test_a_non_finite_output_is_an_error_naming_it(model, tmp_path, monkeypatch):
    """Findings 3.2.7: never NaN with fmi2OK."""
    cls, slave = make(model, tmp_path)
    reals = [vr for vr, var in slave.vars.items() if var.causality.name == "output" and isinstance(var, Real)]
    if not reals:
        pytest.skip(f"{model} has no Real output")
    for bad in (math.nan, math.inf, -math.inf):
        every = {v.name: bad for v in cls.VARIABLES if v.kind in ("output", "local")}
        monkeypatch.setattr(slave, "output_values", lambda model: every)  # every output at once, as it is read
        before = len(slave.log_queue)
        values = slave.get_real(reals)
        assert [repr(v) for v in values] == [repr(bad)] * len(reals)
        assert errors(slave, before) == [f"fmi2GetReal: {slave.vars[vr].name} = {bad} is not finite: allowed "
                                         f"finite values" for vr in reals]


@pytest.mark.parametrize("model", ALL_MODELS)
def test_a_step_that_makes_the_state_non_finite_is_refused_and_changes_nothing(model, tmp_path, monkeypatch):
    cls, slave = make(model, tmp_path)
    if slave._built_model().n == 0:
        pytest.skip(f"{model} has no continuous state")
    slave.setup_experiment(0.0, None, None)
    slave.enter_initialization_mode()
    slave.exit_initialization_mode()
    assert slave.do_step(0.0, 1e-3) is True
    state = slave._get_fmu_state()
    physics = type(slave._built_model())
    monkeypatch.setattr(physics, "step", lambda self, t, h, x, u, d=None: [math.nan] + list(x)[1:])
    before = len(slave.log_queue)
    assert slave.do_step(1e-3, 1e-3) is False
    (message,) = errors(slave, before)
    assert message.startswith("fmi2DoStep: state x[0] after the step over [0.001, 0.002] = nan is not finite: "
                              "allowed finite values (the step is refused: the instance is unchanged)"), message
    assert slave._get_fmu_state() == state
    monkeypatch.undo()
    assert slave.do_step(1e-3, 1e-3) is True  # and it steps on from where it was


def test_messages_are_logged_literally_and_interned(tmp_path):
    cls, slave = make("QuarterCar", tmp_path)
    slave._error("100 % of %s and %n")
    slave._error("a lone surrogate \udcff")
    first, second = slave.log_queue[-2:]
    assert first.msg == "100 % of %s and %n"  # the shim forwards it as "%s": no escaping
    assert second.msg == "a lone surrogate ?"  # pythonfmu encodes messages as strict UTF-8
    slave._error("100 % of %s and %n")
    assert slave.log_queue[-1].msg is first.msg and slave.log_queue[-1].category is first.category


def test_sys_path_keeps_one_entry_of_the_resources_over_many_instances(tmp_path):
    cls = load_slave_class("PIController")
    where = str(tmp_path)
    for _ in range(5):
        sys.path.insert(0, where)  # what pythonfmu's constructor does before it makes the instance
        cls(instance_name="p", resources=where)
    try:
        assert sys.path.count(where) == 1
    finally:
        while where in sys.path:
            sys.path.remove(where)


# ------------------------------------------------------------------ through the binary
CHILD = r'''
import json, sys
from abs_cosim.fmi.fmu import Fmu, FmuError

path, model = sys.argv[1], sys.argv[2]
fmu = Fmu(path)
by_type = {}
for v in fmu.variables.values():
    by_type.setdefault(v.type, []).append(v.vr)
getters = {"Real": "getReal", "Integer": "getInteger", "Boolean": "getBoolean", "String": "getString"}
setters = {"Real": ("setReal", 1.0), "Integer": ("setInteger", 1), "Boolean": ("setBoolean", True),
           "String": ("setString", "x")}
inst = fmu.instantiate("total")
inst.initialize()
out = []

def attempt(function, *args):
    try:
        inst._call(function, *args)
        out.append({"function": function, "status": 0, "messages": []})
    except FmuError as err:
        out.append({"function": function, "status": err.status, "messages": err.messages})

for k in range(8):  # used to be Fatal at the first, SIGSEGV by the sixth
    attempt("getReal", [999999])
    attempt("setReal", [999999], [1.0])
for kind, vrs in by_type.items():
    wrong = next(t for t in getters if t != kind)
    attempt(getters[wrong], vrs[:1])
    attempt(setters[wrong][0], vrs[:1], [setters[wrong][1]])
inst.step(0.0, 1e-3)  # still alive and stepping
out.append({"function": "doStep", "status": 0, "messages": []})
inst.free()
print(json.dumps(out))
'''


@pytest.mark.parametrize("model", ALL_MODELS)
def test_the_binary_gives_fmi2error_for_unknown_references_and_wrong_types_and_carries_on(built_fmus, model):
    try:
        done = subprocess.run([sys.executable, "-c", CHILD, str(built_fmus[model]), model],
                              capture_output=True, text=True, timeout=120)
    except subprocess.TimeoutExpired:
        pytest.fail(f"{model}: the child hung")
    assert done.returncode == 0, f"{model}: child died with {done.returncode}\n{done.stderr[-2000:]}"
    calls = json.loads(done.stdout.strip().splitlines()[-1])
    assert calls[-1] == {"function": "doStep", "status": 0, "messages": []}
    for call in calls[:-1]:
        assert call["status"] == 3, call  # fmi2Error, never fmi2Fatal (4)
        assert any("value reference" in m for m in call["messages"]), call
