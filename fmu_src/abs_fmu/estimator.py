"""The friction-estimator role: sampled estimators of the road factor theta (DESIGN section 8, issue 15).

Ports: inputs omega (wheel speed), v (the reference speed estimate), Tb (the brake torque command) and,
optional, ax (the body's measured deceleration, for the load transfer); outputs theta_hat and confidence.
Only what a car measures: never the tire's force or the road's theta (tests/test_friction_estimators.py
inspects every estimator's inputs).

The physics is ``PHYSICS``, an ``abs_physics.friction_estimator.FrictionEstimator``: sampled at t0 + n Ts
with its outputs held, as the controllers are, so it runs on the controllers' adapter. A sample at t_n
updates theta from the interval [t_n-1, t_n], whose torque is the command held since t_n-1: the outputs
depend directly on omega, v and ax, not on Tb, so a controller that reads theta_hat and commands the torque
the estimator reads closes no algebraic loop.
"""

from __future__ import annotations

import dataclasses

from pythonfmu import DefaultExperiment

from .controller import SampledController
from .slave import Var
from .tire import LUGRE_MODEL_PARAMETERS, PATCH_EDGES

#: what theta_hat and confidence depend on directly (module docstring: not the torque)
DEPENDS = ("omega", "v", "ax")

ESTIMATOR_PORTS = (
    Var("omega", "input", lo=-1e4, hi=1e4, start=(1.0 - 0.1) * 20.0 / 0.326, unit="rad/s",
        description="wheel angular speed (the wheel-speed sensor)"),
    Var("v", "input", lo=-100.0, hi=100.0, start=20.0, unit="m/s",
        description="vehicle speed (the reference speed estimate)"),
    Var("Tb", "input", lo=0.0, hi=1e6, start=0.0, unit="N.m",
        description="brake torque command (the controller's; the estimator models the actuator)"),
    Var("ax", "input", lo=-1000.0, hi=1000.0, start=0.0, unit="m/s2", optional=True,
        description="measured longitudinal acceleration (load transfer); unconnected: 0, the static load"),
    Var("theta_hat", "output", unit="1", depends=DEPENDS,
        description="the estimated road factor theta (eq. 3.4.1: 1 dry asphalt, larger slipperier)"),
    Var("confidence", "output", unit="1", depends=DEPENDS,
        description="how well recent braking determines theta: the forgetting-weighted mean of the squared "
                    "relative sensitivity of the force to theta (0: nothing seen, 1: all braking near the peak)"),
)

ESTIMATOR_PARAMETERS = (
    Var("theta_initial", "parameter", start=1.0, unit="1", description="the belief before any braking"),
    Var("theta_min", "parameter", start=0.5, unit="1", description="the smallest theta the estimate may take"),
    Var("theta_max", "parameter", start=20.0, unit="1", description="the largest theta the estimate may take"),
    Var("forgetting_time", "parameter", start=0.03, unit="s",
        description="how long the estimate remembers what it saw (exponential forgetting)"),
    Var("Ts", "parameter", start=0.001, unit="s",
        description="the estimator's sample time: each sample learns from the interval before it"),
    Var("J", "parameter", start=1.7, unit="kg.m2", description="wheel inertia (the wheel equation, eq. 4.1)"),
    Var("R", "parameter", start=0.326, unit="m", description="wheel radius"),
    Var("Fn", "parameter", start=415.0 * 9.81, unit="N", description="the wheel's static normal load"),
    Var("load_transfer", "parameter", start=0.0, unit="kg",
        description="F_z = Fn - load_transfer ax: eq. 4.8's load-transfer mass, > 0 on a front wheel, < 0 rear"),
    Var("f0", "parameter", start=0.01, unit="1", description="rolling resistance f0 (eq. 4.5)"),
    Var("fs", "parameter", start=0.005, unit="1", description="rolling resistance fs (eq. 4.5)"),
    Var("K_mph", "parameter", start=2.237, unit="1", description="m/s to mph in eq. 4.5"),
    Var("excitation_torque", "parameter", start=20.0, unit="N.m",
        description="brake torque below which nothing is learnt (ice takes some 130 N m at a 4 kN wheel)"),
    Var("excitation_speed", "parameter", start=2.0, unit="m/s", description="speed below which nothing is learnt"),
    Var("excitation_slip", "parameter", start=0.005, unit="1",
        description="slip below which nothing is learnt (every road has the same slope at 0 slip)"),
    Var("excitation_sensitivity", "parameter", start=0.1, unit="1",
        description="squared relative sensitivity of the force to theta below which nothing is learnt "
                    "(0.1: above 3 % slip on a dry road, from 0.5 % on ice)"),
    Var("lock_slip", "parameter", start=0.95, unit="1", description="slip above which nothing is learnt (locked)"),
    Var("tau", "parameter", start=0.0, unit="s", description="the actuator's lag, as the estimator models it"),
    Var("rate_apply", "parameter", start=0.0, unit="N.m/s",
        description="the actuator's apply rate limit, as modelled (0: none)"),
    Var("rate_release", "parameter", start=0.0, unit="N.m/s",
        description="the actuator's release rate limit, as modelled (0: none)"),
    *(dataclasses.replace(v, description=f"{v.description} (the estimator's tire model)")
      for v in LUGRE_MODEL_PARAMETERS),
    dataclasses.replace(PATCH_EDGES, description="the estimator's LuGre curve: 2 = eq. 3.4.11 (Table 4.3), "
                                                 "1 = Appendix C's"),
)


class EstimatorSlave(SampledController):
    """Base of the estimators' adapters: the controllers' sampling around ``PHYSICS``."""

    default_experiment = DefaultExperiment(start_time=0.0, stop_time=0.1, step_size=1e-3)
    # a braked wheel at 20 m/s whose slip stays near 10 %: the estimate settles near the dry road's 1
    EXAMPLE_INPUTS = {"v": 20.0, "omega": 0.9 * 20.0 / 0.326, "Tb": 1000.0}
    VARIABLES = (*ESTIMATOR_PORTS, *ESTIMATOR_PARAMETERS)
