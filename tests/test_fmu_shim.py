"""The FMU binary's own checks (issue 11, the shim: fmu_src/abs_fmu/shim): what it refuses before pythonfmu
sees it, with fmi2Error (or NULL from fmi2Instantiate) and a message naming the call and the thing.

Every case runs in a child process (tests/shim_cases.py) with a timeout, through FMPy's low-level ctypes
API with a logger that records every message, so that a crash or a hang fails the test instead of
killing pytest. Before the shim's checks most of these calls crashed the host (SIGSEGV, SIGABRT):
docs/dev/issue-11-findings.md.
"""

from __future__ import annotations

import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description

from abs_cosim.build import model_table
from conftest import ALL_MODELS
from helpers import said, shim_case as child

ERROR, DISCARD = 3, 2




def article(kind: str) -> str:
    return "an" if kind in ("Integer", "Enumeration") else "a"


# ------------------------------------------------------------------------------------ 1. variable table
@pytest.mark.parametrize("model", ALL_MODELS)
def test_the_compiled_table_is_the_model_description(built_fmus, model):
    """The header compiled in is the completed XML as FMPy reads it."""
    md = read_model_description(str(built_fmus[model]))
    with zipfile.ZipFile(built_fmus[model]) as z:
        rows = model_table.rows(z.read("modelDescription.xml"))
    assert rows == [(v.valueReference, v.type, v.causality, v.variability, v.name) for v in md.modelVariables]


@pytest.mark.parametrize("model", ALL_MODELS)
def test_every_value_reference_by_its_getter_only_and_no_other(built_fmus, model):
    got = child("table", built_fmus[model])
    md = read_model_description(str(built_fmus[model]))
    assert len(got["rows"]) == 4 * len(md.modelVariables)
    for row in got["rows"]:
        if row["getter"] == row["type"]:
            assert row["status"] == 0 and row["messages"] == [], row
        else:
            assert row["status"] == ERROR, row
            assert said(row["messages"], f"fmi2Get{row['getter']}: value reference {row['vr']} ({row['name']}) "
                        f"is {article(row['type'])} {row['type']}, not {article(row['getter'])} {row['getter']}"), row
    assert len(got["unknown"]) == 4 * 4 * 2
    for row in got["unknown"]:
        call = f"fmi2Get{row['getter']}" if "getter" in row else f"fmi2Set{row['setter']}"
        assert row["status"] == ERROR, row
        assert said(row["messages"], f"{call}: unknown value reference {row['vr']}"), row


@pytest.mark.parametrize("model", ALL_MODELS)
def test_setters_refuse_outputs_wrong_types_and_fixed_parameters_and_change_nothing(built_fmus, model):
    got = child("setters", built_fmus[model])
    out = got["set_output"]
    assert out["status"] == ERROR and said(out["messages"], f"value reference {out['vr']} ({out['name']}) is an "
                                           "output and cannot be set"), out
    wrong = got["wrong_type"]
    assert wrong["status"] == ERROR, wrong
    assert said(wrong["messages"], f"fmi2Set{wrong['setter']}: value reference {wrong['vr']} ({wrong['name']}) is "
                f"{article(wrong['type'])} {wrong['type']}, not"), wrong
    if "fixed_after_init" in got:
        fixed = got["fixed_after_init"]
        assert fixed["status"] == ERROR and said(fixed["messages"], f"({fixed['name']}) is a fixed parameter",
                                                 "state StepComplete"), fixed
    if "mixed" in got:  # one good VR and one unknown: nothing is set
        mixed = got["mixed"]
        assert mixed["status"] == ERROR and mixed["after"] == mixed["before"], mixed
        nan = got["nan_input"]  # refused by the model: the old value stays, the instance steps on
        assert nan["status"] == ERROR and nan["after"] == mixed["before"] and nan["step"] == 0, nan
        assert any("nan" in m for m in nan["messages"]), nan


