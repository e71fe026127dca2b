"""SSP 1.0 (System Structure and Parameterization): an archive read back as a scenario, and checked.

``read_scenario`` turns an SSP (ours, written by ``ssp_export``, or another tool's) into a
:class:`~.scenario.Scenario`: components with their inline ``ssv:ParameterSet`` values,
connections, the default experiment, and the two annotations other tools may ignore -- the Open
Simulation Platform's (``osp:FixedStepAlgorithm baseStepSize``, ``osp:StepSizeHint``) and
abs-cosim's own (``abs:Simulation``: algorithm, stop condition, recorded signals, step multiples),
so that ``abs-cosim run FILE.ssp`` runs exactly the exported scenario. ``validate_ssp`` checks an
archive against the SSP 1.0 schemas FMPy ships (the inline parameter sets too, which FMPy's reader
does not check) and against the FMUs it holds. The namespaces (``NS``) and annotation names are
shared with ``ssp_export``: element prefixes are fixed (``ssd:``, ``ssc:``, ``ssv:``, ``osp:``)
because libcosim matches them literally.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

from fmpy import read_model_description

from .scenario import Scenario, ScenarioError, check_settings, parse_condition, parse_connection
from ..fmi.values import as_type

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
    "abs": "https://abs-cosim.org/ssp/1.0",
}
OSP_ANNOTATION = "com.opensimulationplatform"
ABS_ANNOTATION = "org.abs-cosim.simulation"
FMU_TYPE = "application/x-fmu-sharedlibrary"
for _prefix, _uri in NS.items():
    ET.register_namespace(_prefix, _uri)


def unit_of(variable) -> str | None:
    """A Real variable's unit (its own, else its declared type's); None for other types."""
    if variable.type != "Real":
        return None
    return variable.unit or (variable.declaredType.unit if variable.declaredType is not None else None)


def qname(prefix: str, tag: str) -> str:
    """An element's qualified name, {namespace}tag, for ElementTree."""
    return f"{{{NS[prefix]}}}{tag}"


# ----------------------------------------------------------------------------- import
def _typed_value(element: ET.Element):
    kind = element.tag.split("}")[1]
    text = element.get("value")
    if text is None:
        raise ScenarioError(f"ssv:{kind} without a value")
    try:
        return as_type(kind, text, strict=True)
    except ValueError:
        allowed = {"Boolean": "true, false, 1, 0", "Real": "a number"}.get(kind, "a whole number")
        raise ScenarioError(f"ssv:{kind} value {text!r}: allowed {allowed}") from None


def extracted(ssp: Path) -> Path:
    """The archive unpacked into a cache folder keyed by its content (reused, never half-written)."""
    ssp = Path(ssp)
    if ssp.is_dir():
        return ssp
    digest = hashlib.sha256(ssp.read_bytes()).hexdigest()[:16]
    target = Path(tempfile.gettempdir()) / f"abs-cosim-{os.getuid()}" / f"ssp-{digest}"
    if not (target / "SystemStructure.ssd").is_file():
        target.parent.mkdir(parents=True, exist_ok=True)
        partial = Path(tempfile.mkdtemp(prefix=f"ssp-{digest}-", dir=target.parent))
        try:
            with zipfile.ZipFile(ssp) as z:
                z.extractall(partial)
            if not (partial / "SystemStructure.ssd").is_file():
                raise ScenarioError(f"{ssp}: no SystemStructure.ssd at the archive's root")
        except zipfile.BadZipFile:
            raise ScenarioError(f"{ssp}: not an SSP archive (not a zip file)") from None
        finally:
            if not (partial / "SystemStructure.ssd").is_file():
                shutil.rmtree(partial, ignore_errors=True)
        try:
            partial.rename(target)
        except OSError:  # another process got there first: use its copy
            shutil.rmtree(partial, ignore_errors=True)
    return target


