"""The master's generated schedule (schedule.py) does exactly what interpreting the system's tables did,
bit for bit, at one rate and at several; and at one rate it is straight-line code."""

import numpy as np
import pytest

from abs_cosim.engines import schedule
from abs_cosim.engines.master import CoSimulation
from abs_cosim.measure import metrics
from abs_cosim.engines.simulation import prepare
from abs_cosim.system.assembly import build_system
from abs_cosim.system.graph import LoopGroup


class Interpreting(CoSimulation):
    """The master as it was before the schedule was generated: each step read from the tables."""

    def _make_io(self, columns) -> None:
        super()._make_io(columns)
        self._schedule = schedule.Schedule(self._advance, self._propagate_and_record, "interpreted")

    def _advance(self, k, t, h):
        gauss_seidel = self.system.scenario.algorithm == "gauss-seidel"
        stepped = set()
        for name in self.system.stepping_order:
            multiple = self._multiple[name]
            if k % multiple:
                continue
            if gauss_seidel:
                for src, read, write in self._gauss_seidel_inputs[name]:
                    if src in stepped:
                        write(read())
            self.io[name].step(t, multiple * h)
            stepped.add(name)

    def _propagate_and_record(self, k):
        for item in self.system.propagation:
            if isinstance(item, LoopGroup):
                self._loop_solvers[id(item)](k)
            else:
                self._pass_on(item, k)
        cache = self._cache
        return tuple(cache[node] if node in cache else read() for node, read in self._recorders)


def _run(master_class, scenario, algorithm, steps: dict, stop_time=0.8):
    sc = prepare(scenario, stop_time=stop_time, algorithm=algorithm)
    for name, step in steps.items():
        sc.components[name].step = step
    system = build_system(sc)
    try:
        with master_class(system, metrics.signals_needed(system)) as m:
            m.run()
            return m.run(), m  # the second run: instances reset, as in a sweep
    finally:
        system.close()


CASES = [
    ("panic-dry", {}),
    ("thesis-smc", {}),
    ("panic-dry", {"abs": 2e-3, "road": 3e-3}),   # a slow controller and a slower road
    ("panic-dry", {"tire": 2e-3}),                # the loop's components at two rates
    ("thesis-open-loop", {"driver": 5e-3}),
]


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
@pytest.mark.parametrize("scenario,steps", CASES, ids=[f"{s}{'-' + '-'.join(d) if d else ''}" for s, d in CASES])
def test_the_schedule_does_what_interpreting_did(built_fmus, scenario, algorithm, steps):
    compiled, m = _run(CoSimulation, scenario, algorithm, steps)
    interpreted, i = _run(Interpreting, scenario, algorithm, steps)
    assert compiled.signals.keys() == interpreted.signals.keys()
    assert np.array_equal(compiled.time, interpreted.time)
    for name in compiled.signals:
        assert np.array_equal(compiled[name], interpreted[name], equal_nan=True), name
    assert m.loop_evaluations == i.loop_evaluations
    if steps:
        assert "%" in m._schedule.source  # the rates are tested where they differ ...
    else:
        assert "%" not in m._schedule.source  # ... and nowhere at one rate


def test_at_one_rate_a_step_is_the_components_steps_in_order_then_straight_line_passing_on(built_fmus):
    _, m = _run(CoSimulation, "panic-dry", "gauss-seidel", {}, stop_time=0.01)
    advance, propagate = m._schedule.source.split("def propagate(k):")
    steps = [line.strip() for line in advance.splitlines() if line.strip().startswith("step_")]
    assert steps == [f"step_{name}(t, h)" for name in m.system.stepping_order]
    # Gauss-Seidel: the tire, stepping after the car, first takes the car's new speed (output 0 of the
    # car's cached outputs, into input 0 of the tire's, sent only if it changed)
    assert advance.index("g = (car_out[0] if 0 not in car_stale else car_fetch(0))\n"
                         "    if tire_in[0] != g: tire_set(0, g)\n") < advance.index("step_tire(t, h)")
    assert "for " not in propagate and "solve_loop(k, False)" in propagate


def test_any_component_name_makes_a_valid_distinct_python_name():
    """Component names come from the scenario file (a quoted TOML key can be anything)."""
    out = schedule._Writer()
    objects = [object() for _ in range(6)]
    names = [out.name(label, obj) for label, obj in zip(
        ["step_front left", "1st_out", "if", "step_front-left", "get_car_v", "get_car_v"], objects)]
    assert all(n.isidentifier() for n in names) and len(set(names)) == 6, names
    assert out.name("anything", objects[0]) == names[0]  # the same object keeps its name
