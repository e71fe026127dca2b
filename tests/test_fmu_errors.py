"""Bad input to an FMU: fmi2Error (not Fatal) with a message naming variable, value and range.

Everything goes through FMPy, so the importer's view is tested: the host
process survives, receives the message in its logger, and can free the
instance and make a new one."""

import math

import pytest

from abs_cosim.fmi.fmu import FmuError

from conftest import TIRE_MODELS

FMI2_ERROR = 3


# model, phase ("init": set before exitInitializationMode; "run": set during the run), values,
# the failing FMI function, and what the message must say.
CASES = [
    ("LuGreLumpedTire", "init", dict(mu_c=0.6), "fmi2ExitInitializationMode",
     "mu_c = 0.6 is out of range: allowed (0, mu_s] = (0, 0.5]"),
    ("LuGreSteadyTire", "init", dict(mu_c=0.9, mu_s=0.5), "fmi2ExitInitializationMode", "mu_c = 0.9"),
    # a parameter outside its own range is refused when set (the old value stays); relations between
    # parameters (mu_c <= mu_s) when the model is built, at exitInitializationMode
    ("LuGreLumpedTire", "init", dict(sigma0=0.0), "fmi2SetReal",
     "sigma0 = 0 is out of range: allowed (0, 1e+06]"),
    ("LuGreDistributedTire", "init", dict(sigma0=-5.0), "fmi2SetReal", "sigma0 = -5"),
    ("LuGreSteadyTire", "init", dict(L=0.0), "fmi2SetReal", "L = 0 is out of range: allowed (0, 10]"),
    ("LuGreDistributedTire", "init", dict(L=-0.1), "fmi2SetReal", "L = -0.1"),
    ("LuGreDistributedTire", "init", dict(n_cells=0), "fmi2SetInteger",
     "n_cells = 0 is out of range: allowed [1, 10000]"),
    ("LuGreDistributedTire", "init", dict(patch_edges=3), "fmi2SetInteger",
     "patch_edges = 3 is not a known value: allowed one of 1, 2"),
    ("LuGreLumpedTire", "init", dict(preset="table-3.1-as-printed"), "fmi2ExitInitializationMode",
     "mu_c = 0.9 is out of range"),
    ("MagicFormulaTire", "init", dict(R=0.0), "fmi2SetReal", "R = 0 is out of range: allowed [0.05, 5]"),
    ("LuGreSteadyTire", "init", dict(preset="wet"), "fmi2SetString",
     "preset = 'wet' is not a known value: allowed one of 'table-4.2', 'appendix-c-as-coded'"),
    ("MagicFormulaTire", "init", dict(preset="table-4.2"), "fmi2SetString",
     "preset = 'table-4.2' is not a known value: allowed one of 'table-b.5'"),
    ("LuGreLumpedTire", "run", dict(Fz=-100.0), "fmi2SetReal", "Fz = -100 is out of range: allowed [0, 1e+07]"),
    ("MagicFormulaTire", "run", dict(Fz=-1.0), "fmi2SetReal", "Fz = -1 is out of range: allowed [0, 1e+07]"),
    ("LuGreSteadyTire", "run", dict(theta=0.0), "fmi2SetReal", "theta = 0 is out of range: allowed (0, 1000]"),
    ("LuGreDistributedTire", "run", dict(v=math.nan), "fmi2SetReal", "v = nan is out of range"),
    ("LuGreLumpedTire", "run", dict(omega=math.inf), "fmi2SetReal", "omega = inf is out of range"),
    ("MagicFormulaTire", "run", dict(theta=-math.inf), "fmi2SetReal", "theta = -inf is out of range"),
    ("LuGreSteadyTire", "run", dict(sigma0=50.0), "fmi2SetReal",
     "(sigma0) is a fixed parameter: it can only be set before fmi2ExitInitializationMode"),
]


@pytest.mark.parametrize("model, phase, values, function, message", CASES,
                         ids=[f"{c[0]}-{'-'.join(c[2])}" for c in CASES])