@pytest.mark.parametrize("model", [m for m in ALL_MODELS if m not in ("BangBangABS", "BrakeActuator", "NoABS",
                                                                     "RuleBasedABS", "SlipRLSEstimator",
                                                                     "LuGreObserverEstimator")])  # no String
def test_strings_that_are_not_utf8_or_null_are_refused(built_fmus, model):
    got = child("strings", built_fmus[model])
    assert set(got["bad"]) == {"lone 0xff", "overlong /", "overlong 3 bytes", "surrogate", "above U+10FFFF",
                               "truncated"}
    for label, r in got["bad"].items():
        assert r["status"] == ERROR and said(r["messages"], f"fmi2SetString: value[0] for value reference "
                                             f"{got['vr']} ({got['name']}) is not valid UTF-8"), (label, r)
    assert got["null"]["status"] == ERROR and said(got["null"]["messages"], "must not be NULL"), got["null"]
    assert got["valid"]["status"] in (0, ERROR) and not said(got["valid"]["messages"], "UTF-8"), got["valid"]
    # printf directives in a value reach the logger as the very text (whether the set or the initialisation
    # refuses it): the slave logs it literally and the shim never gives it to printf as a format
    refusal = got["percent"]["messages"] + got["init"]["messages"]
    assert any("%s%s%n%n%s" in m and "%%" not in m for m in refusal), got


# -------------------------------------------------------------------------------- 2. fmi2Instantiate
REFUSED_AT_INSTANTIATE = {
    "NULL name": "fmi2Instantiate: missing instance name",
    "empty name": "fmi2Instantiate: missing instance name",
    "NULL GUID": "fmi2Instantiate: wrong GUID NULL",
    "wrong GUID": 'fmi2Instantiate: wrong GUID "{00000000-0000-0000-0000-000000000000}"',
    "ModelExchange": "fmuType fmi2ModelExchange is not supported",
    "fmuType 7": "is not supported: this FMU is co-simulation only",
    "NULL location": "fmuResourceLocation must not be NULL",
    "other host": 'names host "elsewhere"',
    "malformed escape": 'malformed percent-escape "%zz"',
    "truncated escape": 'malformed percent-escape "%4"',
    "escaped NUL": 'malformed percent-escape "%00"',
    "relative": '"resources" is neither a file URI',
    "http": "is neither a file URI",
    "wrong folder": 'is the folder "/nonexistent/resources", which has no readable slavemodule.txt',
    "copy of another FMU": 'wrong GUID "{11111111-2222-3333-4444-555555555555}"',
    "copy record, another GUID": 'wrong GUID "{22222222-2222-3333-4444-555555555555}"',
}
ACCEPTED_AT_INSTANTIATE = ("file:///p", "file:/p", "file://localhost/p", "plain path", "trailing slash",
                           "every char escaped", "copy")


@pytest.mark.parametrize("model", ALL_MODELS)
def test_instantiate_refuses_with_null_and_a_message_and_reads_every_file_uri(built_fmus, model):
    got = child("instantiate", built_fmus[model])
    guid = read_model_description(str(built_fmus[model])).guid
    assert got["no logger"] == {"null": True, "messages": [], "names": []}
    for label, text in REFUSED_AT_INSTANTIATE.items():
        assert got[label]["null"] and said(got[label]["messages"], text), (label, got[label])
    assert said(got["wrong GUID"]["messages"], f"this FMU ({model}) is {guid}")
    for label in ACCEPTED_AT_INSTANTIATE:
        assert not got[label]["null"] and got[label]["messages"] == [], (label, got[label])
    # the importer's name, not the fixed ASCII one pythonfmu gets, names the instance in the messages
    assert got["host name"]["names"] == ["the host's é"]


