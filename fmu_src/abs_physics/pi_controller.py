"""The PI slip controller of Ch. IV (section 4.4-4.5, Appendix C).

Sampled every T_s with zero-order hold:

    lambda     = (v - R omega) / v                       measured slip
    lambda_ref = min(lambda*(v, theta_hat), lambda_bar)  the peak of the controller's own curve
    e          = lambda_ref - lambda
    I         += K_I T_s e                               (K_I in N m/s: Appendix C's 320 per 5 ms
                                                          sample is K_I = 64 000 N m/s, erratum 6)
    T_b        = K_P e + I

lambda* comes from the controller's own steady-state tire model (its theta_hat is its belief about
the road, not the road itself). Autonomous, the controller alone sets the torque (the thesis's
simulations); modulating, it may only take torque away from the driver's demand, and its
integrator tracks the demand while it does not intervene (bumpless activation). Anti-windup, when
on, stops integrating while the command is held at 0 or at its cap and the error pushes it further
there (conditional integration: an integrator wound below -K_P e integrates back). Appendix C has
neither the slip bound lambda_bar = 0.4 of section 4.5 (erratum 7) nor anti-windup.

Below the speed floor v_eps no slip can be measured (a standing car, or no speed signal yet: FMPy's
simulate_ssp feeds 0.0 to every input at its first step), so a sample there neither integrates nor
acts on the slip: autonomous, the command holds; modulating, the driver's demand passes. Every
shipped stop ends at 0.5 m/s, above the floor, so their results do not depend on this rule.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from . import modulation, slip
from .controller import Sampled, require_sample_period
from .errors import require_range
from .lugre_steady import believed_peak_table
from .presets import PI_PRESETS, lugre_params
from .theta_peaks import ThetaPeaks, reference_peak

if TYPE_CHECKING:  # peak.py needs numpy to build its table; the FMU imports it only then
    from .peak import PeakTable


@dataclass(frozen=True)
class PIParams:
    Kp: float            # N m per unit slip
    Ki: float            # N m per (unit slip s)
    Ts: float            # s
    slip_max: float      # lambda_bar, upper bound of the reference
    anti_windup: bool
    Tb_max: float        # N m, cap of the command (autonomous)
    modulating: bool
    R: float             # m
    v_eps: float = 0.1   # m/s, speed floor of the slip denominator

    def validated(self) -> "PIParams":
        require_range("Kp", self.Kp, 0.0, None)
        require_range("Ki", self.Ki, 0.0, None)
        require_sample_period(self.Ts)
        require_range("slip_max", self.slip_max, 0.0, 1.0, lo_open=True)
        require_range("Tb_max", self.Tb_max, 0.0, None, lo_open=True)
        require_range("R", self.R, 0.0, None, lo_open=True)
        require_range("v_eps", self.v_eps, 0.0, None, lo_open=True)
        return self

    @classmethod
    def from_values(cls, values: dict) -> "PIParams":
        return cls(Kp=float(values["Kp"]), Ki=float(values["Ki"]), Ts=float(values["Ts"]),
                   slip_max=float(values["slip_max"]), anti_windup=bool(values["anti_windup"]),
                   Tb_max=float(values["Tb_max"]), modulating=bool(values["modulating"]),
                   R=float(values["R"])).validated()


@dataclass(frozen=True)
class PIState:
    integral: float = 0.0
    Tb_cmd: float = 0.0
    slip_ref: float = 0.0
    active: bool = False


def sample(state: PIState, v: float, omega: float, Tb_driver: float, lam_star: float, p: PIParams) -> PIState:
    """One controller sample: the new state, whose Tb_cmd holds until the next sample."""
    if abs(v) < p.v_eps:
        if p.modulating:
            cap = modulation.driver_limit(Tb_driver)
            return PIState(cap, cap, state.slip_ref, False)
        return PIState(state.integral, state.Tb_cmd, state.slip_ref, False)
    measured = float(slip.measured_braking_slip(v, omega, p.R, p.v_eps))
    ref = min(lam_star, p.slip_max)
    error = ref - measured
    integral = state.integral + p.Ki * p.Ts * error
    command = p.Kp * error + integral
    cap = modulation.driver_limit(Tb_driver) if p.modulating else p.Tb_max
    if p.modulating and command >= cap:
        # not intervening: the driver's demand passes; the integrator tracks it (bumpless)
        return PIState(cap - p.Kp * error, cap, ref, False)
    if p.anti_windup and ((command > cap and error > 0.0) or (command < 0.0 and error < 0.0)):
        # conditional integration: hold only while the error drives the command further into its limit; an
        # integrator wound below -K_P e (the bumpless branch after an error beyond cap / K_P, e.g. the slip -1
        # of a wheel sliding backwards) then integrates back instead of holding the command at 0 for good
        integral = state.integral
        command = p.Kp * error + integral
    return PIState(integral, min(max(command, 0.0), cap), ref, True)


@dataclass(frozen=True)
class PIController(Sampled):
    """The PI controller: d is its ``PIState``; lambda* from its own steady LuGre curve (``peak_table``)."""

    MODEL = "PIController"
    PRESETS = {name: p.values for name, p in PI_PRESETS.items()}
    DEFAULT_PRESET = "consistent"
    HAS_MODULATING = True
    params: PIParams
    table: "PeakTable"
    peaks: ThetaPeaks  # lambda* on the road an estimator gives (input theta_est)

    @classmethod
    def from_values(cls, values):
        params = PIParams.from_values(values)
        lugre = lugre_params(values).validated()
        table = believed_peak_table(lugre, values)
        return cls(params, table, ThetaPeaks(lugre, int(values["patch_edges"]), float(values["theta_hat"])))

    def initial_discrete(self, u):
        return PIState()

    def sample(self, t, x, u, d):
        lam_star = reference_peak(self.table, self.peaks, abs(u["v"]), u.get("theta_est", 0.0))
        return sample(d, u["v"], u["omega"], u["Tb_driver"], lam_star, self.params)

    def held(self, x, u, d):
        return {"Tb_cmd": d.Tb_cmd, "slip_ref": d.slip_ref, "active": d.active}
