"""The physics of each of our FMUs as an in-process block, for the monolithic reference solver.

A block has continuous states (``n``, ``initial``, ``rates``), algebraic
``outputs`` of its states and inputs, optional modes switched by events (the
wheel's lock), breakpoints where its inputs or outputs are not smooth, and a
sample period for discrete updates (controllers). Each block calls the same
``abs_physics`` functions its FMU adapter calls, with the parameters resolved
the same way, so the two engines differ only in how they integrate.
"""

from __future__ import annotations

import numpy as np

from abs_physics import lugre_distributed, lugre_lumped, lugre_steady, magic_formula, slip, slip_table
from abs_physics.presets import lugre_params, magic_formula_coefficients


class Event:
    """A zero crossing of ``fn(t, x, u)`` (in ``direction``) that calls ``on(t, x, u) -> x``."""

    def __init__(self, name, fn, direction, on):
        self.name, self.fn, self.direction, self.on = name, fn, direction, on


class Block:
    n = 0
    sample_period: float | None = None

    def __init__(self, name: str, values: dict):
        self.name, self.values = name, values

    def initial(self, t0: float, u: dict) -> np.ndarray:
        return np.zeros(self.n)

    def outputs(self, t: float, x: np.ndarray, u: dict) -> dict:
        return {}

    def rates(self, t: float, x: np.ndarray, u: dict) -> np.ndarray:
        return np.zeros(self.n)

    def events(self) -> list[Event]:
        return []

    def breakpoints(self) -> list[float]:
        return []

    def sample(self, t: float, x: np.ndarray, u: dict) -> None:
        """Discrete update at t = k * sample_period (controllers)."""


class _TireBlock(Block):
    def __init__(self, name, values):
        super().__init__(name, values)
        self.R = float(values["R"])
        self.v_eps = float(values["v_eps"])

    def mu(self, x, u) -> float:
        raise NotImplementedError

    def outputs(self, t, x, u):
        mu = float(self.mu(x, u))
        return {"Fx": mu * u["Fz"], "mu": mu, "kappa": float(slip.iso_slip(u["v"], u["omega"], self.R, self.v_eps)),
                "z": self.mean_z(x)}

    def mean_z(self, x) -> float:
        return 0.0

    def v_r(self, u):
        return float(slip.relative_velocity(u["v"], u["omega"], self.R))


class LuGreSteadyBlock(_TireBlock):
    def __init__(self, name, values):
        super().__init__(name, values)
        self.p = lugre_params(values).validated()
        self.edges = int(values["patch_edges"])

    def mu(self, x, u):
        return lugre_steady.steady_mu(self.v_r(u), abs(self.R * u["omega"]), u["theta"], self.p, self.edges)


class MagicFormulaBlock(_TireBlock):
    def __init__(self, name, values):
        super().__init__(name, values)
        self.c = magic_formula_coefficients(values).validated()

    def mu(self, x, u):
        return magic_formula.mu(slip.iso_slip(u["v"], u["omega"], self.R, self.v_eps), u["Fz"], u["theta"], self.c)


class LuGreLumpedBlock(_TireBlock):
    n = 1

    def __init__(self, name, values):
        super().__init__(name, values)
        self.p = lugre_params(values).validated()
        self.steady_start = bool(values["start_in_steady_state"])

    def initial(self, t0, u):
        v_r = slip.start_relative_velocity(u["v"], u["omega"], self.R)  # a rolling start: undeflected
        return np.array([float(lugre_lumped.steady_z(v_r, u["theta"], self.p)) if self.steady_start else 0.0])

    def mu(self, x, u):
        return lugre_lumped.mu(x[0], self.v_r(u), u["theta"], self.p)

    def mean_z(self, x):
        return float(x[0])

    def rates(self, t, x, u):
        return np.array([lugre_lumped.z_rate(x[0], self.v_r(u), u["theta"], self.p)])


class LuGreDistributedBlock(_TireBlock):
    def __init__(self, name, values):
        super().__init__(name, values)
        self.p = lugre_params(values).validated()
        self.grid = lugre_distributed.patch_grid(values["n_cells"], self.p.L, values["patch_edges"],
                                                 values["load_distribution"])
        self.n = self.grid.cells
        self.steady_start = bool(values["start_in_steady_state"])

    def initial(self, t0, u):
        if self.steady_start:
            return lugre_distributed.steady_field(slip.start_relative_velocity(u["v"], u["omega"], self.R),
                                                  abs(self.R * u["omega"]), u["theta"], self.p, self.grid)
        return np.zeros(self.n)

    def mu(self, x, u):
        return lugre_distributed.mu(x, self.v_r(u), u["theta"], self.p, self.grid)

    def mean_z(self, x):
        return lugre_distributed.mean_deflection(x, self.grid)

    def rates(self, t, x, u):
        return lugre_distributed.field_rate(x, self.v_r(u), abs(self.R * u["omega"]), u["theta"], self.p, self.grid)


class SlipTableBlock(_TireBlock):
    def __init__(self, name, values):
        super().__init__(name, values)
        self.table = slip_table.slip_table(values["table"])

    def mu(self, x, u):
        return slip_table.mu(slip.iso_slip(u["v"], u["omega"], self.R, self.v_eps), u["theta"], self.table)


BLOCKS = {
    "LuGreSteadyTire": LuGreSteadyBlock,
    "MagicFormulaTire": MagicFormulaBlock,
    "LuGreLumpedTire": LuGreLumpedBlock,
    "LuGreDistributedTire": LuGreDistributedBlock,
    "SlipTableTire": SlipTableBlock,
}
