"""The monolithic reference: the same scenario as one ODE, solved with scipy's Radau.

Every component becomes its model object (``abs_physics.registry.MODELS``: the same object its
FMU adapter uses); their states form one vector, their outputs are evaluated in the same dependency order the
co-simulation uses (algebraic loops iterated to 1e-13), and the whole is
integrated with Radau (rtol 1e-9 by default). Integration restarts at every
point where an input is not smooth (the driver's breakpoints, controller
sample instants, where discrete updates happen) and at every event: the
wheel locking and unlocking, the road table's breakpoints, and the stop
condition, which ends the run at the exact crossing. This is the ground truth
for the co-simulation's error: no communication step, no zero-order hold.
"""

from __future__ import annotations

import numpy as np

from abs_physics.registry import MODELS

from . import loops
from .master import SimulationError, recorded_columns
from ..system.results import Result
from ..system.scenario import ScenarioError
from ..system.assembly import System, step_count
from ..system.graph import LoopGroup


class Reference:
    def __init__(self, system: System, record: list[str] | None = None, rtol: float = 1e-9, atol: float = 1e-12):
        self.system, self.rtol, self.atol = system, rtol, atol
        self.extra_record = list(record or [])
        missing = [f"{c.name} ({c.model})" for c in system.components.values() if c.model not in MODELS]
        if missing:
            raise ScenarioError("the reference engine has no physics for " + ", ".join(missing)
                                + ": it knows only abs-cosim's own models")

    def _build(self, overrides: dict | None):
        self.models, self.offsets, self.inputs, self.discrete = {}, {}, {}, {}
        offset = 0
        for name, comp in self.system.components.items():
            values = comp.effective_parameters((overrides or {}).get(name))
            model = MODELS[comp.model].from_values(values)
            self.models[name] = model
            self.discrete[name] = None
            self.inputs[name] = {v.name: values[v.name] for v in comp.fmu.variables.values()
                                 if v.causality == "input"}
            self.offsets[name] = slice(offset, offset + model.n)
            offset += model.n
        self.n = offset
        self._fans = {}  # (component, output) -> [(component, input)] it feeds
        for c in self.system.connections:
            self._fans.setdefault((c.src, c.output), []).append((c.dst, c.input))
        self._held = {}
        self._loop_terms = {}  # id(LoopGroup) -> what its Jacobian sums (``_loop_jacobian``), or False

    # --------------------------------------------------------------- signals
    def _evaluate(self, t: float, y: np.ndarray) -> dict:
        """Set every model's inputs from the outputs they are connected to, in dependency order."""
        self._held = {}  # component -> its outputs at (t, y) and the inputs it holds (``_output``)
        for item in self.system.propagation:
            if not isinstance(item, LoopGroup):
                self._pass(item, t, y)
                continue
            nodes = item.outputs

            def G(x):
                for node, value in zip(nodes, x):
                    self._set_from(node, value)
                return np.array([self._output(node, t, y) for node in nodes])

            start = np.array([self._output(node, t, y) for node in nodes])
            try:
                solution = loops.solve(G, start, tol=1e-13, jacobian=self._loop_jacobian(item, t, y))
            except loops.LoopError as err:
                raise SimulationError(f"reference: algebraic loop at t = {t:g} s {err}") from None
            for node, value in zip(nodes, solution):
                self._set_from(node, value)
        return self.inputs

    def _loop_jacobian(self, loop: LoopGroup, t: float, y: np.ndarray):
        """dG/dx of a loop from its models' ``partials`` (as ``loop_jacobian`` builds it from the FMUs'
        directional derivatives), at the inputs G last set; None where a model of the loop has none (the
        solver then differences G: one evaluation per unknown, twelve on a four-wheel car)."""
        terms = self._loop_terms.get(id(loop))
        if terms is None:
            index = {node: j for j, node in enumerate(loop.outputs)}
            terms = [(comp, output, [(c.input, index[(c.src, c.output)]) for c in self.system.connections
                                     if c.dst == comp and (c.src, c.output) in index])
                     for comp, output in loop.outputs]
            if any(self.models[comp].partials is None for comp, _ in loop.outputs):
                terms = False
            self._loop_terms[id(loop)] = terms
        if terms is False:
            return None

        def jacobian():
            rows, partials = [], {}
            for comp, output, feeds in terms:
                p = partials.get(comp)
                if p is None:
                    outputs = self._held.get(comp)
                    p = partials[comp] = self.models[comp].partials(t, y[self.offsets[comp]], self.inputs[comp],
                                                                    self.discrete[comp], outputs)
                row = [0.0] * len(terms)
                slopes = p.get(output, {})
                for name, j in feeds:
                    row[j] += slopes.get(name, 0.0)
                rows.append(row)
            return rows

        return jacobian

    def _output(self, node, t, y) -> float:
        """One output at (t, y) and the inputs held. A model computes all its outputs at once (a car: forty
        of them), so they are kept until one of its inputs changes (``_set_from``) or (t, y) does."""
        comp, output = node
        outputs = self._held.get(comp)
        if outputs is None:
            outputs = self.models[comp].outputs(t, y[self.offsets[comp]], self.inputs[comp], self.discrete[comp])
            self._held[comp] = outputs
        return outputs[output]

    def _set_from(self, node, value) -> None:
        for dst, name in self._fans.get(node, ()):
            self.inputs[dst][name] = value
            self._held.pop(dst, None)

    def _pass(self, node, t, y) -> None:
        self._set_from(node, self._output(node, t, y))

    def _value(self, comp: str, var: str, t: float, y: np.ndarray) -> float:
        model = self.models[comp]
        if var in self.inputs[comp]:
            return self.inputs[comp][var]
        outputs = model.outputs(t, y[self.offsets[comp]], self.inputs[comp], self.discrete[comp])
        if var not in outputs:
            raise ScenarioError(f"reference: {comp}.{var} is not an input or output the reference computes")
        return outputs[var]

    def _rhs(self, t, y):
        self._evaluate(t, y)
        dy = np.empty(self.n)
        for name, model in self.models.items():
            if model.n:
                dy[self.offsets[name]] = model.derivatives(t, y[self.offsets[name]], self.inputs[name],
                                                           self.discrete[name])
        return dy

    # ------------------------------------------------------------------ run
    def run(self, overrides: dict | None = None, progress=None) -> Result:
        from scipy.integrate import solve_ivp  # here, not at the top: scipy.integrate costs ~0.3 s to import

        sc = self.system.scenario
        self._build(overrides)
        columns = recorded_columns(self.system, self.extra_record)  # the co-simulation's columns
        t0, t_end, h = sc.start_time, sc.stop_time, sc.step
        grid = t0 + h * np.arange(step_count(sc) + 1)
        y = np.zeros(self.n)
        # initial states that depend on inputs (steady starts) may change the inputs: settle them
        for _ in range(4):
            self._evaluate(t0, y)
            for name, model in self.models.items():
                y[self.offsets[name]] = model.initial(self.inputs[name])
                self.discrete[name] = model.initial_discrete(self.inputs[name])
        events = self._events()
        stops = self._stop_event()
        rows, times = [], []
        t, stopped = t0, False
        boundaries = self._boundaries(t0, t_end)
        next_grid = 0
        eps = 1e-9 * h
        while t < t_end - 1e-12 and not stopped:
            self._sample(t, y)
            # grid points at this instant are recorded after the discrete updates, as the co-simulation does
            while next_grid < len(grid) and grid[next_grid] <= t + eps:
                rows.append(self._row(columns, t, y))
                times.append(grid[next_grid])
                next_grid += 1
            t_next = next(b for b in boundaries if b > t + 1e-12)
            fns = [self._event_fn(e) for e in events] + ([stops] if stops else [])
            sol = solve_ivp(self._rhs, (t, t_next), y, method="Radau", rtol=self.rtol, atol=self.atol,
                            dense_output=True, events=fns)
            if sol.status == -1:
                raise SimulationError(f"reference: the ODE solver failed at t = {sol.t[-1]:g} s: {sol.message}")
            t_stop = sol.t[-1]
            while next_grid < len(grid) and grid[next_grid] < t_stop - eps:
                rows.append(self._row(columns, grid[next_grid], sol.sol(grid[next_grid])))
                times.append(grid[next_grid])
                next_grid += 1
            y = sol.y[:, -1].copy()
            if sol.status == 1:  # an event: which one fired first
                fired = [i for i, te in enumerate(sol.t_events) if len(te)]
                i = min(fired, key=lambda j: sol.t_events[j][0])
                if stops and i == len(fns) - 1:
                    stopped = True
                    rows.append(self._row(columns, t_stop, y))
                    times.append(t_stop)
                else:
                    self._evaluate(t_stop, y)
                    name, event = events[i]
                    sub = self.offsets[name]
                    y[sub], self.discrete[name] = event.on(t_stop, y[sub], self.inputs[name], self.discrete[name])
            t = t_stop
            if progress:
                progress(int((t - t0) / h), len(grid) - 1)
        if not stopped:
            self._sample(t, y)
            while next_grid < len(grid):
                rows.append(self._row(columns, t, y))
                times.append(grid[next_grid])
                next_grid += 1
        signals = np.array(rows, dtype=float) if rows else np.zeros((0, len(columns)))
        return Result(sc.name, "reference", np.array(times),
                      {f"{c}.{v}": signals[:, i] for i, (c, v) in enumerate(columns)}, h,
                      str(sc.stop_when) if sc.stop_when else None, stopped,
                      info={"solver": "Radau", "rtol": self.rtol, "atol": self.atol})

    def _row(self, columns, t, y):
        self._evaluate(t, y)
        return [self._value(c, v, t, y) for c, v in columns]

    def _events(self):
        return [(name, e) for name, model in self.models.items() for e in model.events()]

    def _event_fn(self, entry):
        name, event = entry

        def fn(t, y):
            self._evaluate(t, y)
            return event.fn(t, y[self.offsets[name]], self.inputs[name], self.discrete[name])

        fn.terminal, fn.direction = True, event.direction
        return fn

    def _stop_event(self):
        stop = self.system.scenario.stop_when
        if stop is None:
            return None

        def fn(t, y):
            self._evaluate(t, y)
            return self._value(stop.component, stop.variable, t, y) - stop.value

        fn.terminal = True
        fn.direction = -1 if stop.op in ("<=", "<") else 1
        return fn

    def _boundaries(self, t0, t_end):
        points = {t_end}
        for model in self.models.values():
            points.update(b for b in model.breakpoints() if t0 < b < t_end)
            if model.sample_period:
                k = np.arange(1, int(np.floor((t_end - t0) / model.sample_period + 1e-9)) + 1)
                points.update(t0 + k * model.sample_period)
        return sorted(points)

    def _sample(self, t, y):
        for name, model in self.models.items():
            if model.sample_period and abs(((t - self.system.scenario.start_time) / model.sample_period)
                                           - round((t - self.system.scenario.start_time) / model.sample_period)) < 1e-9:
                self._evaluate(t, y)
                self.discrete[name] = model.sample(t, y[self.offsets[name]], self.inputs[name], self.discrete[name])

