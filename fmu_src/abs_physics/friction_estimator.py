"""What every road-friction estimator shares: the wheel's measured force, the least-squares update of theta.

An estimator (DESIGN section 8: inputs omega, v, Tb, optionally ax; outputs theta_hat, confidence) sees only
what a car can measure: the wheel speed, the reference speed estimate, the brake torque *command* and,
optionally, the body's deceleration. Never the tire's force or the road's theta. Sampled every Ts:

1. The brake torque at the wheel is the command through the estimator's model of the actuator (a lag
   with rate limits, ``actuator.torque_step``, the same law as the BrakeActuator; tau = 0 and no limits:
   the torque is the command).
2. The wheel equation (eq. 4.1, J domega/dt = -R F_x - T_b - M_roll) gives the braking force over the last
   interval from the change of omega (a difference over Ts: inputs are held, so no noise is amplified here):

       mu_meas = (T_b,mean + M_roll + J (omega_k - omega_k-1) / Ts) / (R F_z)

   with M_roll = R f_r(v) F_z of eq. 4.5 (``quarter_car.rolling_coefficient``) and F_z = F_n - m_lt a_x:
   the static load and, where a_x is measured, the longitudinal load transfer (m_lt = m_eq of eq. 4.8).
3. A tire model of the estimator's own predicts the same mean force, mu_hat(q), from the measured slip;
   q = 1/theta, since force scales nearly as 1/theta (eq. 3.4.1 divides g by theta): the problem is close
   to linear in q. Recursive least squares with exponential forgetting (Gauss-Newton on the prediction
   error, the recursive prediction-error method) updates q:

       s = d mu_hat / d q,   I <- f I + s^2 Ts,   q <- q + s (mu_meas - mu_hat) Ts / I,   f = exp(-Ts / T_f)

   clipped to [1/theta_max, 1/theta_min], I starting at PRIOR_SAMPLES samples' worth of the first informative
   sample's s^2 Ts (the belief theta_initial as a prior, forgotten as the data are). T_f, the forgetting time, is how long the estimate remembers
   the road it has seen: short enough to follow a jump of theta in a few tenths of a second.
4. Excitation. Only a braked wheel (T_b > excitation_torque) at speed (v > excitation_speed), between
   excitation_slip and lock_slip, whose force shows theta (step 5's r^2 >= excitation_sensitivity) teaches
   anything; otherwise the estimate and what it knows hold. A locked or standing wheel's omega says nothing
   about its force. At vanishing slip every road gives the same force (the curves share their slope at the
   origin: theta enters eq. 3.4.11 only through g), so how much a slip shows theta depends on the road:
   r^2 = 0.05 at 2 % slip on a dry road, 0.72 on ice. A gate on r^2 (0.1: above 3 % slip on a dry road,
   from 0.5 % on ice), evaluated at the current estimate, learns wherever the force can correct it --
   a wheel that believes ice and grips at 1 % slip on a dry road -- and nowhere a model's transient errors
   would outweigh what the sample says about theta (docs/robustness.md measures both gates).
5. Confidence: the forgetting-weighted mean, over the samples that taught something, of the square of the
   model's relative sensitivity r = (q / mu_hat) d mu_hat / d q, starting from 0 (nothing seen):

       c <- f c + (1 - f) min(r^2, 1)

   r is 1 where the force scales as 1/theta (a wheel near or past its peak, r^2 = 0.79 at the dry road's
   peak slip, 0.91 on ice) and 0 where theta cannot be seen (r^2 = 0.05 at 2 % slip on a dry road): the
   confidence says how well the recent braking determines theta, and rises over about T_f from the first.

The two estimators differ only in step 3's model: ``slip_rls`` (the steady mu-slip curve, eq. 3.4.11) and
``lugre_observer`` (the lumped LuGre dynamics run as an observer). Their sensitivity is a finite difference
in q of the same prediction (for the observer, of its state too), so both are written once here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import cached_property
from typing import Any, ClassVar

from . import slip
from .actuator import ActuatorParams, torque_step
from .bounds import TS_MAX, TS_MIN
from .errors import ParameterError, require_choice, require_range
from .lugre import LuGreParams
from .model import SampledModel
from .quarter_car import rolling_coefficient

#: relative step of q for the prediction's sensitivity
SENSITIVITY_STEP = 1e-6
#: the weight of the initial belief, in samples of the first informative sample's sensitivity (step 3)
PRIOR_SAMPLES = 2


@dataclass(frozen=True)
class EstimatorParams:
    """theta_initial, theta_min, theta_max [1]; forgetting_time, Ts [s]; the wheel: J [kg m^2],
    R [m], Fn [N], load_transfer [kg], rolling f0, fs, K_mph; excitation_torque [N m], excitation_speed [m/s],
    excitation_slip, lock_slip [1]; the actuator model: tau [s], rate_apply, rate_release [N m/s]."""

    theta_initial: float
    theta_min: float
    theta_max: float
    forgetting_time: float
    Ts: float
    J: float
    R: float
    Fn: float
    load_transfer: float
    f0: float
    fs: float
    K_mph: float
    excitation_torque: float
    excitation_speed: float
    excitation_slip: float
    excitation_sensitivity: float
    lock_slip: float
    tau: float
    rate_apply: float
    rate_release: float

    def validated(self) -> "EstimatorParams":
        require_range("theta_min", self.theta_min, 0.0, None, lo_open=True)
        require_range("theta_max", self.theta_max, self.theta_min, None, why="at least theta_min")
        require_range("theta_initial", self.theta_initial, self.theta_min, self.theta_max,
                      why="between theta_min and theta_max")
        require_range("forgetting_time", self.forgetting_time, 0.0, None, lo_open=True)
        require_range("Ts", self.Ts, TS_MIN, TS_MAX, why="an estimator's sample time")
        for name in ("J", "R", "Fn"):
            require_range(name, getattr(self, name), 0.0, None, lo_open=True)
        require_range("lock_slip", self.lock_slip, self.excitation_slip, 1.0, lo_open=True,
                      why="above excitation_slip")
        return self

    @classmethod
    def from_values(cls, values: dict) -> "EstimatorParams":
        return cls(**{name: float(values[name]) for name in cls.__dataclass_fields__}).validated()

    @cached_property
    def actuator(self) -> ActuatorParams:
        """The estimator's model of the brake actuator (torque mode, no cap)."""
        return ActuatorParams(mode=0, tau=self.tau, rate_apply=self.rate_apply, rate_release=self.rate_release,
                              Tb_max=1e6, modulating=False, K_p=1.0, fast_build=1.0, slow_build=1.0,
                              slow_dump=1.0, fast_dump=1.0)


