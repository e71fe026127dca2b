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

import functools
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


def shape(x: float, B: float, C: float, D: float, E: float) -> float:
    """D sin(C arctan(B phi)), phi = (1 - E) x + (E / B) arctan(B x): the Magic Formula's curve (Table B.2)."""
    phi = (1.0 - E) * x + (E / B) * math.atan(B * x)
    return D * math.sin(C * math.atan(B * phi))


def longitudinal_force(kappa: float, Fz: float, theta: float, c: MagicFormulaCoefficients) -> float:
    """F_x [N] (ISO sign, negative braking) at ISO slip kappa, load Fz [N], road factor theta."""
    return shape(100.0 * kappa, *factors(Fz, c)) / theta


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
class LateralCoefficients:
    """a1..a13 of one row of Tables B.5-B.6 (F_y or M_z) and that formula's shape factor C."""

    a1: float
    a2: float
    a3: float
    a4: float
    a5: float
    a6: float
    a7: float
    a8: float
    a9: float
    a10: float
    a11: float
    a12: float
    a13: float
    C: float

    def validated(self, row: str, c_max: float) -> "LateralCoefficients":
        for f in fields(self):
            require_range(f"{row}_{f.name}", getattr(self, f.name))
        require_range(f"{row}_C", self.C, 0.0, c_max, lo_open=True)
        return self


#: the parameter names of a lateral row: "<row>_a1" ... "<row>_a13", "<row>_C"
def lateral_coefficients(values: dict, row: str) -> LateralCoefficients:
    """The F_y (row "fy") or M_z (row "mz") coefficients from a dict holding "<row>_a1" ... "<row>_C"."""
    return LateralCoefficients(**{k: float(values[f"{row}_{k}"]) for k in LateralCoefficients.__dataclass_fields__})


def side_force_factors(Fz: float, gamma: float, c: LateralCoefficients) -> tuple[float, ...]:
    """B, C, D, E, S_h, S_v of Table B.4 (side force) at the load Fz [N] and camber gamma [deg]."""
    fz = Fz / 1000.0
    D = c.a1 * (fz * fz) + c.a2 * fz
    B = c.a3 * math.sin(c.a4 * math.atan(c.a5 * fz)) / (c.C * D) * (1.0 - c.a12 * abs(gamma))
    E = c.a6 * (fz * fz) + c.a7 * fz + c.a8
    return B, c.C, D, E, c.a9 * gamma, (c.a10 * (fz * fz) + c.a11 * fz) * gamma


def aligning_torque_factors(Fz: float, gamma: float, c: LateralCoefficients) -> tuple[float, ...]:
    """B, C, D, E, S_h, S_v of Table B.3 (aligning torque) at the load Fz [N] and camber gamma [deg].

    Erratum: Table B.3 divides E by (1 - a12 gamma), as B.2 does, and leaves its a13 (0.070 in Table B.6)
    unused; Bakker, Nyborg and Pacejka's aligning torque has E / (1 - a13 |gamma|). Both vanish at gamma = 0."""
    fz = Fz / 1000.0
    D = c.a1 * (fz * fz) + c.a2 * fz
    B = (c.a3 * (fz * fz) + c.a4 * fz) / (c.C * D * math.exp(c.a5 * fz)) * (1.0 - c.a12 * abs(gamma))
    E = (c.a6 * (fz * fz) + c.a7 * fz + c.a8) / (1.0 - c.a13 * abs(gamma))
    return B, c.C, D, E, c.a9 * gamma, (c.a10 * (fz * fz) + c.a11 * fz) * gamma


@functools.lru_cache(maxsize=64)  # a tire's outputs and partials at one load ask twice; four tires interleave
def peak_slip(B: float, C: float, E: float) -> float:
    """The slip x_m > 0 where the curve ``shape`` peaks: B phi(x_m) = tan(pi / (2 C)), solved by Newton
    (phi is increasing for E < 1). A curve with no interior peak (C <= 1, or E >= 1) has none; the
    normalisation then takes its characteristic slip 1/|B| instead, which keeps every reduction exact."""
    if C <= 1.0 or E >= 1.0:
        return 1.0 / abs(B)
    b = abs(B)
    phi_m = math.tan(math.pi / (2.0 * C)) / b
    x = phi_m
    for _ in range(60):
        f = (1.0 - E) * x + (E / b) * math.atan(b * x) - phi_m
        step = f / ((1.0 - E) + E / (1.0 + (b * x) ** 2))
        x -= step
        if abs(step) <= 1e-14 * x:
            break
    return x


def combined(kappa: float, alpha: float, Fz: float, theta: float, gamma: float, cx: MagicFormulaCoefficients,
             cy: LateralCoefficients, cz: LateralCoefficients) -> tuple[float, float, float]:
    """(F_x [N], F_y [N], M_z [N m]) at ISO slip kappa, slip angle alpha [rad], load Fz [N] (floored at
    1 mN as ``mu`` does), road factor theta and camber gamma [rad], by the normalised-slip method of the
    module's docstring. alpha = gamma = 0 is Table B.2 exactly, kappa = 0 Tables B.3 and B.4 exactly."""
    fz = max(Fz, 1e-3)
    if alpha == 0.0 and gamma == 0.0:  # pure braking: Table B.2 as ``longitudinal_force`` computes it
        return longitudinal_force(kappa, fz, theta, cx), 0.0, 0.0
    g = math.degrees(gamma)
    By, Cy, Dy, Ey, Shy, Svy = side_force_factors(fz, g, cy)
    Bz, Cz, Dz, Ez, Shz, Svz = aligning_torque_factors(fz, g, cz)
    a = math.degrees(alpha) + Shy  # the shifted angle of Table B.4
    a_z = math.degrees(alpha) + Shz
    if kappa == 0.0:  # pure cornering: Tables B.4 and B.3
        return 0.0, (shape(a, By, Cy, Dy, Ey) + Svy) / theta, (shape(a_z, Bz, Cz, Dz, Ez) + Svz) / theta
    Bx, Cx, Dx, Ex = factors(fz, cx)
    s = 100.0 * kappa
    s_m, a_m = peak_slip(Bx, Cx, Ex), peak_slip(By, Cy, Ey)
    n_x, n_y = s / s_m, a / a_m
    rho = math.hypot(n_x, n_y)
    fx = n_x / rho * shape(rho * s_m, Bx, Cx, Dx, Ex)
    fy = n_y / rho * shape(rho * a_m, By, Cy, Dy, Ey) + Svy
    w_y = abs(n_y) / rho
    mz = (w_y * shape(a_z / w_y, Bz, Cz, Dz, Ez) if w_y > 0.0 else 0.0) + Svz
    return fx / theta, fy / theta, mz / theta