@pytest.mark.parametrize("model", ALL_MODELS)
def test_fmpys_own_uri_for_any_folder_name_works_and_gives_the_same_run(built_fmus, model):
    """FMPy's URI for a folder 'a+b (c) é' (Path.as_uri), a folder named 'x%20y' (pythonfmu decodes %20)
    and a non-UTF-8 one (pythonfmu needs UTF-8): the same 20 steps as from a plain folder, and the
    private link the last two need is gone once the instance is freed."""
    got = child("fmpy_uri", built_fmus[model])
    runs = got["runs"]
    assert "%2B" in runs["fmpy"]["uri"] and "%28" in runs["fmpy"]["uri"] and "%C3%A9" in runs["fmpy"]["uri"]
    for label, run in runs.items():
        assert not run["null"] and run["messages"] == [], (label, run)
        assert run["statuses"] == [0] * 23, (label, run["statuses"])
        assert run["rows"] == runs["plain"]["rows"], label
    assert [runs[k]["link folders while instantiated"] for k in ("plain", "fmpy", "percent20", "non-UTF-8")] == \
        [0, 0, 1, 1]
    assert got["link folders left"] == []


# -------------------------------------------------------------------------------- 3. state machine
@pytest.mark.parametrize("model", ALL_MODELS)
def test_illegal_calls_are_refused_naming_the_call_and_state_and_the_instance_carries_on(built_fmus, model):
    got = child("state_machine", built_fmus[model])
    calls = {c["call"]: c for c in got["calls"]}
    refused = {"doStep in Instantiated": "fmi2DoStep is not allowed in state Instantiated",
               "getReal in Instantiated": "fmi2GetReal is not allowed in state Instantiated",
               "exitInit in Instantiated": "fmi2ExitInitializationMode is not allowed in state Instantiated",
               "terminate in Instantiated": "fmi2Terminate is not allowed in state Instantiated",
               "enterInit in InitializationMode": "fmi2EnterInitializationMode is not allowed in state "
                                                  "InitializationMode",
               "doStep in InitializationMode": "fmi2DoStep is not allowed in state InitializationMode",
               "setupExperiment in InitializationMode": "fmi2SetupExperiment is not allowed in state "
                                                        "InitializationMode",
               "exitInit in StepComplete": "fmi2ExitInitializationMode is not allowed in state StepComplete",
               "doStep going back": "currentCommunicationPoint = 0 is not where the previous step ended",
               "cancelStep": "fmi2CancelStep is not allowed in state StepComplete",
               "doStep in Terminated": "fmi2DoStep is not allowed in state Terminated",
               "terminate in Terminated": "fmi2Terminate is not allowed in state Terminated",
               "setReal in Terminated": "fmi2SetReal is not allowed in state Terminated",
               "doStep after reset": "fmi2DoStep is not allowed in state Instantiated",
               "getReal after reset": "fmi2GetReal is not allowed in state Instantiated"}
    for label, text in refused.items():
        assert calls[label]["status"] == ERROR and said(calls[label]["messages"], text), calls[label]
    for label in ("setupExperiment", "enterInit", "getReal in InitializationMode", "exitInit", "doStep",
                  "doStep after a refused one", "getReal in StepComplete", "terminate", "getReal in Terminated",
                  "reset", "run after reset"):
        assert calls[label]["status"] == 0 and calls[label]["messages"] == [], calls[label]
    assert set(calls) == set(refused) | {"setupExperiment", "enterInit", "getReal in InitializationMode",
                                         "exitInit", "doStep", "doStep after a refused one",
                                         "getReal in StepComplete", "terminate", "getReal in Terminated",
                                         "reset", "run after reset"}
    assert got["same after reset"]  # reset gives a fresh instance: the same run as a new one


@pytest.mark.parametrize("model", ["QuarterCar", "PIController", "Road"])
def test_a_component_that_is_not_a_live_instance_is_refused_without_being_touched(built_fmus, model):
    other = "Driver"
    got = child("pointers", built_fmus[model], built_fmus[other])
    for label in ("freed", "garbage", "NULL", "another FMU's", "small integer"):
        assert got[label] == [ERROR, ERROR, ERROR], label
    assert got["the other FMU still works"] == 0