@dataclass(frozen=True)
class EstimatorState:
    """q = 1/theta_hat; info, the forgetting-weighted sum of s^2 Ts; confidence (step 5); the previous
    sample's omega, v, ax and modelled torque (None before the first sample); Tb_cmd, the command held since
    it; model, the tire model's own state (the observer's z and its sensitivity; None for a steady model)."""

    q: float
    info: float = 0.0
    confidence: float = 0.0
    omega: float | None = None
    v: float = 0.0
    ax: float = 0.0
    Tb: float = 0.0
    Tb_cmd: float = 0.0
    model: Any = None


def measured_mu(omega0: float, omega1: float, v: float, Tb_mean: float, Fz: float, p: EstimatorParams) -> float:
    """The mean braking force over one interval per unit load, from the wheel equation (eq. 4.1, 4.5)."""
    rolling = p.R * rolling_coefficient(abs(v), p.f0, p.fs, p.K_mph) * Fz
    return (Tb_mean + rolling + p.J * (omega1 - omega0) / p.Ts) / (p.R * Fz)


def excited(v: float, lam: float, Tb_mean: float, omega0: float, omega1: float, p: EstimatorParams) -> bool:
    """The interval tells theta apart (module docstring, step 4)."""
    return (v > p.excitation_speed and Tb_mean > p.excitation_torque and p.excitation_slip < lam < p.lock_slip
            and omega0 > 0.0 and omega1 > 0.0)