@dataclass(frozen=True)
class MagicFormulaTire(Tire):
    """The Magic Formula tire: mu of the ISO slip and the load, scaled by 1/theta; no internal state."""

    MODEL = "MagicFormulaTire"
    CURVE_NAME = "magic-formula"
    CURVE_TITLE = "Magic Formula (Appendix B)"
    PRESET_TABLE = MAGIC_FORMULA_PRESETS
    PRESETS = {name: p.values for name, p in MAGIC_FORMULA_PRESETS.items()}
    DEFAULT_PRESET = DEFAULT_MAGIC_FORMULA_PRESET
    DEFAULTS = {"camber": 0.0}

    coefficients: MagicFormulaCoefficients
    side_force: LateralCoefficients
    aligning_torque: LateralCoefficients
    camber: float  # rad

    @classmethod
    def from_values(cls, values, *, check: bool = True):
        """check=False takes the coefficients as given (for a curve only)."""
        R, v_eps = cls.geometry(values)
        c, cy, cz = coefficients(values), lateral_coefficients(values, "fy"), lateral_coefficients(values, "mz")
        if check:
            c, cy, cz = c.validated(), cy.validated("fy", 2.0), cz.validated("mz", 3.0)
        return cls(R, v_eps, c, cy, cz, float(values["camber"]))

    def mu(self, x, u):
        return mu(self.kappa(u), u["Fz"], u["theta"], self.coefficients)

    def outputs(self, t, x, u, d=None):
        fz = u["Fz"]
        load = max(fz, 1e-3)  # ``mu``'s floor: the load-independent limit at F_z -> 0
        fx, fy, mz = combined(self.kappa(u), self.alpha(u), fz, u["theta"], self.camber, self.coefficients,
                              self.side_force, self.aligning_torque)
        return self.outputs_from(u, fx / load, 0.0, fy / load, mz)

    def partials(self, t, x, u, d=None, outputs=None):
        """The outputs' slopes in the inputs: ``magic_formula_slopes.combined_slopes`` in (kappa, alpha, F_z)
        chained through kappa(v, omega) and alpha(v, vy), the 1/theta and, below 1 mN, ``mu``'s floor
        (there F_x = mu(1 mN) F_z: linear in F_z; M_z, not a force per load, is held)."""
        from .magic_formula_slopes import combined_slopes  # the slopes only where a host asks for them

        fz, theta = u["Fz"], u["theta"]
        load = max(fz, 1e-3)
        floored = fz < 1e-3
        kappa, alpha = self.kappa(u), self.alpha(u)
        if outputs is not None and fz > 0.0:  # the master has just read them: F_x = mu F_z, F_y = mu_y F_z
            forces = (outputs["mu"] * load, outputs["Fy"] / fz * load, outputs["Mz"])
        else:
            forces = combined(kappa, alpha, fz, theta, self.camber, self.coefficients, self.side_force,
                              self.aligning_torque)
        d_kappa, d_alpha, d_load = combined_slopes(kappa, alpha, load, self.camber, self.coefficients,
                                                   self.side_force, self.aligning_torque)
        k_u, a_u = self.kappa_partials(u), self.alpha_partials(u)
        scale = fz / load  # F_x = mu F_z with mu = f_x(load) / load
        result = {}
        for name, i, per_load in (("Fx", 0, True), ("Fy", 1, True), ("Mz", 2, False)):
            s = scale if per_load else 1.0
            f_k, f_a = d_kappa[i] / theta * s, d_alpha[i] / theta * s
            if floored:
                f_z = forces[i] / load if per_load else 0.0
            else:
                f_z = d_load[i] / theta
            result[name] = {"v": f_k * k_u["v"] + f_a * a_u["v"], "vy": f_a * a_u["vy"],
                            "omega": f_k * k_u["omega"], "Fz": f_z, "theta": -forces[i] / theta * s}
        fx = result["Fx"]  # mu = F_x / F_z above the floor, f_x(1 mN) / 1 mN below it
        result["mu"] = {k: fx[k] / fz if not floored else fx[k] / scale / load for k in ("v", "vy", "omega", "theta")}
        result["mu"]["Fz"] = 0.0 if floored else (d_load[0] / theta - forces[0] / load) / load
        result.update(kappa=k_u, alpha=a_u, z={})
        return result

    def steady_braking_mu(self, slip_, v, theta, Fz):
        """The static map at braking slip lambda (the same at every speed) under the load Fz > 0."""
        load = require_range("Fz", Fz, 0.0, None, lo_open=True)
        import numpy as np  # a curve: arrays of slip and speed

        return braking_mu(slip_ + 0.0 * np.asarray(v), load, theta, self.coefficients)
