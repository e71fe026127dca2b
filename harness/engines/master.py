"""The co-simulation master: fixed-step Gauss-Seidel or Jacobi on FMPy, multi-rate, with
initialisation to a fixed point and algebraic loops iterated.

Time grid. t_k = t0 + k h with an integer k, so a long run does not drift.
Component c steps every m_c base steps (multi-rate): at k with k mod m_c = 0,
over m_c h. Between its steps its outputs are held and its inputs are not set.

A communication point. Outputs are passed on in the order the declared
dependencies give (``system.propagation``): an output is read after the inputs
it depends on directly have been set. Outputs that depend on each other within
the point (an algebraic loop, e.g. a car's load transfer F_z(a_x(F_x)) and a
tire's F_x(F_z)) are solved together to ``loop_tolerance`` (``loops``: Newton
on the loop's outputs, which plain iteration would not always reach). Where
every FMU whose outputs are in the loop provides directional derivatives, the
Newton step uses them (``loop_jacobian``) and starts from the previous point's
solution: G there (which sets only what the inputs do not hold already) and,
for a loop as nearly affine as load transfer, one Newton step confirmed by a
second evaluation. Otherwise the Jacobian is differenced as before, from the
outputs read at the inputs held. ``loop_evaluations`` counts the evaluations
(a set of every loop input and a read of every loop output; the differencing
path's first read counts as one) since initialisation ended.

Initialisation. In initialisation mode the connections are passed on
repeatedly until no value changes by more than ``init_tolerance`` (relative),
so the run starts from consistent values -- FMPy's simulate_ssp starts every
connection at 0 instead.

Stepping. Jacobi: every component due steps from the values of t_k. Gauss-
Seidel: components step one after another in ``system.stepping_order`` (a
component that reads another's states steps after it) and each first takes the
newest outputs of the components that stepped before it. A step is written out
once, when the inputs and outputs are made, as straight-line code
(``schedule``); initialisation interprets the same tables.

Errors. Any failed FMI call stops the run: SimulationError names the instance,
the FMI function and status, the time and the FMU's message, and carries what
was computed so far (``.result``), which the caller writes to disk.

Instances are made once and reset (fmi2Reset) between runs of the same
CoSimulation, as sweeps need.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from . import loop_jacobian, loops, schedule
from ..fmi.fmu import STATUS, FmuError
from ..fmi.ports import InstanceIO
from ..system.results import Result
from ..system.scenario import ScenarioError, parse_signal
from ..system.assembly import System, step_count
from ..system.graph import LoopGroup


class SimulationError(RuntimeError):
    """A run that could not finish; ``result`` holds the signals up to the failure, ``written`` the
    file a command wrote them to (the command line names it)."""

    def __init__(self, message: str, result: Result | None = None, error: dict | None = None):
        super().__init__(message)
        self.result = result
        self.error = error or {}
        self.written = None


def _change(old, new) -> float:
    """Relative change between two connection values (0 for equal non-numbers)."""
    if isinstance(new, (bool, str)) or isinstance(old, (bool, str)) or old is None:
        return 0.0 if old == new else np.inf
    return abs(new - old) / (1.0 + abs(new))


def recorded_columns(system: System, extra: list[str] = ()) -> list[tuple[str, str]]:
    """What a run records: every connected output, the scenario's ``record`` list, the stop
    signal, and ``extra`` (e.g. what the metrics need), each once."""
    sc = system.scenario
    wanted = [(c.src, c.output) for c in system.connections]
    wanted += [parse_signal(r, "recorded variable") for r in list(sc.record) + list(extra)]
    if sc.stop_when:
        wanted.append((sc.stop_when.component, sc.stop_when.variable))
    for comp, var in wanted:
        if comp not in system.components or var not in system.components[comp].fmu.variables:
            raise ScenarioError(f"cannot record {comp}.{var}: no such variable")
    return list(dict.fromkeys(wanted))


class CoSimulation:
    """Run a System's FMUs together. Reuse it for many runs: instances are reset, not remade."""

    def __init__(self, system: System, record: list[str] | None = None):
        self.system = system
        self.instances = {}
        self.extra_record = list(record or [])
        self.io: dict[str, InstanceIO] = {}
        self._columns = None
        self._used = False
        self._cache = {}  # (component, output) -> its value at the last communication point
        self._loop_solvers = {}  # id(LoopGroup) -> its solver (_loop_solver)
        self._schedule = None  # one step as straight-line code (schedule.py), made with the inputs and outputs
        self.loop_evaluations = 0  # loop evaluations since initialisation ended (module docstring)

    # ---------------------------------------------------------------- set-up
    def _prepare_instances(self, columns):
        if not self.instances:
            for name, comp in self.system.components.items():
                self.instances[name] = comp.fmu.instantiate(name)
        elif self._used:
            for inst in self.instances.values():
                inst.reset()
        if columns != self._columns:  # the first run, or the recorded variables changed
            self._make_io(columns)
            self._columns = columns
        for io in self.io.values():
            io.forget()
        self._used = True

    def _make_io(self, columns) -> None:
        """Each instance's staged inputs and cached outputs (ports.py), and the wiring as ready
        readers and writers, so that a communication point looks nothing up by name."""
        system = self.system
        inputs = {name: [] for name in system.components}
        outputs = {name: [] for name in system.components}
        for c in system.connections:
            inputs[c.dst].append(c.input)
            outputs[c.src].append(c.output)
        for comp, var in columns:
            outputs[comp].append(var)
        self._multiple = {name: comp.step_multiple for name, comp in system.components.items()}
        self.io = {name: InstanceIO(self.instances[name], inputs[name], outputs[name],
                                    comp.output_dependencies())
                   for name, comp in system.components.items()}
        self._readers = {}   # (component, variable) -> () -> value
        self._writers = {}   # (component, output) -> [(destination's step multiple, (value) -> None)]
        self._gauss_seidel_inputs = {name: [] for name in system.components}  # [(source, read, write)]
        self._write_targets = {}  # id(writer) -> (component, input): for the schedule
        for c in system.connections:
            node = (c.src, c.output)
            read = self._readers.setdefault(node, self.io[c.src].reader(c.output))
            write = self.io[c.dst].writer(c.input)
            self._write_targets[id(write)] = (c.dst, c.input)
            self._writers.setdefault(node, []).append((self._multiple[c.dst], write))
            self._gauss_seidel_inputs[c.dst].append((c.src, read, write))
        for node in columns:
            self._readers.setdefault(node, self.io[node[0]].reader(node[1]))
        self._recorders = [(node, self._readers[node]) for node in columns]
        self._loop_solvers = {id(item): self._loop_solver(item) for item in system.propagation
                              if isinstance(item, LoopGroup)}
        self._schedule = schedule.build(self)

    def close(self) -> None:
        for inst in self.instances.values():
            inst.free()
        self.instances, self.io, self._columns = {}, {}, None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # ----------------------------------------------------------------- a run
    def run(self, overrides: dict | None = None, progress: Callable[[int, int], None] | None = None) -> Result:
        """Simulate once. ``overrides``: {component: {parameter: value}} on top of the scenario's."""
        system, sc = self.system, self.system.scenario
        params = {name: dict(comp.parameters) for name, comp in system.components.items()}
        for name, values in (overrides or {}).items():
            if name not in params:
                raise ScenarioError(f"override for unknown component {name!r}")
            params[name].update(values)
        columns = recorded_columns(system, self.extra_record)
        rows: list[list] = []
        times: list[float] = []
        state = {"time": sc.start_time, "k": 0}
        try:
            self._prepare_instances(columns)
            self._initialize(params, state)
            h, n_steps, t0 = sc.step, step_count(sc), sc.start_time
            stop = sc.stop_when
            stop_column = columns.index((stop.component, stop.variable)) if stop else None
            self._record(rows, times, t0)
            stopped = False
            advance, propagate = self._schedule.advance, self._schedule.propagate
            last = n_steps - 1
            for k in range(n_steps):
                t = state["time"] = t0 + k * h
                advance(k, t, h)
                t = state["time"] = t0 + (k + 1) * h
                row = propagate(k + 1)
                rows.append(row)
                times.append(t)
                if progress and (k % 200 == 0 or k == last):
                    progress(k + 1, n_steps)
                if stop and stop.holds(row[stop_column]):
                    stopped = True
                    break
        except (FmuError, SimulationError) as err:
            partial = self._result(columns, rows, times, stopped=False)
            info = self._error_info(err, state)
            partial.error = info
            raise SimulationError(f"run failed: {err}", partial, info) from None
        return self._result(columns, rows, times, stopped)

    def _initialize(self, params: dict, state: dict) -> None:
        sc = self.system.scenario
        for name, inst in self.instances.items():
            inst.setup(sc.start_time, sc.stop_time)
            inst.enter_initialization()
            if params[name]:
                inst.set(**params[name])
            self.io[name].outputs_changed()
        self._cache.clear()
        for solver in self._loop_solvers.values():
            solver.forget()  # what a previous run's loops learnt (LoopJacobian.cut)
        for iteration in range(1, sc.init_max_iterations + 1):
            change = self._propagate(0)
            if change <= sc.init_tolerance:
                break
        else:
            raise SimulationError(f"initialisation did not reach a fixed point in {sc.init_max_iterations} "
                                  f"iterations (last relative change {change:.3g} > init_tolerance "
                                  f"{sc.init_tolerance:g})")
        self.init_iterations = iteration
        for name, inst in self.instances.items():
            self.io[name].flush()
            inst.exit_initialization()
            self.io[name].outputs_changed()
        self._propagate(0)
        self.loop_evaluations = 0

    def _pass_on(self, node, k: int) -> float:
        """Read one connected output (if its component is due) and set it into its destinations."""
        old = self._cache.get(node)
        if k % self._multiple[node[0]] == 0 or old is None:
            value = self._readers[node]()
            self._cache[node] = value
        else:
            value = old
        for multiple, write in self._writers[node]:
            if k % multiple == 0:
                write(value)
        return _change(old, value)

    def _propagate(self, k: int) -> float:
        """Pass every connected output on, in dependency order; returns the largest relative change."""
        largest = 0.0
        for item in self.system.propagation:
            if isinstance(item, LoopGroup):
                change = self._loop_solvers[id(item)](k)
            else:
                change = self._pass_on(item, k)
            if change > largest:
                largest = change
        return largest

    def _loop_solver(self, loop: LoopGroup) -> Callable[[int, bool], float]:
        """The solver of an algebraic loop (outputs that depend on each other within the point):
        ``solve(k, measure=True)`` solves x = G(x) at step k, leaves the solution in the cache and
        passes it on; returns the largest relative change of the loop's outputs if ``measure``."""
        sc = self.system.scenario
        multiple, cache = self._multiple, self._cache
        nodes = loop.outputs
        jacobian = loop_jacobian.for_loop(self.system, nodes, self.io)
        rates = {multiple[c] for c, _ in nodes} | {m for node in nodes for m, _ in self._writers[node]}
        # at a step where every component of the loop is due (at every step when all run at the base
        # rate) what G sets and reads is fixed: made once here
        every, always = self._loop_map(nodes, 0), rates == {1}

        def solve(k: int, measure: bool = True) -> float:
            if always or all(k % m == 0 for m in rates):
                due, writers, readers, G = every
            else:
                due = [node for node in nodes if k % multiple[node[0]] == 0]
                for node in nodes:
                    if node not in due:  # a slower component's held output takes part as a constant
                        self._pass_on(node, k)
                if not due:
                    return 0.0
                due, writers, readers, G = self._loop_map(due, k)
            previous = [cache.get(node) for node in due]
            try:
                if jacobian is not None and len(due) == len(nodes) and None not in previous:
                    # from the previous solution: G there sets nothing the inputs do not hold already (the
                    # writers skip equal values) unless a Gauss-Seidel step passed a newer output on
                    solution = loops.solve(G, previous, sc.loop_tolerance, sc.loop_max_iterations,
                                           jacobian=jacobian, guess=jacobian.cut())
                else:
                    self.loop_evaluations += 1
                    start = [read() for read in readers]
                    solution = loops.solve(G, start, sc.loop_tolerance, sc.loop_max_iterations)
            except loops.LoopError as err:
                names = ", ".join(f"{c}.{o}" for c, o in nodes)
                raise SimulationError(f"algebraic loop {{{names}}} at t = {sc.start_time + k * sc.step:g} s {err}") \
                    from None
            largest = 0.0
            for node, node_writers, value in zip(due, writers, solution):
                value = float(value)
                if measure:
                    largest = max(largest, _change(cache.get(node), value))
                cache[node] = value
                for write in node_writers:
                    write(value)
            return largest

        def forget() -> None:
            if jacobian is not None:
                jacobian.last = None

        solve.forget = forget
        return solve

    def _loop_map(self, due, k: int):
        """(due, writers, readers, G) of a loop at step k: G(x) sets the loop's due outputs x into the
        inputs due and reads them back."""
        writers = [[write for multiple, write in self._writers[node] if k % multiple == 0] for node in due]
        readers = [self._readers[node] for node in due]

        def G(x):
            self.loop_evaluations += 1
            for node_writers, value in zip(writers, x):
                for write in node_writers:
                    write(value)
            return [read() for read in readers]

        return due, writers, readers, G

    def _record(self, rows, times, t) -> None:
        cache = self._cache
        rows.append([cache[node] if node in cache else read() for node, read in self._recorders])
        times.append(t)

    def _result(self, columns, rows, times, stopped: bool) -> Result:
        sc = self.system.scenario
        data = np.array(rows, dtype=float) if rows else np.zeros((0, len(columns)))
        signals = {f"{c}.{v}": data[:, i] for i, (c, v) in enumerate(columns)}
        return Result(sc.name, "cosim", np.array(times), signals, sc.step,
                      str(sc.stop_when) if sc.stop_when else None, stopped,
                      info={"algorithm": sc.algorithm, "init_iterations": getattr(self, "init_iterations", None),
                            "loop_evaluations": self.loop_evaluations})

    @staticmethod
    def _error_info(err, state) -> dict:
        if isinstance(err, FmuError):
            return {"component": err.instance, "function": err.function,
                    "status": STATUS[err.status] if 0 <= err.status < len(STATUS) else err.status,
                    "time": state["time"], "message": err.messages[-1] if err.messages else ""}
        return {"component": None, "function": None, "status": None, "time": state["time"], "message": str(err)}
