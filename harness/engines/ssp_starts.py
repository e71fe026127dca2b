"""Start values baked into the FMU copies of an SSP archive, for importers that ignore its bindings.

FMPy's ``simulate_ssp`` and ecospy never apply an SSD's ParameterBindings: they run each FMU
at its own start values, another car than the scenario's. So ``export_ssp`` gives every
component whose values differ from its FMU's a copy of that FMU (one file per distinct copy):

* ``modelDescription.xml``: the start attribute of every parameter is the component's value as
  the FMU resolves it (the scenario's values with the preset rule applied: a parameter left at
  the default preset's value takes the chosen preset's), with ``preset`` the chosen preset, so
  that the copy is the same car whether a host applies the bindings, sets every start value,
  or sets nothing; every connected input starts at its consistent value at the start time
  (our master's initialisation), for a host that steps before it passes any value on;
* the copy starts at those values: ``resources/slavemodule.txt`` names ``<Model>_ssp_starts``,
  a module of a few lines whose slave class is the model's with the start values read, per
  instance, from ``resources/ssp-start-values.json`` in the folder the host passes (not from
  ``modelDescription.xml``: a host need not extract it, and FMPy's ``simulate_fmu`` does not).
  The module's name differs from the model's because a process imports a module once: a
  Python host that already runs the model's FMU from ``dist/`` would otherwise run the copy
  with dist/'s class;
* a GUID of its own (derived from the original's and the values), because a copy is another
  FMU to a host that caches FMUs by GUID; ``resources/guid-of-copy.txt`` records it and the
  original's, which is the one the shared binary knows, so that the binary's fmi2Instantiate takes
  the copy's GUID (fmu_src/abs_fmu/shim/resource_uri.c).

Everything else (binaries, the C shim, the packages, documentation, build-info.json with the
build digest) is the original's, byte for byte; ``resources/ssp-start-values.json`` and
``resources/guid-of-copy.txt`` are new. The same module makes the copy name what went
wrong when a host sets an input to 0.0 out of its range before the first step -- FMPy's
``simulate_ssp`` sets every connector to 0.0 there (docs/ssp.md).
"""

from __future__ import annotations

import hashlib
import json
import uuid
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

from .master import CoSimulation
from ..system.assembly import System
from ..fmi.values import as_type, literal

SUFFIX = "_ssp_starts"
#: what a copy records about itself (component, source FMU, the values it changed)
RECORD = "resources/ssp-start-values.json"
#: the copy's GUID and its model's (line 1, line 2): the shared binary accepts the copy's GUID by it
COPY_GUIDS = "resources/guid-of-copy.txt"

_MODULE = '''"""{model} as exported into an SSP archive by abs-cosim: it starts at the values in
resources/ssp-start-values.json (the scenario's parameters and consistent inputs, also the start
values in modelDescription.xml), for importers that ignore the SSD's parameter bindings.
Written by abs_cosim.engines.ssp_starts; the model is {model}.py."""

import json as _json
from pathlib import Path as _Path
from urllib.parse import unquote as _unquote, urlparse as _urlparse

from {model} import {model} as _Model


def _record(resources):
    """This copy's ssp-start-values.json, from its resources folder (what the host passed: a path or a URI;
    hosts need not extract modelDescription.xml, FMPy's simulate_fmu does not)."""
    folder = _Path(_unquote(_urlparse(resources).path) if str(resources).startswith("file:") else resources)
    return _json.loads((folder / "ssp-start-values.json").read_text())


class {model}{suffix}(_Model):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._before_first_step = True
        record = _record(self.resources)
        starts = record["start_values"]
        # the SSD's component name: the FMU binary gives pythonfmu a fixed instance name, not the host's
        self._component = record["component"]
        for var in self.VARIABLES:
            if var.name not in starts:
                continue
            if var.kind == "parameter":
                self._raw[var.name] = starts[var.name]
            elif var.kind == "input":
                super()._set_input(var, starts[var.name])  # checked as any set; not the 0.0 refusal below

    def do_step(self, current_time, step_size):
        self._before_first_step = False
        return super().do_step(current_time, step_size)

    def _set_input(self, var, value):
        if self._before_first_step and value == 0.0 and var.lo is not None and (var.lo > 0.0 or var.lo_open):
            allowed = (("(" if var.lo_open else "[") + f"{{var.lo:g}}, "
                       + (f"{{var.hi:g}}]" if var.hi is not None else "inf)"))
            what = var.description.split(":")[0].split(";")[0] if var.description else var.name
            self._error(f"{{self._component}}.{{var.name}} = 0 before the first step is out of range, allowed "
                        f"{{allowed}} for the {{what}}: the importer set this input to 0.0, not its connected "
                        f"output's value; FMPy's simulate_ssp starts every connector at 0.0 (this FMU starts it "
                        f"at {{self.inputs()[var.name]!r}}). Run the SSP in libcosim, ecospy or "
                        f"'abs-cosim run FILE.ssp --engine fmpy-ssp'")
            return
        super()._set_input(var, value)
'''


