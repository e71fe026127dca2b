"""Peak of a mu-slip curve: lambda*(v, theta) and mu_peak on [0, slip_max].

The thesis (Appendix C/D) scans omega in steps of 0.01 rad/s and keeps the
largest sample, so its lambda* is quantised (about 1e-4 at 30 m/s). Here the
maximum is found with a continuous optimiser: a coarse scan that brackets the
global maximum (the curves need not be unimodal, e.g. Table 3.1 as printed),
then a golden-section search inside the bracket, all vectorised over v.
"""

from __future__ import annotations

import math
from typing import Callable

from .errors import require_range
from .tables import interpolate

_INV_PHI = (math.sqrt(5.0) - 1.0) / 2.0  # 1/golden ratio (sqrt correctly rounded: numpy's value)


def peak(curve: Callable, v, slip_max: float = 1.0, scan: int = 400, tol: float = 1e-10):
    """Maximise ``curve(slip, v)`` over slip in [0, slip_max] for every v.

    curve    : vectorised mu(slip, v) >= 0 (thesis sign), broadcasting slip against v
    v        : speed(s) [m/s]
    slip_max : the upper slip bound lambda-bar of section 3.4
    Returns (slip_peak, mu_peak) with the shape of v.
    """
    import numpy as np  # arrays over v: here only, so that a table shipped with an FMU needs no numpy

    require_range("slip_max", slip_max, 0.0, 1.0, lo_open=True)
    v = np.asarray(v, dtype=float)
    vv = v.reshape(-1, 1)
    grid = np.linspace(0.0, slip_max, scan + 1)
    values = curve(grid[None, :], vv)
    best = np.argmax(values, axis=1)
    step = slip_max / scan
    lo = np.clip(grid[best] - step, 0.0, slip_max)
    hi = np.clip(grid[best] + step, 0.0, slip_max)
    col = vv[:, 0]
    x1 = hi - _INV_PHI * (hi - lo)
    x2 = lo + _INV_PHI * (hi - lo)
    f1, f2 = curve(x1, col), curve(x2, col)
    while np.max(hi - lo) > tol:
        right = f1 < f2  # the maximum lies in [x1, hi]
        lo = np.where(right, x1, lo)
        hi = np.where(right, hi, x2)
        x1, x2 = np.where(right, x2, hi - _INV_PHI * (hi - lo)), np.where(right, lo + _INV_PHI * (hi - lo), x1)
        f_new = curve(np.where(right, x2, x1), col)
        f1, f2 = np.where(right, f2, f_new), np.where(right, f_new, f1)
    slip = 0.5 * (lo + hi)
    mu = curve(slip, col)
    scanned = values[np.arange(values.shape[0]), best]
    # An end point of the interval can beat the interior bracket (curves without a peak).
    slip = np.where(scanned > mu, grid[best], slip)
    mu = np.maximum(mu, scanned)
    return slip.reshape(v.shape), mu.reshape(v.shape)


class PeakTable:
    """lambda*(v) and mu_peak(v) tabulated once on a speed grid, then interpolated.

    A controller needs lambda* at every sample; the thesis recomputes the whole curve each
    time (Appendix C, C.2.2). The peak moves smoothly with v, so a 0.05 m/s grid and linear
    interpolation reproduce it to better than 1e-5 at a fraction of the cost.
    """

    def __init__(self, curve: Callable, slip_max: float = 1.0, v_min: float = 0.05, v_max: float = 80.0,
                 dv: float = 0.05):
        import numpy as np

        require_range("v_max", v_max, v_min, None, lo_open=True)
        speeds = np.arange(v_min, v_max + dv / 2, dv)
        slips, mus = peak(curve, speeds, slip_max)
        # looked up one speed at a time (a controller's sample): plain floats, no numpy per lookup
        self.speeds, self.slips, self.mus = tuple(speeds.tolist()), tuple(slips.tolist()), tuple(mus.tolist())

    @classmethod
    def from_columns(cls, speeds, slips, mus) -> "PeakTable":
        """A table computed before (an FMU's build ships it): the same lookups, no numpy."""
        table = cls.__new__(cls)
        table.speeds, table.slips, table.mus = tuple(map(float, speeds)), tuple(map(float, slips)), tuple(map(float, mus))
        return table

    def columns(self) -> list[list[float]]:
        return [list(self.speeds), list(self.slips), list(self.mus)]

    def slip(self, v: float) -> float:
        return interpolate(v, self.speeds, self.slips)

    def mu(self, v: float) -> float:
        return interpolate(v, self.speeds, self.mus)