def test_bad_input_gives_fmi2error_with_message(instance, model, phase, values, function, message):
    inst = instance(model)
    with pytest.raises(FmuError) as caught:
        if phase == "init":
            inst.initialize(**values)
        else:
            inst.initialize()
            inst.step(0.0, 1e-3)
            inst.set(**values)
    err = caught.value
    assert err.status == FMI2_ERROR, str(err)
    assert err.function == function
    assert any(message in m for m in err.messages), err.messages
    assert "Traceback" not in " ".join(err.messages)
    # the message is one line naming the variable
    assert all("\n" not in m for m in err.messages)


def test_rejected_input_keeps_the_previous_value_and_the_host_goes_on(instance):
    inst = instance("LuGreSteadyTire")
    inst.initialize(v=20.0)
    with pytest.raises(FmuError):
        inst.set(v=math.nan)
    assert inst.get("v") == 20.0
    inst.step(0.0, 1e-3)
    assert math.isfinite(inst.get("Fx"))


def test_step_after_failed_initialisation_is_refused(instance):
    inst = instance("LuGreLumpedTire")
    with pytest.raises(FmuError) as refused:
        inst.initialize(mu_c=0.6)  # each in range, mu_c > mu_s = 0.5 is not
    assert "mu_c = 0.6 is out of range: allowed (0, mu_s] = (0, 0.5]" in " ".join(refused.value.messages)
    with pytest.raises(FmuError) as caught:
        inst.step(0.0, 1e-3)
    assert caught.value.status == FMI2_ERROR
    # the FMU's state machine: a refused exitInitializationMode leaves it in InitializationMode ...
    assert "fmi2DoStep is not allowed in state InitializationMode" in caught.value.messages[-1]
    inst.set(mu_c=float(inst.fmu.variables["mu_c"].start))  # ... where the parameter can be fixed
    inst.exit_initialization()
    inst.step(0.0, 1e-3)
    assert math.isfinite(inst.get("Fx"))


def test_nonpositive_step_size(instance):
    inst = instance("LuGreLumpedTire")
    inst.initialize()
    with pytest.raises(FmuError) as caught:
        inst.step(0.0, 0.0)
    assert caught.value.status == FMI2_ERROR
    assert "communicationStepSize = 0 is out of range: allowed (0, inf)" in caught.value.messages[-1]


@pytest.mark.parametrize("model", TIRE_MODELS)
def test_a_new_instance_works_after_an_error(instance, model):
    bad = instance(model, "bad")
    with pytest.raises(FmuError):
        bad.initialize(R=-1.0)
    bad.free()
    good = instance(model, "good")
    good.initialize()
    good.step(0.0, 1e-3)
    assert good.get("mu") < 0


@pytest.mark.parametrize("model, values, message", [
    ("QuarterCar", dict(J=0.0), "J = 0 is out of range"),
    ("QuarterCar", dict(m_eq=600.0), "m_eq = 600 is out of range: allowed [0, 415)"),
    ("QuarterCar", dict(slip0=1.5), "slip0 = 1.5 is out of range: allowed [0, 1]"),
    ("QuarterCar", dict(preset="sports"), "preset = 'sports' is not a known value"),
    ("BrakeActuator", dict(tau=-0.01), "tau = -0.01 is out of range"),
    ("BrakeActuator", dict(valve=3), "valve = 3 is not a known value: allowed one of -2, -1, 0, 1, 2"),
    ("Road", dict(table="0 1; 10"), "table = '0 1; 10' is out of range"),
    ("Road", dict(theta_constant=0.0), "theta_constant = 0 is out of range: allowed (0, 1000]"),
    ("Driver", dict(profile="pulse"), "profile = 'pulse' is not a known value"),
    ("Driver", dict(profile="ramp", rate=0.0), "rate = 0 is out of range"),
])
def test_bad_values_give_fmi2error(instance, model, values, message):
    inst = instance(model)
    with pytest.raises(FmuError) as caught:
        inst.initialize(**values)
    assert caught.value.status == 3 and any(message in m for m in caught.value.messages), caught.value.messages
