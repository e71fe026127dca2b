"""The Jacobian of an algebraic loop's map x -> G(x) from its FMUs' directional derivatives.

The master solves a loop x = G(x) (``loops.solve``): x holds the loop's outputs, G sets each into the
inputs it is connected to and reads the outputs back. Output i of component c depends on x_j only through
the inputs of c that x_j is connected to, so

    dG_i / dx_j = sum over connections (node j -> c.input) of  d (c.output_i) / d (c.input)

and each FMU gives its part with fmi2GetDirectionalDerivative: one call per component and loop input it
has, seeded with 1 (its unknowns: its outputs in the loop). That is exact where finite differences cost
one loop evaluation per unknown and carry their truncation error. It needs every source component of the
loop to declare providesDirectionalDerivative; ``for_loop`` returns None otherwise (the master then
differences, as before).
"""

from __future__ import annotations

import ctypes
import math

import numpy as np

#: fmi2GetDirectionalDerivative's status codes at most this are a success (fmi2OK, fmi2Warning)
_WARNING = 1


class LoopJacobian:
    """``jacobian()`` -> dG/dx (a list of rows) at the loop inputs the instances hold now."""

    def __init__(self, nodes, parts):
        self.n = len(nodes)
        # [(flush, call, component, unknown vrs, how many, [(input vr, j)], [row i], fail, result array)]
        self._parts = [part + ((ctypes.c_double * part[4])(),) for part in parts]
        self.last = None  # the Jacobian the last call gave (``cut``)

    def __call__(self) -> list[list[float]]:
        n = self.n
        jacobian = [[0.0] * n for _ in range(n)]
        for flush, call, component, unknowns, count, knowns, rows, fail, out in self._parts:
            flush()  # the derivative is at the inputs G last set (staged until the next call)
            for known_vr, j in knowns:
                status = call(component, unknowns, count, known_vr, 1, _ONE, out)
                if status > _WARNING:
                    raise fail("fmi2GetDirectionalDerivative", status)
                for row, value in zip(rows, out):
                    jacobian[row][j] += value
        self.last = [row[:] for row in jacobian]
        return jacobian

    def cut(self) -> list[list[float]] | None:
        """The last Jacobian if the loop was cut there, else None.

        Cut: no output fed back on itself, dG/dx nilpotent (for two outputs dFz/dFx dFx/dFz = 0: a car
        without load transfer, a wheel off the ground). Such a loop is solved by passing its outputs on
        in order, and a Newton step with a Jacobian of that pattern does so whatever its other entries'
        present values; so the master takes its first step with this one and asks the FMUs again only
        if that step does not converge (the convergence test decides, as for every step). A loop that
        is one only by its declared dependencies then costs no derivative calls. The master forgets it
        at the start of a run, so that every run computes the same."""
        j = self.last
        if j is None:
            return None
        if self.n == 2:  # J^2 = tr(J) J - det(J) I (Cayley-Hamilton): zero where both are
            return j if j[0][0] + j[1][1] == 0.0 and j[0][0] * j[1][1] - j[0][1] * j[1][0] == 0.0 else None
        power = np.array(j)  # J^(2^k) with 2^k >= n: zero exactly where J^n is (a car's loop has twelve)
        for _ in range(max(1, math.ceil(math.log2(self.n)))):
            power = power @ power
        return j if not power.any() else None


_ONE = (ctypes.c_double * 1)(1.0)


def provides(component) -> bool:
    """Whether a component's FMU declares providesDirectionalDerivative."""
    cosim = component.fmu.description.coSimulation
    return bool(cosim is not None and cosim.providesDirectionalDerivative)


def for_loop(system, nodes, io) -> LoopJacobian | None:
    """The loop Jacobian of the loop outputs ``nodes`` [(component, output)], or None where a source
    component does not provide directional derivatives or a component of the loop steps at another rate
    than the base step (then which inputs G sets depends on k: the difference quotient handles that)."""
    index = {node: j for j, node in enumerate(nodes)}
    sources = list(dict.fromkeys(c for c, _ in nodes))
    involved = set(sources) | {c.dst for c in system.connections if (c.src, c.output) in index}
    if any(system.components[c].step_multiple != 1 for c in involved):
        return None
    if not all(provides(system.components[c]) for c in sources):
        return None
    parts = []
    for comp in sources:
        variables = system.components[comp].fmu.variables
        rows = [i for i, (c, _) in enumerate(nodes) if c == comp]
        unknowns = (ctypes.c_uint * len(rows))(*[variables[nodes[i][1]].vr for i in rows])
        knowns = [((ctypes.c_uint * 1)(variables[c.input].vr), index[(c.src, c.output)])
                  for c in system.connections if c.dst == comp and (c.src, c.output) in index]
        if not knowns:
            continue
        inst = io[comp].instance
        parts.append((io[comp].flush, inst.c_function("fmi2GetDirectionalDerivative"), inst.component,
                      unknowns, len(rows), knowns, rows, inst.fail))
    return LoopJacobian(nodes, parts)
