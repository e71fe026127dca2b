"""The physical range of every Real parameter, by name: what no model here is meant for lies outside.

Closed, finite ranges (issue 11): NaN, infinities and absurd magnitudes (a mass of 1e300 kg, a sample time
of 1e-300 s) never reach the equations, where they overflow, hang a loop or go NaN without a word. The lower
bounds are the models' own (a mass > 0); the upper ones are generous physical bounds (masses up to 1e5 kg,
speeds up to 100 m/s, torques up to 1e6 N m). A name means the same quantity in every model that has it.

``Model.from_values`` checks them for every model before its own checks (relations between parameters,
such as mu_c <= mu_s, stay there), so the reference engine refuses what the FMUs refuse; the FMU adapters'
variable tables take their parameters' ranges from here (abs_fmu.slave.Var), check them when a parameter is
set and write them into modelDescription.xml as min/max.
"""

from __future__ import annotations

from dataclasses import dataclass

from .errors import interval, require_range

#: the sample times a controller accepts [s]: 1 us to 1 s. The bound below keeps the number of samples
#: per communication step finite and small (Ts = 1e-300 would never end a step); no ABS samples slower
#: than 1 s
TS_MIN, TS_MAX = 1e-6, 1.0
#: the largest initial speed [m/s] (360 km/h: no road vehicle is faster; 1e300 would overflow)
V0_MAX = 100.0


@dataclass(frozen=True)
class Bound:
    lo: float
    hi: float
    lo_open: bool = False
    hi_open: bool = False

    def check(self, name: str, value) -> float:
        return require_range(name, value, self.lo, self.hi, lo_open=self.lo_open, hi_open=self.hi_open)

    def __str__(self) -> str:
        return interval(self.lo, self.hi, self.lo_open, self.hi_open)


