"""SSP 1.0 export: valid against the SSP schemas FMPy ships, a faithful round trip, and the same
stop when our master runs the archive back."""

import re
import zipfile
import xml.etree.ElementTree as ET

import pytest

from abs_cosim import System, simulate
from abs_cosim.system.scenario import ScenarioError
from abs_cosim.system.ssp import NS, read_scenario, validate_ssp
from abs_cosim.engines.ssp_export import export_ssp

from helpers import with_ssd


@pytest.fixture(scope="module")
def panic_dry(built_fmus):
    with System.load("panic-dry") as system:
        yield system


@pytest.fixture(scope="module")
def archive(panic_dry, tmp_path_factory):
    return export_ssp(panic_dry, tmp_path_factory.mktemp("ssp") / "panic-dry.ssp")


def _ssd(path):
    return ET.fromstring(zipfile.ZipFile(path).read("SystemStructure.ssd"))


def test_archive_layout_and_schema(archive, panic_dry):
    names = zipfile.ZipFile(archive).namelist()
    assert names[0] == "SystemStructure.ssd"
    models = {c.model for c in panic_dry.components.values()}
    assert sorted(n for n in names if n.startswith("resources/")) == sorted(f"resources/{m}.fmu" for m in models)
    assert validate_ssp(archive) == []


def test_ssd_carries_components_connectors_units_and_bindings(archive, panic_dry):
    root = _ssd(archive)
    assert root.get("version") == "1.0"
    components = root.findall("ssd:System/ssd:Elements/ssd:Component", NS)
    # in the master's Gauss-Seidel stepping order, so that sequential importers step alike
    assert [c.get("name") for c in components] == panic_dry.stepping_order
    tire = next(c for c in components if c.get("name") == "tire")
    fx = tire.find("ssd:Connectors/ssd:Connector[@name='Fx']", NS)
    assert fx.get("kind") == "output" and fx.find("ssc:Real", NS).get("unit") == "N"
    # an unconnected input (the actuator's valve) is no connector: FMPy would feed it another's value
    actuator = next(c for c in components if c.get("name") == "actuator")
    assert actuator.find("ssd:Connectors/ssd:Connector[@name='valve']", NS) is None
    bound = {p.get("name"): next(iter(p)) for p in tire.iterfind(".//ssv:Parameter", NS)}
    assert bound["preset"].tag.endswith("String") and bound["preset"].get("value") == "table-4.2"
    assert bound["n_cells"].tag.endswith("Integer") and bound["n_cells"].get("value") == "40"
    assert bound["theta_scales_sigma2"].get("value") == "true"
    connections = root.findall("ssd:System/ssd:Connections/ssd:Connection", NS)
    assert len(connections) == len(panic_dry.connections) == 12
    units = {u.get("name"): u.find("ssc:BaseUnit", NS).attrib for u in root.iterfind("ssd:Units/ssc:Unit", NS)}
    assert units["N.m"] == {"kg": "1", "m": "2", "s": "-2"}
    assert units["bar"]["factor"] == "100000.0"
    step = root.find("ssd:DefaultExperiment/ssd:Annotations/ssc:Annotation/osp:Algorithm/osp:FixedStepAlgorithm", NS)
    assert float(step.get("baseStepSize")) == 1e-3


def test_round_trip_is_the_same_scenario(archive, panic_dry):
    sc, back = panic_dry.scenario, read_scenario(archive)
    assert back.name == sc.name and back.step == sc.step and back.stop_time == sc.stop_time
    assert str(back.stop_when) == str(sc.stop_when) and back.record == sc.record
    assert back.algorithm == sc.algorithm
    assert {n: c.parameters for n, c in back.components.items()} == \
        {n: c.parameters for n, c in sc.components.items()}
    assert sorted(map(str, back.connections)) == sorted(map(str, sc.connections))


def test_running_the_archive_gives_the_scenarios_stop(archive, panic_dry):
    direct = simulate(panic_dry)
    with System.load(str(archive)) as from_ssp:
        again = simulate(from_ssp)
    assert again["car.x"][-1] == direct["car.x"][-1]  # same FMUs, same parameters: the same numbers
    assert len(again.time) == len(direct.time)


def test_validation_catches_a_wrong_unit_and_kind(archive, tmp_path):
    bad = with_ssd(archive, tmp_path / "bad.ssp",
                   lambda text: text.replace('<ssd:Connector name="Fx" kind="output">\n            <ssc:Real unit="N" />',
                                             '<ssd:Connector name="Fx" kind="input">\n            <ssc:Real unit="N.m" />', 1))
    problems = validate_ssp(bad)
    assert any("Fx: connector kind input, FMU causality output" in p for p in problems), problems
    assert any("Fx: connector unit N.m, FMU unit N" in p for p in problems), problems


def test_validation_catches_a_schema_violation(archive, tmp_path):
    bad = with_ssd(archive, tmp_path / "bad-schema.ssp",
                   lambda text: re.sub(r'version="1\.0" name="panic-dry"', 'version="2.0" name="panic-dry"', text,
                                       count=1))
    problems = validate_ssp(bad)
    assert problems and problems[0].startswith("schema:") and "version" in problems[0]


def test_inline_parameter_sets_are_validated(archive, tmp_path):
    """FMPy's reader skips inline ssv:ParameterSets; ours checks them against the ssv schema."""
    bad = with_ssd(archive, tmp_path / "bad-value.ssp",
                   lambda text: text.replace('<ssv:Real value="0.01" unit="s" />', '<ssv:Real value="ten ms" unit="s" />',
                                             1))
    problems = validate_ssp(bad)
    assert any("parameter set actuator" in p and "ten ms" in p for p in problems), problems


def test_reading_a_broken_archive_is_a_clear_error(tmp_path):
    not_zip = tmp_path / "x.ssp"
    not_zip.write_text("hello")
    with pytest.raises(ScenarioError, match="not an SSP archive"):
        read_scenario(not_zip)
    with pytest.raises(ScenarioError, match="not found"):
        read_scenario(tmp_path / "missing.ssp")
