"""MagicFormulaTire: the Appendix B Magic Formula brake force as an FMI 2.0 slave.

Thin adapter: ports and parameters here, equations in ``abs_physics.magic_formula``.
"""

from types import SimpleNamespace

from abs_fmu.tire import GEOMETRY_PARAMETERS, MAGIC_FORMULA_PARAMETERS, LegacyTireSlave, tire_ports
from abs_physics import magic_formula, slip
from abs_physics.presets import (DEFAULT_MAGIC_FORMULA_PRESET, MAGIC_FORMULA_PRESETS,
                                 magic_formula_coefficients)


class MagicFormulaTire(LegacyTireSlave):
    """Magic Formula tire (Table B.2, Table B.5 F_x row), force scaled by 1/theta."""

    description = "Magic Formula brake-force tire, Appendix B (Bakker, Nyborg, Pacejka 1987)"
    PRESETS = {name: p.values for name, p in MAGIC_FORMULA_PRESETS.items()}
    DEFAULT_PRESET = DEFAULT_MAGIC_FORMULA_PRESET
    # The Magic Formula's shape depends on the load, so mu reads Fz too.
    VARIABLES = (*tire_ports(mu_depends=("v", "omega", "Fz", "theta")),
                 *GEOMETRY_PARAMETERS, *MAGIC_FORMULA_PARAMETERS)

    def build_model(self, values):
        R, v_eps = self.build_geometry(values)
        return SimpleNamespace(R=R, v_eps=v_eps, coefficients=magic_formula_coefficients(values).validated())

    def mu_value(self, model):
        kappa = slip.iso_slip(self.v, self.omega, model.R, model.v_eps)
        return magic_formula.mu(kappa, self.Fz, self.theta, model.coefficients)