def read_scenario(ssp: Path) -> Scenario:
    """A Scenario from an SSP archive (or an unpacked SSP folder)."""
    ssp = Path(ssp)
    if not ssp.exists():
        raise ScenarioError(f"SSP file {ssp} not found")
    folder = extracted(ssp)
    try:
        root = ET.parse(folder / "SystemStructure.ssd").getroot()
    except ET.ParseError as err:
        raise ScenarioError(f"{ssp.name}: SystemStructure.ssd is not well-formed XML: {err}") from None
    if root.tag != qname("ssd", "SystemStructureDescription"):
        raise ScenarioError(f"{ssp.name}: the root element is {root.tag}, not SSP 1.0's "
                            f"{{{NS['ssd']}}}SystemStructureDescription")
    system = root.find("ssd:System", NS)
    if system is None:
        raise ScenarioError(f"{ssp.name}: no ssd:System")
    if system.find("ssd:Elements/ssd:System", NS) is not None:
        raise ScenarioError(f"{ssp.name}: nested systems are not supported; flatten the system")
    sc = Scenario(name=root.get("name") or ssp.stem, description=system.get("description", ""), source=str(ssp))
    from .scenario import ComponentSpec

    for element in system.findall("ssd:Elements/ssd:Component", NS):
        name, source = element.get("name"), element.get("source")
        if not name or not source:
            raise ScenarioError(f"{ssp.name}: an ssd:Component needs name and source")
        fmu = (folder / source).resolve()
        if not fmu.is_file():
            raise ScenarioError(f"{ssp.name}: component {name}: {source} is not in the archive")
        parameters = {}
        for binding in element.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS):
            if binding.get("source"):
                raise ScenarioError(f"{ssp.name}: component {name}: parameter files (.ssv) are not supported; "
                                    "inline the parameter values")
            prefix = binding.get("prefix", "")
            for p in binding.iterfind("ssd:ParameterValues/ssv:ParameterSet/ssv:Parameters/ssv:Parameter", NS):
                value = next(iter(p), None)
                if value is None:
                    raise ScenarioError(f"{ssp.name}: parameter {p.get('name')} of {name} has no value")
                pname = p.get("name")
                parameters[pname[len(prefix):] if prefix and pname.startswith(prefix) else pname] = _typed_value(value)
        hint = element.find(f"ssd:Annotations/ssc:Annotation[@type='{OSP_ANNOTATION}']/osp:StepSizeHint", NS)
        sc.components[name] = ComponentSpec(name, str(fmu), parameters, None,
                                            float(hint.get("value")) if hint is not None else None)
    sc.connections = []
    for c in system.findall("ssd:Connections/ssd:Connection", NS):
        if c.get("startElement") is None or c.get("endElement") is None:
            raise ScenarioError(f"{ssp.name}: connection to or from the system's own connectors "
                                f"({c.get('startConnector')} -> {c.get('endConnector')}) is not supported")
        sc.connections.append(parse_connection(f"{c.get('startElement')}.{c.get('startConnector')} -> "
                                               f"{c.get('endElement')}.{c.get('endConnector')}"))
    experiment = root.find("ssd:DefaultExperiment", NS)
    if experiment is not None:
        sc.start_time = float(experiment.get("startTime", 0.0))
        if experiment.get("stopTime") is not None:
            sc.stop_time = float(experiment.get("stopTime"))
        osp = experiment.find(f"ssd:Annotations/ssc:Annotation[@type='{OSP_ANNOTATION}']/osp:Algorithm/"
                              "osp:FixedStepAlgorithm", NS)
        if osp is not None and osp.get("baseStepSize"):
            sc.step = float(osp.get("baseStepSize"))
        ours = experiment.find(f"ssd:Annotations/ssc:Annotation[@type='{ABS_ANNOTATION}']/abs:Simulation", NS)
        if ours is not None:
            sc.step = float(ours.get("step", sc.step))
            sc.algorithm = ours.get("algorithm", sc.algorithm)
            stop = ours.get("stopWhen")
            if stop == "none":
                sc.no_stop_condition = True
            elif stop:
                sc.stop_when = parse_condition(stop)
            sc.record = (ours.get("record") or "").split()
            sc.init_tolerance = float(ours.get("initTolerance", sc.init_tolerance))
            sc.loop_tolerance = float(ours.get("loopTolerance", sc.loop_tolerance))
    check_settings(sc)
    return sc


# ------------------------------------------------------------------------- validation
def validate_ssp(ssp: Path) -> list[str]:
    """Problems of an SSP archive ([] if none): SSP 1.0 schemas, inline parameter sets, and
    every connector and parameter against its FMU (name, causality, type, unit)."""
    from fmpy.ssp.ssd import read_ssd

    problems = []
    try:
        read_ssd(str(ssp), validate=True)
    except Exception as err:  # FMPy raises a bare Exception with the schema's messages
        return [f"schema: {err}".strip()]
    folder = extracted(ssp)
    root = ET.parse(folder / "SystemStructure.ssd").getroot()
    problems += _validate_parameter_sets(root)
    for element in root.iterfind(".//ssd:Component", NS):
        name = element.get("name")
        fmu = folder / element.get("source", "")
        if not fmu.is_file():
            problems.append(f"{name}: {element.get('source')} is not in the archive")
            continue
        variables = {v.name: v for v in read_model_description(str(fmu)).modelVariables}
        for connector in element.iterfind("ssd:Connectors/ssd:Connector", NS):
            v = variables.get(connector.get("name"))
            if v is None:
                problems.append(f"{name}.{connector.get('name')}: no such variable in {fmu.name}")
                continue
            if connector.get("kind") != v.causality:
                problems.append(f"{name}.{v.name}: connector kind {connector.get('kind')}, FMU causality {v.causality}")
            typed = next(iter(connector), None)
            kind = typed.tag.split("}")[1] if typed is not None else None
            if kind != (v.type if v.type != "Enumeration" else "Integer"):
                problems.append(f"{name}.{v.name}: connector type {kind}, FMU type {v.type}")
            elif kind == "Real" and (typed.get("unit") or None) != unit_of(v):
                problems.append(f"{name}.{v.name}: connector unit {typed.get('unit')}, FMU unit {unit_of(v)}")
        for p in element.iterfind(".//ssv:Parameter", NS):
            v = variables.get(p.get("name"))
            if v is None or v.causality not in ("parameter", "input"):
                problems.append(f"{name}: parameter {p.get('name')} is not a parameter of {fmu.name}")
    return problems


def _validate_parameter_sets(root: ET.Element) -> list[str]:
    """Inline ssv:ParameterSets against SystemStructureParameterValues.xsd (FMPy's reader skips them)."""
    import fmpy.ssp
    from lxml import etree

    schema_dir = Path(fmpy.ssp.__file__).parent / "schema"
    schema = etree.XMLSchema(etree.parse(str(schema_dir / "SystemStructureParameterValues.xsd")))
    problems = []
    for pset in root.iterfind(".//ssv:ParameterSet", NS):
        doc = etree.fromstring(ET.tostring(pset))
        if not schema.validate(doc):
            problems += [f"parameter set {pset.get('name')}: line {e.line}: {e.message}" for e in schema.error_log]
    return problems
