"""One communication step of the master, generated once per run set-up as straight-line Python.

A step of the master (``master``) is the same sequence of calls every time: the components due step in
``system.stepping_order`` (under Gauss-Seidel each first takes the newest outputs of those that stepped
before it), then every connected output is passed on in ``system.propagation`` order, algebraic loops
solved on the way, and the recorded columns are taken. Interpreting that sequence from the system's
tables at every step (which components are due, which writers a value goes to, which columns are
cached) was most of the master's own time, so it is written out here once as two functions,

* ``advance(k, t, h)``: the components' steps from t_k = t to t_k + h (base step h);
* ``propagate(k)``: the values at t_k passed on; returns the recorded row, a tuple,

with every reader, writer and step bound to a name of the generated module and every test of a
component's rate written only where a rate is not the base step's. What the two functions do is exactly
what the master's interpreting loop did, in the same order (the master still interprets during
initialisation, where it measures how much each value changed); ``source`` keeps the generated text for
reading and for tests.
"""

from __future__ import annotations

import keyword
import re
from dataclasses import dataclass
from typing import Callable

from ..system.graph import LoopGroup


@dataclass
class Schedule:
    advance: Callable[[int, float, float], None]
    propagate: Callable[[int], tuple]
    source: str


class _Writer:
    """Source text and the objects it names."""

    def __init__(self):
        self.lines: list[str] = []
        self.names: dict[str, object] = {}
        self._ids: dict[int, str] = {}

    def name(self, label: str, obj) -> str:
        """A module-level name for ``obj`` made from ``label`` (the same object, the same name)."""
        key = id(obj)
        if key not in self._ids:
            name = base = re.sub(r"\W", "_", label)
            if not name.isidentifier() or keyword.iskeyword(name):  # a component named "1st" or "if"
                name = base = "_" + name
            while name in self.names:
                name = f"{base}_{len(self.names)}"
            self._ids[key] = name
            self.names[name] = obj
        return self._ids[key]

    def emit(self, depth: int, line: str) -> None:
        self.lines.append("    " * depth + line)


def _due(counter: str, multiple: int) -> str | None:
    """The test for 'a component of this rate is due at step ``counter``', None when always."""
    return None if multiple == 1 else f"{counter} % {multiple} == 0"


def build(master) -> Schedule:
    """The schedule of a CoSimulation whose inputs and outputs are made (``master._make_io``)."""
    system = master.system
    multiple = master._multiple
    out = _Writer()
    gauss_seidel = system.scenario.algorithm == "gauss-seidel"
    node_of = {id(reader): node for node, reader in master._readers.items()}

    def read(node) -> str:
        """An expression for the value of output ``node``: the cache's test written out where the
        instance's InstanceIO allows it (``inline_read``), else a call of its reader."""
        parts = master.io[node[0]].inline_read(node[1])
        if parts is None:
            reader = master._readers[node]
            return f"{out.name(f'get_{node[0]}_{node[1]}', reader)}()"
        stale, values, fetch, j = parts
        comp = node[0]
        return (f"({out.name(f'{comp}_out', values)}[{j}] if {j} not in {out.name(f'{comp}_stale', stale)} "
                f"else {out.name(f'{comp}_fetch', fetch)}({j}))")

    def write(writer, var: str) -> str:
        """A statement setting the input ``writer`` sets to the local ``var``: skipped where the input
        holds that value already (``inline_write``), else a call of the writer."""
        dst, name = master._write_targets[id(writer)]
        parts = master.io[dst].inline_write(name)
        if parts is None:
            return f"{out.name(f'set_{dst}_{name}', writer)}({var})"
        held, set_at, i = parts
        return f"if {out.name(f'{dst}_in', held)}[{i}] != {var}: {out.name(f'{dst}_set', set_at)}({i}, {var})"

    def emit_if(depth: int, condition: str | None, lines: list[str]) -> None:
        if condition is None:
            for line in lines:
                out.emit(depth, line)
        else:
            out.emit(depth, f"if {condition}:")
            for line in lines:
                out.emit(depth + 1, line)

    # ------------------------------------------------------------------ advance(k, t, h)
    out.emit(0, "def advance(k, t, h):")
    stepped: dict[str, int] = {}  # component stepped before in this step -> its multiple
    for comp in system.stepping_order:
        m = multiple[comp]
        due = _due("k", m)
        lines = []
        if gauss_seidel:
            for src, reader, writer in master._gauss_seidel_inputs[comp]:
                if src not in stepped:
                    continue
                src_due = _due("k", stepped[src])
                passing = [f"g = {read(node_of[id(reader)])}", write(writer, "g")]
                if src_due and src_due != due:
                    lines += [f"if {src_due}:"] + ["    " + line for line in passing]
                else:
                    lines += passing
        step = out.name(f"step_{comp}", master.io[comp].step)
        lines.append(f"{step}(t, h)" if m == 1 else f"{step}(t, {m} * h)")
        emit_if(1, due, lines)
        stepped[comp] = m
    out.emit(1, "return None")

    # ------------------------------------------------------------------ propagate(k)
    out.emit(0, "")
    out.emit(0, "def propagate(k):")
    value: dict[tuple, str] = {}  # node -> the local holding its value at t_k
    cache = out.name("cache", master._cache)

    def pass_on(node, var: str) -> None:
        due = _due("k", multiple[node[0]])
        expression = read(node)
        if due is None:
            out.emit(1, f"{var} = {expression}")
        else:  # held between its steps: the value is kept in the master's cache
            key = out.name(f"{node[0]}_{node[1]}", node)
            emit_if(1, due, [f"{var} = {expression}", f"{cache}[{key}] = {var}"])
            out.emit(1, "else:")
            out.emit(2, f"{var} = {cache}[{key}]")
        for dst_multiple, writer in master._writers[node]:
            emit_if(1, _due("k", dst_multiple), [write(writer, var)])

    for item in system.propagation:
        if isinstance(item, LoopGroup):
            solver = out.name("solve_loop", master._loop_solvers[id(item)])
            out.emit(1, f"{solver}(k, False)")
            for node in item.outputs:
                var = value[node] = f"v{len(value)}"
                key = out.name(f"{node[0]}_{node[1]}", node)
                out.emit(1, f"{var} = {cache}[{key}]")
        else:
            var = value[item] = f"v{len(value)}"
            pass_on(item, var)

    columns = [value[node] if node in value else read(node) for node, _ in master._recorders]
    out.emit(1, f"return ({', '.join(columns)}{',' if len(columns) == 1 else ''})")

    source = "\n".join(out.lines) + "\n"
    namespace = dict(out.names)
    exec(compile(source, f"<schedule of {system.scenario.name}>", "exec"), namespace)
    names = "\n".join(f"#   {name} = {obj!r}" for name, obj in out.names.items())
    return Schedule(namespace["advance"], namespace["propagate"], source + "\n# where\n" + names + "\n")
