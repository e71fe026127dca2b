"""The sliding-mode slip controller of Ch. V (eq. 5.17-5.22, Appendix D).

State variables of the Ch. V plant (eq. 5.3-5.11): x1 = z (the lumped LuGre bristle state, assumed
measurable), x2 = v, x3 = v_r = R omega - v. With f0 = sigma0 |x3| / g(x3) and

    f1 = f0 x1
    f2 = G (sigma0 x1 + (sigma1 + sigma2) x3) - C_av x2^2
    f3 = a sigma0 x1 + (a sigma1 - G sigma2) x3 + C_av x2^2 - sigma_w (x2 + x3) / J,  a = -(G + F_n R^2 / J)

(G the gravitational acceleration, F_n = M G, C_av = C_a / M), the controller samples every T_s:

    s     = x3 + delta lambda_max x2                             (eq. 5.17; the code has delta = 1.58,
                                                                  the text 1: erratum 11)
    beta1 = -(a sigma1 f1 + delta G sigma1 f1 lambda_max)
    beta2 = f3 + delta lambda_max f2 + delta x2 (lambda_max - lambda_max,prev) / T_s
    P_b   = K_a s + beta1 rho1 sat(s beta1 / phi1) + beta2 rho2 sat(s beta2 / phi2),   P_b <= P_max
    T_b   = K_b P_b

lambda_max is the peak of the controller's own steady curve (Appendix D computes it with theta = 1
while its plant runs on theta = 0.6, erratum 9). On the surface s = 0 the slip is delta lambda_max.
Appendix D's second saturation has a missing divisor (`sat2=sliding*beta2/;`, erratum 11): phi2
stands for it; both saturations are at their limits in the thesis's runs, so it does not matter there.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import TYPE_CHECKING

from . import modulation
from .controller import Sampled, require_sample_period
from .errors import require_range
from .lugre import LuGreParams, stribeck
from .lugre_steady import believed_peak_table
from .presets import SMC_PRESETS, lugre_params
from .theta_peaks import ThetaPeaks, reference_peak

if TYPE_CHECKING:  # peak.py needs numpy to build its table; the FMU imports it only then
    from .peak import PeakTable


@dataclass(frozen=True)
class SMCParams:
    Ka: float
    rho1: float
    rho2: float
    delta: float
    phi1: float
    phi2: float
    Pb_max: float
    Kb: float            # N m per unit pressure (T_b = K_b P_b)
    Ts: float
    M: float             # kg, the plant's mass
    J: float             # kg m^2
    R: float             # m
    G: float             # m/s^2
    Ca: float            # kg/m, drag F_a = Ca v^2
    sigma_omega: float   # N m s, viscous wheel resistance of eq. 5.1
    modulating: bool
    lugre: LuGreParams

    def validated(self) -> "SMCParams":
        for name in ("Ka", "rho1", "rho2", "Ca", "sigma_omega"):
            require_range(name, getattr(self, name), 0.0, None)
        for name in ("phi1", "phi2", "Pb_max", "Kb", "M", "J", "R", "G", "delta"):
            require_range(name, getattr(self, name), 0.0, None, lo_open=True)
        require_sample_period(self.Ts)
        self.lugre.validated()
        return self

    @classmethod
    def from_values(cls, values: dict) -> "SMCParams":
        numbers = {f.name: float(values[f.name]) for f in fields(cls) if f.name not in ("lugre", "modulating")}
        return cls(**numbers, modulating=bool(values["modulating"]), lugre=lugre_params(values)).validated()


@dataclass(frozen=True)
class SMCState:
    lam_prev: float
    Pb: float = 0.0
    Tb_cmd: float = 0.0
    slip_ref: float = 0.0
    active: bool = False
    surface: float = 0.0


def _sat(x: float) -> float:
    """sat(x): x clipped to [-1, 1]."""
    return min(max(x, -1.0), 1.0)


def sample(state: SMCState, z: float, v: float, omega: float, Tb_driver: float, lam_max: float,
           p: SMCParams) -> SMCState:
    """One controller sample (Appendix D's loop body)."""
    q = p.lugre
    x1, x2, x3 = z, v, p.R * omega - v
    Cav = p.Ca / p.M
    a = -(p.G + p.M * p.G * p.R**2 / p.J)
    f1 = q.sigma0 * abs(x3) / stribeck(x3, q) * x1
    f2 = p.G * (q.sigma0 * x1 + (q.sigma1 + q.sigma2) * x3) - Cav * x2**2
    f3 = a * q.sigma0 * x1 + (a * q.sigma1 - p.G * q.sigma2) * x3 + Cav * x2**2 - p.sigma_omega * (x2 + x3) / p.J
    s = x3 + p.delta * lam_max * x2
    beta1 = -(a * q.sigma1 * f1 + p.delta * p.G * q.sigma1 * f1 * lam_max)
    beta2 = f3 + p.delta * lam_max * f2 + p.delta * x2 * (lam_max - state.lam_prev) / p.Ts
    Pb = p.Ka * s + beta1 * p.rho1 * _sat(s * beta1 / p.phi1) + beta2 * p.rho2 * _sat(s * beta2 / p.phi2)
    Pb = min(Pb, p.Pb_max)
    torque = max(p.Kb * Pb, 0.0)
    active = True
    if p.modulating:
        active = torque < Tb_driver
        torque = modulation.cap_by_driver(torque, Tb_driver)
    return SMCState(lam_max, Pb, torque, p.delta * lam_max, active, s)


@dataclass(frozen=True)
class SlidingModeController(Sampled):
    """The sliding-mode controller: d is its ``SMCState`` (lambda_max,prev starts at lambda_max(v0));
    a model-based controller, bound to the car's mass, inertia, drag and g."""

    MODEL = "SlidingModeController"
    PRESETS = {name: p.values for name, p in SMC_PRESETS.items()}
    DEFAULT_PRESET = "thesis-as-coded"
    HAS_MODULATING = True
    BINDS = {"M": "m", "J": "J", "Ca": "Ca", "G": "g"}
    params: SMCParams
    table: "PeakTable"
    peaks: ThetaPeaks  # lambda_max on the road an estimator gives (input theta_est)

    @classmethod
    def from_values(cls, values):
        params = SMCParams.from_values(values)
        return cls(params, believed_peak_table(params.lugre, values),
                   ThetaPeaks(params.lugre, int(values["patch_edges"]), float(values["theta_hat"])))

    def lam_max(self, u) -> float:
        return reference_peak(self.table, self.peaks, u["v"], u.get("theta_est", 0.0))

    def initial_discrete(self, u):
        return SMCState(lam_prev=self.lam_max(u))

    def sample(self, t, x, u, d):
        return sample(d, u["z"], u["v"], u["omega"], u["Tb_driver"], self.lam_max(u), self.params)

    def held(self, x, u, d):
        return {"Tb_cmd": d.Tb_cmd, "slip_ref": d.slip_ref, "active": d.active, "surface": d.surface}
