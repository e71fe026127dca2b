"""Fit the steady-state LuGre curve to the Magic Formula: how ``table-3.1-corrected`` was made.

Table 3.1 as printed cannot give Fig. 3.4's match with the Magic Formula
(erratum 8): mu_c > mu_s, and sigma1 = 4.9487 s/m drives eq. 3.4.11 to mu ~ 10.
The corrected preset swaps mu_c and mu_s and refits sigma0 and sigma1 by least
squares against the Magic Formula of Table B.5 at the quarter-car load, at
20 m/s (Fig. 3.3/3.4's speed), keeping sigma2, v_s and L as printed.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares

from abs_physics.presets import QUARTER_CAR_LOAD
from abs_physics.registry import MODELS

from .mu_slip import curve, curve_from_values

FIT_SPEED = 20.0
FIT_SLIPS = np.linspace(1e-3, 0.99, 500)


def magic_formula_reference(slips=FIT_SLIPS, load=QUARTER_CAR_LOAD) -> np.ndarray:
    """Table B.5's braking curve under ``load`` (a static map: the same at every speed)."""
    return curve("magic-formula", "table-b.5", load=load)(slips, FIT_SPEED)


def rms_against_magic_formula(preset: str, v: float = FIT_SPEED, slips=FIT_SLIPS) -> float:
    """RMS difference in mu between a LuGre preset's steady curve (as printed: unchecked) and the Magic Formula."""
    mu = curve("lugre-steady", preset, check=False)(slips, v)
    return float(np.sqrt(np.mean((mu - magic_formula_reference(slips)) ** 2)))


def fit_table_3_1(v: float = FIT_SPEED, slips=FIT_SLIPS) -> dict:
    """Least-squares sigma0, sigma1 of Table 3.1 with mu_c/mu_s swapped; returns the parameters and rms."""
    printed = MODELS["LuGreSteadyTire"].default_values("table-3.1-as-printed")
    base = {**printed, "mu_c": printed["mu_s"], "mu_s": printed["mu_c"]}
    target = magic_formula_reference(slips)

    def residual(x):
        return curve_from_values("LuGreSteadyTire", {**base, "sigma0": x[0], "sigma1": x[1]})(slips, v) - target

    fit = least_squares(residual, x0=[100.0, 0.5], bounds=([1.0, 0.0], [5000.0, 10.0]), xtol=1e-12, ftol=1e-12)
    return {"sigma0": float(fit.x[0]), "sigma1": float(fit.x[1]),
            "rms": float(np.sqrt(np.mean(fit.fun**2))), "mu_c": base["mu_c"], "mu_s": base["mu_s"]}
