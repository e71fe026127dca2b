"""MagicFormulaTire: the Appendix B Magic Formula brake force as an FMI 2.0 slave.

Thin adapter: ports and parameters here, the physics is ``abs_physics.magic_formula.MagicFormulaTire``.
"""

from abs_fmu.tire import GEOMETRY_PARAMETERS, MAGIC_FORMULA_PARAMETERS, TireSlave, tire_ports
from abs_physics import magic_formula


class MagicFormulaTire(TireSlave):
    """Magic Formula tire (Tables B.2-B.6: brake force, side force, aligning torque; normalised combined
    slip), forces scaled by 1/theta."""

    PHYSICS = magic_formula.MagicFormulaTire
    description = "Magic Formula tire, Appendix B (Bakker, Nyborg, Pacejka 1987): F_x, F_y, M_z, combined slip"
    # The Magic Formula's shape depends on the load, so mu reads Fz too; in combined slip the brake force
    # reads the slip angle, so vy.
    VARIABLES = (*tire_ports(mu_depends=("v", "vy", "omega", "Fz", "theta"),
                             lateral_depends=("v", "vy", "omega", "Fz", "theta")),
                 *GEOMETRY_PARAMETERS, *MAGIC_FORMULA_PARAMETERS)
