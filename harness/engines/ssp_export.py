"""SSP 1.0 (System Structure and Parameterization): a system written as a standard archive.

``export_ssp`` writes ``FILE.ssp``: a zip with ``SystemStructure.ssd`` and the FMUs under
``resources/``, each component's a copy that starts at the component's values where they differ
from the FMU's (``ssp_starts``), so that importers which ignore the parameter bindings (FMPy's
``simulate_ssp``, ecospy) run the same system. The SSD holds

* one ``ssd:Component`` per component, in the Gauss-Seidel stepping order, with typed
  connectors (``ssc:Real unit="N.m"``) for its outputs and its connected inputs -- unconnected
  inputs are left out on purpose: FMPy's ``simulate_ssp`` would feed them another
  connection's value -- and an inline ``ssv:ParameterSet`` with the scenario's parameters;
* the connections, the units (``ssd:Units``, from the FMUs' UnitDefinitions) and the default
  experiment (start and stop time);
* two annotations, which other tools may ignore: the Open Simulation Platform's
  (``osp:FixedStepAlgorithm baseStepSize`` and ``osp:StepSizeHint``), which libcosim needs for
  its step, and abs-cosim's own (``abs:Simulation``: algorithm, stop condition, recorded
  signals, step multiples), so that ``abs-cosim run FILE.ssp`` runs exactly the scenario.

Element prefixes are fixed (``ssd:``, ``ssc:``, ``ssv:``, ``osp:``) because libcosim matches
them literally; ``ssp`` holds the namespaces and reads an archive back (``read_scenario``).
"""

from __future__ import annotations

import hashlib
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

from .._version import __version__
from ..system.ssp import ABS_ANNOTATION, FMU_TYPE, OSP_ANNOTATION, qname, unit_of
from .ssp_starts import baked_fmu, is_ours, start_values
from ..system.assembly import System
from ..fmi.values import literal


def _sub(parent, prefix: str, tag: str, **attrib) -> ET.Element:
    return ET.SubElement(parent, qname(prefix, tag), {k: str(v) for k, v in attrib.items() if v is not None})


def ssd_tree(system: System, sources: dict[str, str]) -> ET.ElementTree:
    """The SystemStructure.ssd of ``system``; ``sources`` maps component -> path in the archive."""
    sc = system.scenario
    root = ET.Element(qname("ssd", "SystemStructureDescription"),
                      {"version": "1.0", "name": sc.name, "generationTool": f"abs-cosim {__version__}"})
    ssd_system = _sub(root, "ssd", "System", name=sc.name,
                      description=" ".join(sc.description.split()) or None)
    elements = _sub(ssd_system, "ssd", "Elements")
    connected_inputs = {(c.dst, c.input) for c in system.connections}
    used_units = set()
    for name in system.stepping_order:
        comp = system.components[name]
        element = _sub(elements, "ssd", "Component", name=name, type=FMU_TYPE, source=sources[name])
        connectors = _sub(element, "ssd", "Connectors")
        for v in comp.fmu.description.modelVariables:
            if v.causality == "output" or (v.causality == "input" and (name, v.name) in connected_inputs):
                connector = _sub(connectors, "ssd", "Connector", name=v.name, kind=v.causality)
                unit = unit_of(v)
                _sub(connector, "ssc", v.type if v.type != "Enumeration" else "Integer", unit=unit)
                used_units.add(unit)
        if comp.parameters:
            binding = _sub(_sub(element, "ssd", "ParameterBindings"), "ssd", "ParameterBinding")
            pset = _sub(_sub(binding, "ssd", "ParameterValues"), "ssv", "ParameterSet", version="1.0", name=name)
            params = _sub(pset, "ssv", "Parameters")
            for pname, value in comp.parameters.items():
                v = comp.fmu.variables[pname]
                kind = v.type if v.type != "Enumeration" else "Integer"
                unit = v.unit if v.type == "Real" else None
                used_units.add(unit)
                _sub(_sub(params, "ssv", "Parameter", name=pname), "ssv", kind, value=literal(value), unit=unit)
        if comp.step_multiple != 1:
            hint = _sub(_sub(element, "ssd", "Annotations"), "ssc", "Annotation", type=OSP_ANNOTATION)
            _sub(hint, "osp", "StepSizeHint", value=literal(comp.step_multiple * sc.step))
    if system.connections:  # the schema wants at least one ssd:Connection in an ssd:Connections
        connections = _sub(ssd_system, "ssd", "Connections")
        for c in system.connections:
            _sub(connections, "ssd", "Connection", startElement=c.src, startConnector=c.output,
                 endElement=c.dst, endConnector=c.input)
    _units(root, system, used_units - {None})
    experiment = _sub(root, "ssd", "DefaultExperiment", startTime=literal(sc.start_time),
                      stopTime=literal(sc.stop_time))
    annotations = _sub(experiment, "ssd", "Annotations")
    osp = _sub(annotations, "ssc", "Annotation", type=OSP_ANNOTATION)
    _sub(_sub(osp, "osp", "Algorithm"), "osp", "FixedStepAlgorithm", baseStepSize=literal(sc.step))
    ours = _sub(annotations, "ssc", "Annotation", type=ABS_ANNOTATION)
    stop = "none" if sc.no_stop_condition else (str(sc.stop_when) if sc.stop_when else None)
    _sub(ours, "abs", "Simulation", step=literal(sc.step), algorithm=sc.algorithm, stopWhen=stop,
         record=" ".join(sc.record) or None, initTolerance=literal(sc.init_tolerance),
         loopTolerance=literal(sc.loop_tolerance))
    ET.indent(root)
    return ET.ElementTree(root)