PARAMETERS: dict[str, Bound] = {
    # the quarter car (and a controller's model of it)
    "m": Bound(1.0, 1e5),  # kg
    "M": Bound(1.0, 1e5),  # kg
    "J": Bound(1e-3, 1e3),  # kg.m2
    "R": Bound(0.05, 5.0),  # m
    "g": Bound(0.1, 100.0),  # m/s2
    "G": Bound(0.1, 100.0),  # m/s2
    "Ca": Bound(0.0, 100.0),  # kg/m
    "f0": Bound(0.0, 1.0),  # 1
    "fs": Bound(0.0, 1.0),  # 1
    "K_mph": Bound(0.0, 10.0),  # 1
    "m_eq": Bound(0.0, 1e5),  # kg
    "load_share": Bound(0.0, 1.0, lo_open=True),  # 1
    "v0": Bound(0.0, V0_MAX),  # m/s
    "slip0": Bound(0.0, 1.0),  # 1
    # the four-wheel car
    "Iz": Bound(1.0, 1e6),  # kg.m2
    "lf": Bound(0.1, 10.0),  # m
    "lr": Bound(0.1, 10.0),  # m
    "h_cg": Bound(0.0, 5.0),  # m
    "track_f": Bound(0.3, 5.0),  # m
    "track_r": Bound(0.3, 5.0),  # m
    "roll_share_f": Bound(0.0, 1.0),  # 1
    "J_f": Bound(1e-3, 1e3),  # kg.m2
    "J_r": Bound(1e-3, 1e3),  # kg.m2
    "load_transfer_lag": Bound(0.0, 10.0),  # s
    "steering_ratio": Bound(1.0, 100.0),  # 1
    "ackermann": Bound(0.0, 1.0),  # 1
    "vy0": Bound(-V0_MAX, V0_MAX),  # m/s
    "yaw_rate0": Bound(-10.0, 10.0),  # rad/s
    "X0": Bound(-1e6, 1e6),  # m
    "Y0": Bound(-1e6, 1e6),  # m
    "psi0": Bound(-10.0, 10.0),  # rad
    # tires
    "v_eps": Bound(0.0, 10.0, lo_open=True),  # m/s
    "sigma0": Bound(0.0, 1e6, lo_open=True),  # 1/m
    "sigma1": Bound(0.0, 1e3),  # s/m
    "sigma2": Bound(0.0, 10.0),  # s/m
    "sigma0_y": Bound(0.0, 1e6, lo_open=True),  # 1/m (LuGre2DTire's lateral coefficients, as the longitudinal)
    "sigma1_y": Bound(0.0, 1e3),  # s/m
    "sigma2_y": Bound(0.0, 10.0),  # s/m
    "mu_c": Bound(0.0, 10.0, lo_open=True),  # 1
    "mu_s": Bound(0.0, 10.0, lo_open=True),  # 1
    "v_s": Bound(0.0, 1e3, lo_open=True),  # m/s
    "L": Bound(0.0, 10.0, lo_open=True),  # m
    "stribeck_exponent": Bound(0.0, 2.0, lo_open=True),  # 1
    "C": Bound(0.0, 2.0, lo_open=True),  # 1
    "a1": Bound(-1e5, 1e5),  # 1
    "a2": Bound(-1e5, 1e5),  # 1
    "a3": Bound(-1e5, 1e5),  # 1
    "a4": Bound(-1e5, 1e5),  # 1
    "a5": Bound(-1e5, 1e5),  # 1
    "a6": Bound(-1e5, 1e5),  # 1
    "a7": Bound(-1e5, 1e5),  # 1
    "a8": Bound(-1e5, 1e5),  # 1
    **{f"{row}_a{i}": Bound(-1e5, 1e5) for row in ("fy", "mz") for i in range(1, 14)},  # 1 (Tables B.5-B.6)
    "fy_C": Bound(0.0, 2.0, lo_open=True),  # 1: C > 2 makes the side force cross zero
    "mz_C": Bound(0.0, 3.0, lo_open=True),  # 1: the aligning torque does cross zero (C = 2.4)
    "camber": Bound(-0.35, 0.35),  # rad: +-20 degrees
    # the Szostak (Appendix A) tire: Table A.4's quantities; A*, B*, K1 in the appendix's lb units (its camber is
    # "camber" above)
    "Tw": Bound(0.0, 1.0, lo_open=True),  # m
    "Tp": Bound(0.0, 1e6),  # Pa
    "Fzt": Bound(0.0, 1e5, lo_open=True),  # N
    "A0": Bound(0.0, 1e5),  # lb/rad
    "A1": Bound(-1e3, 1e3),  # 1/rad
    "A2": Bound(-1e5, 1e5),  # lb (nonzero: szostak.check_params)
    "A3": Bound(-1e2, 1e2),  # 1/rad
    "A4": Bound(-1e5, 1e5),  # lb (nonzero: szostak.check_params)
    "K_a": Bound(0.0, 0.5),  # 1
    "K1": Bound(-1e-2, 1e-2),  # ft/lb
    "B1": Bound(-1e-2, 1e-2),  # 1/lb
    "B3": Bound(0.0, 10.0),  # 1
    "B4": Bound(-1e-5, 1e-5),  # 1/lb2
    "CS_FZ": Bound(0.0, 1e3, lo_open=True),  # 1
    "mu_nom": Bound(0.0, 2.0, lo_open=True),  # 1
    "C1": Bound(0.0, 100.0, lo_open=True),  # 1
    "C2": Bound(0.0, 100.0),  # 1
    "C3": Bound(0.0, 100.0),  # 1
    "C4": Bound(0.0, 100.0),  # 1
    "G1": Bound(0.0, 100.0, lo_open=True),  # 1
    "G2": Bound(0.0, 100.0),  # 1
    # controllers
    "Ts": Bound(TS_MIN, TS_MAX),  # s
    "Kp": Bound(0.0, 1e8),  # N.m
    "Ki": Bound(0.0, 1e10),  # N.m/s
    "slip_max": Bound(0.0, 1.0, lo_open=True),  # 1
    "Tb_max": Bound(0.0, 1e6, lo_open=True),  # N.m
    "theta_hat": Bound(0.0, 1e3, lo_open=True),  # 1
    "Ka": Bound(0.0, 1e8),  # 1
    "rho1": Bound(0.0, 1e6),  # 1
    "rho2": Bound(0.0, 1e6),  # 1
    "delta": Bound(0.0, 100.0, lo_open=True),  # 1
    "phi1": Bound(0.0, 1e6, lo_open=True),  # 1
    "phi2": Bound(0.0, 1e6, lo_open=True),  # 1
    "Pb_max": Bound(0.0, 1e8, lo_open=True),  # 1
    "Kb": Bound(0.0, 1e6, lo_open=True),  # N.m
    "sigma_omega": Bound(0.0, 1e4),  # N.m.s
    "a_minus": Bound(0.0, 1e3, lo_open=True),  # m/s2
    "a_plus": Bound(0.0, 1e3, lo_open=True),  # m/s2
    "A_plus": Bound(0.0, 1e3, lo_open=True),  # m/s2
    "slip_1": Bound(0.0, 1.0, lo_open=True, hi_open=True),  # 1
    "a_ref": Bound(0.0, 1e3, lo_open=True),  # m/s2
    "tau_f": Bound(0.0, 10.0),  # s
    "v_off": Bound(0.0, 100.0),  # m/s
    "slip_d": Bound(0.0, 1.0, lo_open=True, hi_open=True),  # 1
    "k": Bound(0.0, 1e8, lo_open=True),  # N.m/s
    "T_B": Bound(0.0, 10.0, lo_open=True),  # s
    "P_max": Bound(0.0, 1e6, lo_open=True),  # N.m
    "Kf": Bound(0.0, 1e4, lo_open=True),  # 1
    # the friction estimators (their wheel, rolling and actuator parameters are the quantities above)
    "theta_initial": Bound(0.0, 1e3, lo_open=True),  # 1
    "theta_min": Bound(0.0, 1e3, lo_open=True),  # 1
    "theta_max": Bound(0.0, 1e3, lo_open=True),  # 1
    "forgetting_time": Bound(0.0, 1e3, lo_open=True),  # s
    "Fn": Bound(1.0, 1e6),  # N
    "load_transfer": Bound(-1e5, 1e5),  # kg
    "excitation_torque": Bound(0.0, 1e6),  # N.m
    "excitation_speed": Bound(0.0, 100.0),  # m/s
    "excitation_slip": Bound(0.0, 1.0),  # 1
    "excitation_sensitivity": Bound(0.0, 1.0),  # 1
    "lock_slip": Bound(0.0, 1.0, lo_open=True),  # 1
    # the actuator
    "tau": Bound(0.0, 10.0),  # s
    "rate_apply": Bound(0.0, 1e8),  # N.m/s
    "rate_release": Bound(0.0, 1e8),  # N.m/s
    "K_p": Bound(0.0, 1e4, lo_open=True),  # N.m/bar
    "fast_build": Bound(0.0, 1e6),  # bar/s
    "slow_build": Bound(0.0, 1e6, lo_open=True),  # bar/s
    "slow_dump": Bound(0.0, 1e6, lo_open=True),  # bar/s
    "fast_dump": Bound(0.0, 1e6),  # bar/s
    "demand_share": Bound(0.0, 10.0),  # 1
    # the brake coordinator
    "ymb_initial": Bound(0.0, 1e6),  # N.m
    "ymb_rate": Bound(0.0, 1e8),  # N.m/s
    "ymb_hold": Bound(0.0, 1e4),  # s
    "ymb_threshold": Bound(0.0, 1e6),  # N.m
    # the driver
    "t_start": Bound(0.0, 1e4),  # s
    "level": Bound(0.0, 1e6),  # N.m
    "initial": Bound(0.0, 1e6),  # N.m
    "rise_time": Bound(0.0, 1e4),  # s
    "rate": Bound(0.0, 1e8, lo_open=True),  # N.m/s
    # the steering driver (its brake demand is the driver's above)
    "sw_angle": Bound(-20.0, 20.0),  # rad (about +-3 steering wheel turns)
    "sw_t_start": Bound(0.0, 1e4),  # s
    "sw_rise_time": Bound(0.0, 1e4),  # s
    "sw_frequency": Bound(0.0, 100.0, lo_open=True),  # Hz
    "sw_periods": Bound(0.0, 1e6),  # 1
    "path_X0": Bound(-1e7, 1e7),  # m
    "path_Y0": Bound(-1e7, 1e7),  # m
    "path_psi0": Bound(-1e4, 1e4),  # rad
    "path_radius": Bound(-1e6, 1e6),  # m (|R| >= 1 m checked by the model)
    "dlc_offset": Bound(-20.0, 20.0),  # m
    "preview_time": Bound(0.0, 10.0),  # s
    "preview_min": Bound(0.0, 1e3, lo_open=True),  # m
    "preview_gain": Bound(0.0, 100.0),  # 1
    "tau_nm": Bound(0.0, 10.0, lo_open=True),  # s
    "steering_ratio": Bound(0.0, 100.0, lo_open=True),  # 1
    "wheelbase": Bound(0.0, 20.0, lo_open=True),  # m
    "delta_sw_max": Bound(0.0, 20.0, lo_open=True),  # rad
    "X_brake": Bound(-1e7, 1e7),  # m
    # the road
    "theta_constant": Bound(0.0, 1e3, lo_open=True),  # 1
    "theta_left": Bound(0.0, 1e3, lo_open=True),  # 1
    "theta_right": Bound(0.0, 1e3, lo_open=True),  # 1
    "theta_even": Bound(0.0, 1e3, lo_open=True),  # 1
    "theta_odd": Bound(0.0, 1e3, lo_open=True),  # 1
    "y_split": Bound(-1e7, 1e7),  # m, the range of the road's position inputs
    "origin_x": Bound(-1e7, 1e7),  # m
    "origin_y": Bound(-1e7, 1e7),  # m
    "cell_x": Bound(1e-2, 1e7),  # m: a cell shorter than 1 cm is finer than any tire's contact patch
    "cell_y": Bound(1e-2, 1e7),  # m
}


def check_parameters(values) -> None:
    """ParameterError for the first value in ``values`` ({name: value}) outside its name's range."""
    for name, value in values.items():
        bound = PARAMETERS.get(name)
        if bound is not None:
            bound.check(name, value)