@pytest.mark.parametrize("model", ALL_MODELS)
def test_null_and_absurd_arguments_unsupported_calls_and_status_inquiries(built_fmus, model):
    got = child("arguments", built_fmus[model])
    refused = {"getReal vr NULL": "fmi2GetReal: argument vr must not be NULL",
               "getReal value NULL": "fmi2GetReal: argument value must not be NULL",
               "setReal vr NULL": "fmi2SetReal: argument vr must not be NULL",
               "getReal nvr absurd": "fmi2GetReal: nvr = 1099511627776 is not a number of value references",
               "setDebugLogging categories NULL": "argument categories must not be NULL",
               "setDebugLogging unknown category": 'categories[0] = "logNothing" is not a log category',
               "getDirectionalDerivative": "fmi2GetDirectionalDerivative is not supported",
               "setRealInputDerivatives": "fmi2SetRealInputDerivatives is not supported",
               "getRealOutputDerivatives": "fmi2GetRealOutputDerivatives is not supported",
               "getStatus value NULL": "fmi2GetStatus: argument value must not be NULL",
               "getRealStatus kind 99": "fmi2GetRealStatus: 99 is not an fmi2StatusKind"}
    if read_model_description(str(built_fmus[model])).coSimulation.providesDirectionalDerivative:
        # the case asks for d (first Real) / d (first Real), an input: refused as no output (test_fmu_derivatives)
        refused["getDirectionalDerivative"] = "fmi2GetDirectionalDerivative: vUnknown_ref[0]"
    for label, text in refused.items():
        assert got[label]["status"] == ERROR and said(got[label]["messages"], text), (label, got[label])
    # as Reference-FMUs: no pending step, so only the last successful time and 'terminated' have values
    for label in ("getStatus", "getIntegerStatus", "getStringStatus"):
        assert got[label]["status"] == DISCARD and said(got[label]["messages"], "fmi2DoStepStatus has no value"), \
            got[label]
    assert got["getRealStatus lastSuccessfulTime"]["status"] == 0 and got["lastSuccessfulTime"] == 2e-3
    assert got["getBooleanStatus terminated"]["status"] == 0 and got["terminated"] == 0
    assert got["getReal nvr 0"] == {"status": 0, "messages": []}
    assert got["doStep still works"] == {"status": 0, "messages": []}


# ------------------------------------------------------------------------------------- 5. logging
@pytest.mark.parametrize("model", [m for m in ALL_MODELS if m not in ("Driver",)])  # Driver has no input
def test_errors_are_errors_whatever_the_log_categories_and_only_the_asked_ones_are_logged(built_fmus, model):
    got = child("logging", built_fmus[model])
    for label, r in got.items():
        assert r["status"] == ERROR, (label, r)  # pythonfmu used to drop the error with ["logAll"]: status 0
        assert r["setDebugLogging"] in (None, 0), (label, r)
    shown = {label: bool(r["messages"]) for label, r in got.items()}
    assert shown == {"default": True, "logAll": True, "logStatusError": True, "logStatusWarning": False,
                     "off": True, "off logStatusError": False, "all again": True}
    assert all("nan" in m for r in got.values() for m in r["messages"])


@pytest.mark.parametrize("model", ["QuarterCar", "PIController", "MagicFormulaTire"])
def test_after_a_fatal_error_only_free_instance_is_allowed(built_fmus, model):
    got = child("fatal", built_fmus[model])
    assert got["freed"]
    if got["deserialize"] == 4:  # pythonfmu raised: its instance is gone
        for r in got["after"]:
            assert r["status"] == ERROR and said(r["messages"], f"fmi2{r['call'][0].upper()}{r['call'][1:]} is not "
                                                 "allowed in state Fatal"), r
    else:  # FMU states checked before pythonfmu (branch i11-states): refused, and the instance carries on
        assert got["deserialize"] == ERROR and got["messages"], got
        assert {r["call"]: r["status"] for r in got["after"]}["doStep"] == 0, got