@dataclass(frozen=True)
class FrictionEstimator(SampledModel):
    """Base of the estimators' physics: a sampled model whose discrete state is an ``EstimatorState``.

    Subclasses give ``predict(extra, v_r, rim_speed, q) -> (mu_hat, extra_after)``: the mean braking force
    (>= 0 braking) per unit load their tire model predicts over one interval with the slip velocity v_r and
    rim speed R|omega| held, from their own state ``extra`` (None at the start), for q = 1/theta. A model with
    a state (``STATEFUL``) also gives ``perturbed`` and ``with_sensitivity``, so that its state carries its
    own sensitivity to q."""

    ROLE = "estimator"
    #: the tire-model parameters a scenario copies from the controller the estimator serves
    TIRE_PARAMETERS: ClassVar[tuple[str, ...]] = ()
    #: the tire model has a state that must follow the wheel between the samples that teach something
    STATEFUL: ClassVar[bool] = False

    params: EstimatorParams

    def predict(self, extra, v_r: float, rim_speed: float, q: float) -> tuple[float, Any]:
        raise NotImplementedError

    def sensitivity(self, extra, v_r: float, rim_speed: float, q: float) -> tuple[float, float, Any]:
        """(mu_hat, d mu_hat / d q, extra after the interval), the derivative by a step in q."""
        dq = SENSITIVITY_STEP * q
        mu_hat, after = self.predict(extra, v_r, rim_speed, q)
        mu_up, after_up = self.predict(self.perturbed(extra, dq), v_r, rim_speed, q + dq)
        return mu_hat, (mu_up - mu_hat) / dq, self.with_sensitivity(after, after_up, dq)

    def perturbed(self, extra, dq: float):
        """The model's state as it would be had q been q + dq all along (a state with memory of q)."""
        return extra

    def with_sensitivity(self, after, after_up, dq: float):
        """The state after the interval, given the same interval's state had q been q + dq (``after_up``)."""
        return after

    def initial_discrete(self, u):
        return EstimatorState(q=1.0 / self.params.theta_initial)

    def held(self, x, u, d: EstimatorState) -> dict:
        return {"theta_hat": 1.0 / d.q, "confidence": d.confidence}

    def sample(self, t, x, u, d: EstimatorState) -> EstimatorState:
        """One sample: the interval since the previous one gives a measurement and an update of q."""
        p = self.params
        omega, v, ax = float(u["omega"]), abs(float(u["v"])), float(u.get("ax", 0.0))
        Tb_cmd = float(u["Tb"])
        if d.omega is None:  # the first sample: nothing measured yet, only where the wheel is
            # the actuator taken as settled on the command it has
            return replace(d, omega=omega, v=v, ax=ax, Tb=min(max(Tb_cmd, 0.0), 1e6), Tb_cmd=Tb_cmd)
        actuator = p.actuator
        target = min(max(d.Tb_cmd, 0.0), 1e6)
        Tb = torque_step(d.Tb, target, p.Ts, actuator)
        # the torque's mean over the interval: the command itself through an ideal actuator, else the trapezoid
        Tb_mean = target if actuator.ideal else 0.5 * (d.Tb + Tb)
        v_mid, omega_mid, ax_mid = 0.5 * (d.v + v), 0.5 * (d.omega + omega), 0.5 * (d.ax + ax)
        new = replace(d, omega=omega, v=v, ax=ax, Tb=Tb, Tb_cmd=Tb_cmd)
        if v_mid <= 0.0:
            return new
        lam = slip.measured_braking_slip(v_mid, omega_mid, p.R, 1e-3)
        v_r, rim = p.R * abs(omega_mid) - v_mid, p.R * abs(omega_mid)
        if not excited(v_mid, lam, Tb_mean, d.omega, omega, p):
            if not self.STATEFUL:
                return new
            # the tire model's own state still follows the wheel (the observer keeps tracking z and dz/dq, so
            # that its first informative sample sees the right sensitivity)
            return replace(new, model=self.sensitivity(d.model, v_r, rim, d.q)[2])
        Fz = max(p.Fn - p.load_transfer * ax_mid, 1e-3 * p.Fn)
        y = measured_mu(d.omega, omega, v_mid, Tb_mean, Fz, p)
        mu_hat, s, extra = self.sensitivity(d.model, v_r, rim, d.q)
        relative = s * d.q / mu_hat if mu_hat > 0.0 else 0.0
        if relative * relative < p.excitation_sensitivity:  # theta barely shows in this force: learn nothing
            return replace(new, model=extra)
        f = math.exp(-p.Ts / p.forgetting_time)
        # the first informative sample counts against a prior of PRIOR_SAMPLES samples that agree with the
        # belief, forgotten as the data are: one sample's model error cannot throw the estimate to a bound
        info = f * d.info + s * s * p.Ts * (1.0 if d.info > 0.0 else 1.0 + PRIOR_SAMPLES)
        q = d.q + s * (y - mu_hat) * p.Ts / info if info > 0.0 else d.q
        q = min(max(q, 1.0 / p.theta_max), 1.0 / p.theta_min)
        confidence = f * d.confidence + (1.0 - f) * min(relative * relative, 1.0)
        if q != d.q:
            extra = self.perturbed(extra, q - d.q)  # the model's memory moves with q, as the sensitivity says
        return replace(new, q=q, info=info, confidence=confidence, model=extra)


@dataclass(frozen=True)
class LuGreEstimator(FrictionEstimator):
    """An estimator whose tire model is a LuGre model: the LuGre parameters and patch edges of the controller
    it serves (``TIRE_PARAMETERS``, which a scenario copies from that controller)."""

    TIRE_PARAMETERS = (*LuGreParams.__dataclass_fields__, "patch_edges")

    lugre: LuGreParams = None
    edges: int = 2

    @classmethod
    def from_values(cls, values):
        from .presets import lugre_params

        return cls(estimator_params(values), lugre_params(values).validated(),
                   int(require_choice("patch_edges", values["patch_edges"], (1, 2))))


def estimator_params(values: dict) -> EstimatorParams:
    """The validated shared parameters; ParameterError naming a refused one."""
    try:
        return EstimatorParams.from_values(values)
    except KeyError as missing:  # a programming error in an adapter, not a user's
        raise ParameterError(str(missing), None, "a value", "is missing") from None
