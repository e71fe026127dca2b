"""LuGreDistributedTire: the distributed LuGre tire of eq. 3.2.2-3.2.4 / 3.4.1-3.4.3 as an FMI 2.0 slave.

Thin adapter: ports and parameters here, equations in ``abs_physics.lugre_distributed``.
"""

from types import SimpleNamespace

import numpy as np

from abs_fmu.slave import Var
from abs_fmu.tire import GEOMETRY_PARAMETERS, LUGRE_PARAMETERS, PATCH_EDGES, LegacyTireSlave, tire_ports
from abs_physics import lugre_distributed as patch
from abs_physics import slip
from abs_physics.presets import DEFAULT_LUGRE_PRESET, LUGRE_PRESETS, lugre_params


class LuGreDistributedTire(LegacyTireSlave):
    """Distributed LuGre tire: a bristle field on N patch cells, advanced exactly over each step."""

    description = "Distributed LuGre dynamic-friction tire on N patch cells (Gao, eq. 3.2.2-3.4.3)"
    PRESETS = {name: p.values for name, p in LUGRE_PRESETS.items()}
    DEFAULT_PRESET = DEFAULT_LUGRE_PRESET
    VARIABLES = (
        *tire_ports(z_initial=("v", "omega", "theta")),
        *GEOMETRY_PARAMETERS,
        *LUGRE_PARAMETERS,
        PATCH_EDGES,
        Var("n_cells", "parameter", type="Integer", start=50,
            description="N, cells along the contact patch (>= 1)"),
        Var("load_distribution", "parameter", type="Integer", start=0,
            description="normal load along the patch: 0 = uniform (thesis), 1 = parabolic"),
        Var("start_in_steady_state", "parameter", type="Boolean", start=True,
            description="start the field at its steady state for the initial inputs (a rolling wheel: 0); "
                        "false: 0, so a slip at t = 0 gives the spike sigma1 dz/dt = sigma1 v_r"),
    )

    def __init__(self, **kwargs):
        self.field = np.zeros(0)
        super().__init__(**kwargs)

    def build_model(self, values):
        R, v_eps = self.build_geometry(values)
        lugre = lugre_params(values).validated()
        grid = patch.patch_grid(values["n_cells"], lugre.L, values["patch_edges"], values["load_distribution"])
        return SimpleNamespace(R=R, v_eps=v_eps, lugre=lugre, grid=grid,
                               start_steady=bool(values["start_in_steady_state"]))

    def initialize_state(self, model):
        if model.start_steady:
            self.field = patch.steady_field(slip.start_relative_velocity(self.v, self.omega, model.R),
                                            self.rim_speed(model),
                                            self.theta, model.lugre, model.grid)
        else:
            self.field = np.zeros(model.grid.cells)

    def advance(self, model, t, h):
        self.field = patch.field_step(self.field, self.relative_velocity(model), self.rim_speed(model),
                                      h, self.theta, model.lugre, model.grid)

    def _field(self, model):
        # Before initialisation the field is not sized yet: it is zero.
        return self.field if self.field.size == model.grid.cells else np.zeros(model.grid.cells)

    def mu_value(self, model):
        return patch.mu(self._field(model), self.relative_velocity(model), self.theta, model.lugre, model.grid)

    def mean_deflection(self, model):
        return patch.mean_deflection(self._field(model), model.grid)

    def save_state(self):
        return {"field": self.field.tolist()}

    def load_state(self, state):
        self.field = np.asarray(state["field"], dtype=float)