def is_ours(fmu: Path) -> bool:
    """An FMU built by abs-cosim (its slave is an abs_fmu slave, so a copy can start elsewhere)."""
    try:
        with zipfile.ZipFile(fmu) as z:
            return "resources/abs_fmu/slave.py" in z.namelist() and "resources/slavemodule.txt" in z.namelist()
    except (OSError, zipfile.BadZipFile):
        return False


def initial_inputs(system: System) -> dict[str, dict]:
    """component -> {input connected to a Real output: its value after our master's initialisation}."""
    real = [c for c in system.connections if system.components[c.src].fmu.variables[c.output].type == "Real"]
    # our master alone (no metrics: a run to the start time has none to give)
    with CoSimulation(_at_start_time(system), sorted({f"{c.src}.{c.output}" for c in real})) as master:
        result = master.run()
    values: dict[str, dict] = {name: {} for name in system.components}
    for c in real:
        values[c.dst][c.input] = float(result[f"{c.src}.{c.output}"][0])
    return values


def _at_start_time(system: System) -> System:
    """The same system (same open FMUs) with a scenario that ends where it starts."""
    import copy

    scenario = system.scenario.copy()
    scenario.stop_time, scenario.stop_when, scenario.no_stop_condition = scenario.start_time, None, True
    clone = copy.copy(system)
    clone.scenario = scenario
    return clone


def start_values(system: System) -> dict[str, dict]:
    """component -> {variable: start value its copy carries}: every parameter as resolved (preset
    rule applied), every input the scenario sets (an open input such as the tire's theta) and every
    connected input at its consistent start value, each of the FMU's type. Only the values that differ
    from the FMU's own start values are listed; {} means the FMU serves as it is."""
    inputs = initial_inputs(system)
    baked: dict[str, dict] = {}
    for name, comp in system.components.items():
        own = comp.fmu.variables
        wanted = {k: v for k, v in comp.effective_parameters().items() if own[k].causality == "parameter"}
        wanted.update({k: v for k, v in comp.parameters.items() if own[k].causality == "input"})  # set, open
        wanted.update(inputs[name])
        wanted = {k: as_type(own[k].type, v) for k, v in wanted.items()}
        baked[name] = {k: v for k, v in wanted.items()
                       if own[k].start is None or literal(as_type(own[k].type, own[k].start)) != literal(v)}
    return baked


def baked_fmu(original: Path, component: str, values: dict) -> bytes:
    """The bytes of a copy of ``original`` whose start values are ``values`` (see the module doc).
    ``original`` may be such a copy already (an archive exported again): it is copied afresh."""
    import io

    with zipfile.ZipFile(original) as z:
        infos = z.infolist()
        files = {info.filename: z.read(info.filename) for info in infos}
    model = files["resources/slavemodule.txt"].decode().strip().removesuffix(SUFFIX)
    root = ET.fromstring(files["modelDescription.xml"])
    source_guid = root.get("guid")
    if RECORD in files:  # a copy: derive from the model's own GUID, so that re-exporting changes nothing
        source_guid = json.loads(files[RECORD])["model_guid"]
    digest = hashlib.sha256(repr(sorted((k, literal(v)) for k, v in values.items())).encode()).hexdigest()
    guid = "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, f"abs-cosim-ssp:{source_guid}:{digest}")) + "}"
    root.set("guid", guid)
    found = set()
    for sv in root.iter("ScalarVariable"):
        if sv.get("name") in values:
            next(iter(sv)).set("start", literal(values[sv.get("name")]))
            found.add(sv.get("name"))
    missing = set(values) - found
    if missing:
        raise ValueError(f"{original.name} has no variable {', '.join(sorted(missing))}")
    files.update({
        "modelDescription.xml": b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8"),
        "resources/slavemodule.txt": f"{model}{SUFFIX}".encode(),
        f"resources/{model}{SUFFIX}.py": _MODULE.format(model=model, suffix=SUFFIX).encode(),
        COPY_GUIDS: f"{guid}\n{source_guid}\n".encode(),
        RECORD: json.dumps({"about": f"abs-cosim export-ssp: component {component}'s copy of {model}.fmu, which "
                                     "starts at these values (modelDescription.xml's start values too)",
                            "component": component, "model": model, "model_guid": source_guid,
                            "start_values": dict(sorted(values.items()))}, indent=2).encode(),
    })
    known = {info.filename: info for info in infos}
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as out:
        for name, data in files.items():
            info = known.get(name)
            if info is None:  # a new entry: dated and permitted like the others
                info = zipfile.ZipInfo(name, date_time=infos[0].date_time)
                info.compress_type, info.external_attr = zipfile.ZIP_DEFLATED, 0o644 << 16
            out.writestr(info, data)
    return buffer.getvalue()


def copies_in(ssp: Path) -> list[str]:
    """The FMUs of an archive that are such copies (resources/<Model>.fmu names)."""
    found = []
    with zipfile.ZipFile(ssp) as z:
        for name in z.namelist():
            if name.endswith(".fmu"):
                with zipfile.ZipFile(z.open(name)) as fmu:
                    if RECORD in fmu.namelist():
                        found.append(name)
    return found
