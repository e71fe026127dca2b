"""Magic Formula brake force of Appendix B (Bakker, Nyborg and Pacejka, 1987).

Table B.2 with the F_x row of Table B.5, in that formulation's units: the
vertical load F_z in kN, the longitudinal slip in percent, the force in N:

    F_x = D sin(C arctan(B phi)),   phi = (1 - E) s + (E / B) arctan(B s)
    D = a1 F_z^2 + a2 F_z,   C = 1.65,   B = (a3 F_z^2 + a4 F_z) / (C D exp(a5 F_z))
    E = a6 F_z^2 + a7 F_z + a8          (camber gamma = 0, so a12 drops out)

s is the slip in percent. The formula is odd in s, so with s = 100 kappa (ISO
slip, negative when braking) it gives the ISO-signed force. Like every static
tire here, the force is scaled by 1/theta so that it honours the road signal
the same way the LuGre models do (DESIGN section 3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from .errors import require_range
from .presets import DEFAULT_MAGIC_FORMULA_PRESET, MAGIC_FORMULA_PRESETS
from .tire import Tire


@dataclass(frozen=True)
class MagicFormulaCoefficients:
    """a1..a8 of Table B.5 (F_x row) and the shape factor C of Table B.2."""

    a1: float
    a2: float
    a3: float
    a4: float
    a5: float
    a6: float
    a7: float
    a8: float
    C: float = 1.65

    def validated(self) -> "MagicFormulaCoefficients":
        for f in fields(self):
            require_range(f.name, getattr(self, f.name))
        require_range("C", self.C, 0.0, 2.0, lo_open=True, why="C > 2 makes the curve cross zero")
        return self

    def as_dict(self) -> dict[str, float]:
        return {f.name: getattr(self, f.name) for f in fields(self)}


def coefficients(values: dict) -> MagicFormulaCoefficients:
    """The coefficients from a dict holding (at least) their names, e.g. a preset's values."""
    return MagicFormulaCoefficients(**{k: float(values[k]) for k in MagicFormulaCoefficients.__dataclass_fields__})


def factors(Fz: float, c: MagicFormulaCoefficients) -> tuple[float, float, float, float]:
    """B [1/percent], C, D [N], E of Table B.2 at the vertical load Fz [N]."""
    fz = Fz / 1000.0  # Table B.5 is "with load influence, F_z (kN)"
    D = c.a1 * (fz * fz) + c.a2 * fz
    B = (c.a3 * (fz * fz) + c.a4 * fz) / (c.C * D * math.exp(c.a5 * fz))
    E = c.a6 * (fz * fz) + c.a7 * fz + c.a8
    return B, c.C, D, E


def longitudinal_force(kappa: float, Fz: float, theta: float, c: MagicFormulaCoefficients) -> float:
    """F_x [N] (ISO sign, negative braking) at ISO slip kappa, load Fz [N], road factor theta."""
    B, C, D, E = factors(Fz, c)
    s = 100.0 * kappa
    phi = (1.0 - E) * s + (E / B) * math.atan(B * s)
    return D * math.sin(C * math.atan(B * phi)) / theta


def mu(kappa: float, Fz: float, theta: float, c: MagicFormulaCoefficients) -> float:
    """F_x / F_z. At F_z -> 0 the load-independent limit (a2, a4 terms) is used."""
    fz = max(Fz, 1e-3)
    return longitudinal_force(kappa, fz, theta, c) / fz


def braking_mu(slip, Fz: float, theta: float, c: MagicFormulaCoefficients):
    """Adhesion coefficient mu(lambda) >= 0 at braking slip lambda (thesis sign): ``mu`` at kappa = -lambda
    on an array of slips (the curve) under one load Fz."""
    import numpy as np  # only the curves need arrays; the FMU's single values do not import numpy

    fz = max(float(Fz), 1e-3)
    B, C, D, E = factors(fz, c)
    s = 100.0 * -np.asarray(slip, dtype=float)
    phi = (1.0 - E) * s + (E / B) * np.arctan(B * s)
    return -(D * np.sin(C * np.arctan(B * phi)) / theta / fz)


@dataclass(frozen=True)
class MagicFormulaTire(Tire):
    """The Magic Formula tire: mu of the ISO slip and the load, scaled by 1/theta; no internal state."""

    MODEL = "MagicFormulaTire"
    CURVE_NAME = "magic-formula"
    CURVE_TITLE = "Magic Formula (Appendix B)"
    PRESET_TABLE = MAGIC_FORMULA_PRESETS
    PRESETS = {name: p.values for name, p in MAGIC_FORMULA_PRESETS.items()}
    DEFAULT_PRESET = DEFAULT_MAGIC_FORMULA_PRESET

    coefficients: MagicFormulaCoefficients

    @classmethod
    def from_values(cls, values, *, check: bool = True):
        """check=False takes the coefficients as given (for a curve only)."""
        R, v_eps = cls.geometry(values)
        c = coefficients(values)
        return cls(R, v_eps, c.validated() if check else c)

    def mu(self, x, u):
        return mu(self.kappa(u), u["Fz"], u["theta"], self.coefficients)

    def steady_braking_mu(self, slip_, v, theta, Fz):
        """The static map at braking slip lambda (the same at every speed) under the load Fz > 0."""
        load = require_range("Fz", Fz, 0.0, None, lo_open=True)
        import numpy as np  # a curve: arrays of slip and speed

        return braking_mu(slip_ + 0.0 * np.asarray(v), load, theta, self.coefficients)
