"""LuGreSteadyTire: the static LuGre map of eq. 3.4.11 (Appendix C/D) as an FMI 2.0 slave.

Thin adapter: ports and parameters here, equations in ``abs_physics.lugre_steady``.
"""

from types import SimpleNamespace

from abs_fmu.tire import GEOMETRY_PARAMETERS, LUGRE_PARAMETERS, PATCH_EDGES, LegacyTireSlave, tire_ports
from abs_physics import lugre_steady
from abs_physics.errors import require_choice
from abs_physics.presets import DEFAULT_LUGRE_PRESET, LUGRE_PRESETS, lugre_params


class LuGreSteadyTire(LegacyTireSlave):
    """Steady-state LuGre tire: mu(v_r, R omega, theta) of eq. 3.4.11; no internal state."""

    description = "Steady-state LuGre tire, eq. 3.4.11 / Appendix C-D (Gao)"
    PRESETS = {name: p.values for name, p in LUGRE_PRESETS.items()}
    DEFAULT_PRESET = DEFAULT_LUGRE_PRESET
    VARIABLES = (*tire_ports(), *GEOMETRY_PARAMETERS, *LUGRE_PARAMETERS, PATCH_EDGES)

    def build_model(self, values):
        R, v_eps = self.build_geometry(values)
        return SimpleNamespace(R=R, v_eps=v_eps, lugre=lugre_params(values).validated(),
                               edges=require_choice("patch_edges", values["patch_edges"], (1, 2)))

    def mu_value(self, model):
        return lugre_steady.steady_mu(self.relative_velocity(model), self.rim_speed(model),
                                      self.theta, model.lugre, model.edges)
