"""Steady state of the distributed LuGre tire: the static mu(slip, v, theta) map.

Eq. 3.4.11 (Appendix D's code, Table 4.3) in signed form, valid for braking and
traction, with the road factor theta entering as g -> g/theta (eq. 3.4.1):

    mu = sgn(v_r) g~ (1 - gamma phi(x)) + sigma2 v_r
    g~ = g(v_r) / theta,   gamma = 1 - sigma1 |v_r| / g~,   eta = v_r / (R |omega|)
    x  = sigma0 (L / e) |eta| / g~,   phi(x) = (1 - exp(-x)) / x

``e`` is the number of patch edges at which the bristles are held undeflected:

* e = 2 is the thesis's boundary-value problem (eq. 3.4.3, delta z(0) =
  delta z(L) = 0), solved in eq. 3.4.6 by a profile mirrored about the patch
  centre. It gives eq. 3.4.11's factor 2 (exp(-sigma0 L|eta|/(2g)), 2 gamma)
  and reproduces Table 4.3.
* e = 1 holds the bristles at the leading edge only, the usual transport
  solution of the distributed LuGre model (Canudas-de-Wit et al.). It is the
  curve Appendix C's PI code evaluates (erratum 1), so it is what the thesis's
  PI results were computed with.

1 - gamma phi(x) is eq. 3.4.11's bracket 1 + 2 gamma g/(sigma0 L|eta|)
(exp(-sigma0 L |eta|/(2g)) - 1) rewritten without the 0/0 at eta = 0 and the
inf/inf of a locked wheel (|eta| -> inf, phi -> 0, mu -> sgn(v_r) g~ + sigma2 v_r).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from .errors import ParameterError, require_choice, require_range
from .lugre import LuGreParams, sign, stribeck, stribeck_array, viscous
from .presets import DEFAULT_LUGRE_PRESET, LUGRE_PRESETS, lugre_params
from .slip import braking_kinematics
from .tire import Tire


def phi(x: float) -> float:
    """(1 - exp(-x)) / x with phi(0) = 1 and phi(inf) = 0."""
    if x < 1e-12:
        return 1.0 - 0.5 * x
    if math.isinf(x):
        return 0.0
    return -math.expm1(-x) / x


def steady_mu(v_r: float, rim_speed: float, theta: float, p: LuGreParams, edges: int = 2) -> float:
    """Signed steady normalised force mu = F/F_z (eq. 3.4.11), ISO sign (braking < 0).

    v_r       : relative velocity R omega - v [m/s]
    rim_speed : R |omega| [m/s], the speed at which the patch travels (zeta' = R|omega|)
    theta     : road factor (eq. 3.4.1)
    edges     : 2 for eq. 3.4.11 (thesis, Appendix D), 1 for Appendix C's form
    """
    rim_speed = abs(rim_speed)
    g_t = stribeck(v_r, p) / theta
    gamma = 1.0 - p.sigma1 * abs(v_r) / g_t
    # a locked wheel (rim speed 0) slides: |eta| = inf, phi = 0
    eta = 0.0 if v_r == 0.0 else abs(v_r) / rim_speed if rim_speed != 0.0 else math.inf
    x = p.sigma0 * (p.L / edges) * eta / g_t
    return sign(v_r) * g_t * (1.0 - gamma * phi(x)) + viscous(v_r, theta, p)


def planar_steady_mu(v_r, rim_speed: float, theta: float, p: LuGreParams, edges: int = 2) -> tuple[float, float]:
    """Steady (mu_x, mu_y) at the slip velocity vector v_r = (R omega - v, -vy) (combined slip, issue 13).

    With isotropic coefficients the decay a = theta sigma0 |v_r| / g(|v_r|) is common to both components
    of the bristle field (``lugre_distributed``), so each steady component is the 1D profile with source
    v_ri: dz_i(zeta) = (v_ri / a)(1 - exp(-a zeta / (R|omega|))), the field is parallel to v_r, and so are
    the sigma1 (v_r - a dz) and sigma2 v_r terms. The force is eq. 3.4.11 at the slip speed |v_r| (with
    eta = |v_r| / (R|omega|)) along v_r / |v_r|:

        mu = steady_mu(|v_r|, R|omega|) v_r / |v_r|

    At v_ry = 0 it is ``steady_mu(v_rx)`` itself (odd in v_r), and (0, 0) at v_r = 0.
    """
    if v_r[1] == 0.0:
        return steady_mu(v_r[0], rim_speed, theta, p, edges), 0.0
    speed = math.hypot(v_r[0], v_r[1])
    along = steady_mu(speed, rim_speed, theta, p, edges) / speed
    return along * v_r[0], along * v_r[1]


def phi_array(x):
    """``phi`` on an array."""
    import numpy as np  # only the curves need arrays; the FMU's single values do not import numpy

    x = np.asarray(x, dtype=float)
    small = x < 1e-12
    with np.errstate(invalid="ignore", divide="ignore"):
        value = np.where(np.isinf(x), 0.0, -np.expm1(-x) / np.where(small, 1.0, x))
    return np.where(small, 1.0 - 0.5 * x, value)


def steady_mu_array(v_r, rim_speed, theta, p: LuGreParams, edges: int = 2):
    """``steady_mu`` on arrays of v_r and rim speed (broadcast): the steady curve on a grid."""
    import numpy as np

    v_r = np.asarray(v_r, dtype=float)
    rim_speed = np.abs(np.asarray(rim_speed, dtype=float))
    g_t = stribeck_array(v_r, p) / theta
    gamma = 1.0 - p.sigma1 * np.abs(v_r) / g_t
    with np.errstate(divide="ignore", invalid="ignore"):
        eta = np.where(v_r == 0.0, 0.0, np.abs(v_r) / rim_speed)
    x = p.sigma0 * (p.L / edges) * eta / g_t
    return np.sign(v_r) * g_t * (1.0 - gamma * phi_array(x)) + viscous(v_r, theta, p)


def braking_mu(slip, v, theta, p: LuGreParams, edges: int = 2):
    """Adhesion coefficient mu(lambda) >= 0 of a braking wheel (Fig. 4.10, Table 4.3).

    slip : braking slip lambda = (v - R omega) / v in [0, 1] (0 rolling, 1 locked)
    v    : vehicle speed [m/s] (> 0)
    This is the thesis's sign convention (Appendix C/D compute mu > 0 when braking). Numbers or arrays
    (broadcast): the curves, whose peak is a controller's lambda*.
    """
    import numpy as np

    v_r, rim_speed = braking_kinematics(np.asarray(slip, dtype=float), np.asarray(v, dtype=float))
    return -steady_mu_array(v_r, rim_speed, theta, p, edges)


#: resources/ file of an FMU whose build computed its controllers' lambda* tables (``register_peak_tables``)
PEAK_TABLES_FILE = "peak-tables.json"
#: tables shipped with the FMUs loaded in this process: peak_table_key(...) -> [speeds, slips, mus]
_SHIPPED: dict[str, list] = {}


def peak_table_key(p: LuGreParams, edges: int, theta: float, slip_max: float = 1.0) -> str:
    """What a lambda* table depends on, as text (float reprs round-trip exactly)."""
    return repr((p, int(edges), float(theta), float(slip_max)))


def register_peak_tables(path) -> None:
    """Make the lambda* tables an FMU's build computed (its PEAK_TABLES_FILE) known to ``peak_table``.

    Computing a table takes numpy (the golden-section search runs over all speeds at once, ~0.4 s);
    an FMU ships the tables of its presets so that it needs only the standard library (issue 12)."""
    try:
        _SHIPPED.update(json.loads(Path(path).read_text()))
    except FileNotFoundError:
        pass


@lru_cache(maxsize=256)  # a controller given an estimate visits some 30 theta nodes (theta_peaks)
def peak_table(p: LuGreParams, edges: int, theta: float, slip_max: float = 1.0):
    """lambda*(v), mu_peak(v) of the braking curve, tabulated (``peak.PeakTable``) and shared: the shipped
    table where there is one, else computed (with numpy)."""
    from .peak import PeakTable

    key = peak_table_key(p, edges, theta, slip_max)
    if key in _SHIPPED:
        table = PeakTable.from_columns(*_SHIPPED[key])
    else:
        try:
            import numpy  # noqa: F401
        except ImportError:
            raise ParameterError(
                "theta_hat", theta, "the values of a preset (this FMU carries lambda* tables for those)",
                "computing lambda* for other values of theta_hat, patch_edges or the controller's LuGre "
                "parameters needs numpy, which this Python lacks: install numpy for it") from None
        table = PeakTable(lambda s, v: braking_mu(s, v, theta, p, edges), slip_max)
    table.key = key
    return table


def believed_peak_table(p: LuGreParams, values: dict):
    """lambda*(v) of a model-based controller: its own steady LuGre curve ``p`` on the road it
    believes in (``theta_hat`` > 0), with ``patch_edges`` 1 or 2 (the PI and sliding-mode references)."""
    theta_hat = require_range("theta_hat", values["theta_hat"], 0.0, None, lo_open=True)
    edges = int(require_choice("patch_edges", values["patch_edges"], (1, 2)))
    return peak_table(p, edges, theta_hat)


@dataclass(frozen=True)
class LuGreSteadyTire(Tire):
    """The steady-state LuGre tire: mu(v_r, R|omega|, theta) of eq. 3.4.11, no internal state."""

    MODEL = "LuGreSteadyTire"
    CURVE_NAME = "lugre-steady"
    CURVE_TITLE = "LuGre steady state (eq. 3.4.11)"
    PRESET_TABLE = LUGRE_PRESETS
    PRESETS = {name: p.values for name, p in LUGRE_PRESETS.items()}
    DEFAULT_PRESET = DEFAULT_LUGRE_PRESET

    lugre: LuGreParams
    edges: int = 2

    @classmethod
    def from_values(cls, values, *, check: bool = True):
        """check=False takes the LuGre parameters as given (a preset printed with an erratum, for its curve)."""
        R, v_eps = cls.geometry(values)
        lugre = lugre_params(values)
        return cls(R, v_eps, lugre.validated() if check else lugre,
                   require_choice("patch_edges", values["patch_edges"], (1, 2)))

    def planar_mu(self, x, u) -> tuple[float, float]:
        return planar_steady_mu((self.v_r(u), -u.get("vy", 0.0)), self.rim_speed(u), u["theta"], self.lugre,
                                self.edges)

    def mu(self, x, u):
        return self.planar_mu(x, u)[0]

    def outputs(self, t, x, u, d=None):
        mu_x, mu_y = self.planar_mu(x, u)
        return self.outputs_from(u, mu_x, 0.0, mu_y=mu_y)  # M_z = 0: see the README

    def steady_braking_mu(self, slip_, v, theta, Fz):
        return braking_mu(slip_, v, theta, self.lugre, self.edges)
