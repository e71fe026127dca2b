"""Which importer of an SSP archive would see which values (``abs-cosim validate-ssp FILE.ssp``).

Importers differ in what they take from an archive:

* abs-cosim (``run FILE.ssp``) and libcosim (``CosimExecution.from_ssp_file``) apply the SSD's
  parameter bindings;
* FMPy's ``simulate_ssp`` and ecospy ignore them: each FMU runs at its own start values. FMPy
  also sets every connected input to 0.0 before its first step.

For every bound parameter (or input) of every component this asks the archive's FMU itself:
one instance with the bindings set (what the first kind sees), one without (what the second
kind sees), both read back in initialisation mode, so the preset rule and any other resolution
inside the FMU count. The archive is self-sufficient when the two agree everywhere; an export
made before the start values were baked into its FMU copies (docs/ssp.md) is not.
"""

from __future__ import annotations

import textwrap
import xml.etree.ElementTree as ET
from dataclasses import asdict, dataclass, field
from pathlib import Path

from abs_physics.presets import same_value

from ..fmi.values import typed

READ_BINDINGS = ("abs-cosim", "libcosim")
IGNORE_BINDINGS = ("fmpy-simulate-ssp", "ecospy")


@dataclass
class Value:
    name: str                  # component.variable
    binding: object            # the SSD's value
    start: object              # the start attribute in the FMU's modelDescription.xml
    intended: object           # what the FMU uses with the bindings applied
    own: object                # what the FMU uses when nobody sets it
    ok: bool = True            # an importer that ignores the bindings sees the intended value

    def seen(self) -> dict:
        return {**{i: self.intended for i in READ_BINDINGS}, **{i: self.own for i in IGNORE_BINDINGS}}


@dataclass
class Report:
    path: str
    problems: list = field(default_factory=list)      # schema and structure (validate_ssp)
    values: list = field(default_factory=list)        # [Value]
    zero_inputs: list = field(default_factory=list)   # connected inputs that refuse FMPy's first-step 0.0

    @property
    def ok(self) -> bool:
        return not self.problems and all(v.ok for v in self.values)

    def as_json(self) -> dict:
        return {"file": self.path, "ok": self.ok, "problems": self.problems,
                "importers": {"read_bindings": list(READ_BINDINGS), "ignore_bindings": list(IGNORE_BINDINGS)},
                "values": [{**asdict(v), "seen": v.seen(),
                            "sees_intended": {i: same_value(x, v.intended) for i, x in v.seen().items()}}
                           for v in self.values],
                "fmpy_first_step_refused": self.zero_inputs}


def check(ssp: Path) -> Report:
    """The report of an SSP archive (ScenarioError if it is no SSP at all)."""
    from ..fmi.fmu import Fmu, FmuError
    from .ssp import NS, extracted, read_scenario, validate_ssp

    ssp = Path(ssp)
    scenario = read_scenario(ssp)  # ScenarioError if missing or not an SSP
    report = Report(str(ssp))
    report.problems = validate_ssp(ssp)
    folder = extracted(ssp)
    root = ET.parse(folder / "SystemStructure.ssd").getroot()
    connected = {(c.dst, c.input) for c in scenario.connections}
    for element in root.iterfind(".//ssd:Component", NS):
        name = element.get("name")
        spec = scenario.components[name]
        with Fmu(folder / element.get("source")) as fmu:
            try:
                intended = _read(fmu, name, spec.parameters)
                own = _read(fmu, name, {})
            except FmuError as err:
                report.problems.append(f"{name}: {err}")
                continue
            for pname, value in spec.parameters.items():
                var = fmu.variables[pname]
                ok = same_value(intended[pname], own[pname])
                report.values.append(Value(f"{name}.{pname}", value, typed(var), intended[pname], own[pname], ok))
            report.zero_inputs += [f"{name}.{v}" for v in _refuse_zero(fmu) if (name, v) in connected]
    return report


def _read(fmu, name: str, values: dict) -> dict:
    """Every parameter and input of a fresh instance, read in initialisation mode after ``values``."""
    inst = fmu.instantiate(name)
    try:
        inst.setup(0.0)
        inst.enter_initialization()
        if values:
            inst.set(**values)
        names = [v.name for v in fmu.variables.values() if v.causality in ("parameter", "input")]
        read = dict(zip(names, inst.get(*names)))
        return {k: bool(x) if fmu.variables[k].type == "Boolean" else x for k, x in read.items()}
    finally:
        inst.free()


def _refuse_zero(fmu) -> list[str]:
    """Real inputs of one of our models whose range excludes 0.0 (FMPy sets 0.0 before step one)."""
    from ..build.builder import BuildError, discover_models, load_slave_class

    try:
        if fmu.model_identifier not in discover_models():
            return []
        slave = load_slave_class(fmu.model_identifier)
    except BuildError:
        return []
    return [v.name for v in slave.VARIABLES if v.kind == "input" and v.type == "Real" and v.lo is not None
            and (v.lo > 0.0 or v.lo_open)]


def _text(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return f"{value:.6g}" if isinstance(value, float) else str(value)


def table(report: Report) -> str:
    """The report for a terminal (80 columns)."""
    lines = [f"{report.path}: what each importer would see",
             "  'bindings read': abs-cosim, libcosim;  'ignored': FMPy simulate_ssp, ecospy", ""]
    head = f"  {'component.parameter':<24} {'binding':>15} {'FMU start':>15} {'ignored':>15}"
    lines += [head, "  " + "-" * (len(head) - 2)]
    for v in report.values:  # long values (preset names) push their row wider rather than be cut
        flag = "" if v.ok else "  DIFFERS"
        lines.append(f"  {v.name:<24} {_text(v.binding):>15} {_text(v.start):>15} {_text(v.own):>15}{flag}")
    lines.append("")
    notes = []
    for problem in report.problems:
        notes.append(f"problem: {problem}")
    bad = [v.name for v in report.values if not v.ok]
    if bad:
        notes.append(f"NOT self-sufficient: an importer that ignores the bindings runs {len(bad)} value(s) "
                     f"differently ({', '.join(bad[:4])}{', ...' if len(bad) > 4 else ''}); re-export it with "
                     "abs-cosim export-ssp")
    elif not report.problems:
        notes.append("self-sufficient: every importer sees the scenario's values")
    for name in report.zero_inputs:
        notes.append(f"FMPy simulate_ssp: refused at its first step, where it sets every input to 0.0 "
                     f"({name} = 0 is out of range); the others start it consistently")
    lines += [textwrap.fill(n, 78, initial_indent="  ", subsequent_indent="    ") for n in notes]
    return "\n".join(lines)