def _units(root, system: System, names: set[str]) -> None:
    """ssd:Units with the SI exponents the FMUs declare for every unit used."""
    if not names:
        return
    definitions = {}
    for comp in system.components.values():
        for ud in comp.fmu.description.unitDefinitions:
            definitions.setdefault(ud.name, ud)
    units = _sub(root, "ssd", "Units")
    for name in sorted(names):
        unit = _sub(units, "ssc", "Unit", name=name)
        base = definitions[name].baseUnit if name in definitions else None
        attrib = {}
        if base is not None:
            attrib = {k: getattr(base, k) for k in ("kg", "m", "s", "A", "K", "mol", "cd", "rad") if getattr(base, k)}
            if base.factor != 1.0:
                attrib["factor"] = repr(float(base.factor))
            if base.offset != 0.0:
                attrib["offset"] = repr(float(base.offset))
        _sub(unit, "ssc", "BaseUnit", **attrib)


def _archive_files(system: System) -> tuple[dict[str, str], dict[str, bytes]]:
    """component -> resources/<Model>.fmu, and each such file's bytes: the component's FMU, or a
    copy with the component's values as start values (ssp_starts); one file per distinct content,
    names made unique."""
    baked = start_values(system)
    by_digest: dict[str, str] = {}
    names: dict[str, str] = {}
    files: dict[str, bytes] = {}
    for name in system.stepping_order:
        path = system.components[name].fmu.path
        data = baked_fmu(path, name, baked[name]) if baked[name] and is_ours(path) else path.read_bytes()
        digest = hashlib.sha256(data).hexdigest()
        if digest not in by_digest:
            stem, n = path.stem, 1
            candidate = f"resources/{stem}.fmu"
            while candidate in files:
                n += 1
                candidate = f"resources/{stem}-{n}.fmu"
            files[candidate] = data
            by_digest[digest] = candidate
        names[name] = by_digest[digest]
    return names, files


def export_ssp(system: System, out: Path) -> Path:
    """Write ``system`` as an SSP 1.0 archive at ``out`` (atomically: a reader never sees half)."""
    out = Path(out)
    sources, files = _archive_files(system)
    tree = ssd_tree(system, sources)
    out.parent.mkdir(parents=True, exist_ok=True)
    partial = out.with_name(out.name + ".part")
    with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as z:
        entries = {"SystemStructure.ssd": ET.tostring(tree.getroot(), encoding="UTF-8", xml_declaration=True),
                   **files}
        for name, data in entries.items():  # fixed timestamps: the same scenario, the same archive
            z.writestr(zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0)), data, zipfile.ZIP_DEFLATED)
    partial.replace(out)
    return out
