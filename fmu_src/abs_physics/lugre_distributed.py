"""Distributed LuGre tire: a bristle field delta z(zeta, t) along the contact patch.

The transport PDE of eq. 3.2.4 / 3.4.1 (the patch moves under the bristles at
zeta' = R|omega|, section 3.3):

    d dz/dt + R|omega| d dz/dzeta = v_r - theta sigma0 |v_r| / g(v_r) dz
    mu = F/F_z = int_0^L w(zeta) (sigma0 dz + sigma1 D dz/Dt + sigma2 v_r) dzeta   (eq. 3.4.2)

where D dz/Dt = v_r - a dz is the bristle rate along a characteristic (as the
thesis uses it in eq. 3.4.8) and w the normal-load density (uniform by default,
delta F_n = F_n / L). The patch is cut into N cells and the transport term is
upwinded. The bristles enter undeflected: at the leading edge only
(``edges = 1``), or at both edges as in eq. 3.4.3 (``edges = 2``, the thesis's
choice, whose solution eq. 3.4.6 is mirrored about the patch centre). With two
edges the field is stored for the cells from the leading edge to the centre and
mirrored, so its steady state tends to eq. 3.4.11 (factor 2) as N grows; with
one edge it tends to Appendix C's form (see ``lugre_steady``).

With v_r and omega held over a step the cell equations are linear with constant
coefficients, dz/dt = b - A dz with A = (a + c) I - c S (S the shift to the
upstream cell, c = R|omega|/dzeta). Their exact solution is used:

    dz(h) = dz_ss + exp(-a h) * Poisson(c h) (*) (dz(0) - dz_ss)

``(*)`` is a convolution along the patch with the Poisson weights
exp(-ch)(ch)^k/k!, the probability that the patch carried a bristle k cells
downstream in h. It is stable and positivity preserving for every h, so a
0.1 s co-simulation step gives the same result as many small ones.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import slip
from .errors import ParameterError, require_choice, require_range
from .lugre import LuGreParams, bristle_decay_rate, viscous
from .lugre_steady import LuGreSteadyTire
from .presets import DEFAULT_LUGRE_PRESET, LUGRE_PRESETS, lugre_params
from .tire import Tire

LOAD_DISTRIBUTIONS = {0: "uniform", 1: "parabolic"}
#: the most patch cells: the state, its memory and each step's work grow with N (thesis: 50)
N_CELLS_MAX = 10_000


@dataclass(frozen=True)
class PatchGrid:
    """The discretised contact patch.

    n_cells  : N, cells along the whole patch
    edges    : 1 (leading edge) or 2 (both edges, eq. 3.4.3)
    dzeta    : cell length L/N [m]
    weights  : load weight of each stored cell, summing to 1 (mirrored cells folded in)
    log_fact : log(k!) for k = 0 .. cells-1, for the Poisson weights
    """

    n_cells: int
    edges: int
    dzeta: float
    weights: np.ndarray
    log_fact: np.ndarray

    @property
    def cells(self) -> int:
        """Number of stored cells (N, or ceil(N/2) for a mirrored patch)."""
        return self.weights.size


def patch_grid(n_cells: int, L: float, edges: int = 2, load: int = 0) -> PatchGrid:
    """Build the patch discretisation; raises ParameterError on a bad N, L, edges or load."""
    from scipy.special import gammaln  # here: scipy.special costs ~0.25 s to import, and only this tire needs it

    require_range("n_cells", n_cells, 1, N_CELLS_MAX, why="the state has one value per cell")
    if int(n_cells) != n_cells:
        raise ParameterError("n_cells", n_cells, f"whole numbers in [1, {N_CELLS_MAX}]")
    n = int(n_cells)
    require_range("L", L, 0.0, None, lo_open=True)
    require_choice("patch_edges", edges, (1, 2))
    require_choice("load_distribution", load, tuple(LOAD_DISTRIBUTIONS))
    faces = np.linspace(0.0, 1.0, n + 1)
    if load == 0:
        cell_load = np.full(n, 1.0 / n)
    else:  # w(s) = 6 s (1 - s) on s = zeta/L in [0, 1], integrated exactly over each cell
        primitive = 3.0 * faces**2 - 2.0 * faces**3
        cell_load = np.diff(primitive)
    if edges == 1:
        weights = cell_load
    else:
        stored = (n + 1) // 2
        chain = np.minimum(np.arange(n), n - 1 - np.arange(n))
        weights = np.bincount(chain, weights=cell_load, minlength=stored)
    return PatchGrid(n, int(edges), L / n, weights, gammaln(np.arange(weights.size) + 1.0))


def _rates(v_r, rim_speed, theta, p: LuGreParams, grid: PatchGrid):
    a = float(bristle_decay_rate(v_r, theta, p))
    c = abs(rim_speed) / grid.dzeta
    return a, c


def steady_field(v_r, rim_speed, theta, p: LuGreParams, grid: PatchGrid):
    """Steady cell deflections of the upwinded PDE, in closed form.

    dz_j = (v_r / a) (1 - r^(j+1)),  r = c / (a + c), from the recursion
    (a + c) dz_j = v_r + c dz_(j-1), dz_(-1) = 0. Zero when v_r = 0.
    """
    a, c = _rates(v_r, rim_speed, theta, p, grid)
    if a == 0.0:
        return np.zeros(grid.cells)
    r = c / (a + c)
    j = np.arange(1, grid.cells + 1)
    return (v_r / a) * -np.expm1(j * np.log(r)) if r > 0.0 else np.full(grid.cells, v_r / a)


def field_rate(field, v_r, rim_speed, theta, p: LuGreParams, grid: PatchGrid):
    """d(dz)/dt of every stored cell (the semi-discrete PDE), for ODE solvers."""
    a, c = _rates(v_r, rim_speed, theta, p, grid)
    upstream = np.concatenate(([0.0], field[:-1]))
    return v_r - a * field - c * (field - upstream)


def field_step(field, v_r, rim_speed, h, theta, p: LuGreParams, grid: PatchGrid):
    """Field after a step h with v_r and omega held: the exact solution (module docstring)."""
    a, c = _rates(v_r, rim_speed, theta, p, grid)
    if a == 0.0 and c == 0.0:  # wheel and road at rest relative to each other: nothing moves
        return np.array(field, dtype=float)
    target = steady_field(v_r, rim_speed, theta, p, grid)
    mean = c * h
    k = np.arange(grid.cells)
    if mean == 0.0:
        carried = np.asarray(field, dtype=float) - target
    else:
        poisson = np.exp(k * np.log(mean) - mean - grid.log_fact)
        carried = np.convolve(poisson, np.asarray(field, dtype=float) - target)[: grid.cells]
    return target + np.exp(-a * h) * carried


def mean_deflection(field, grid: PatchGrid) -> float:
    """Load-weighted mean bristle deflection over the patch [m]."""
    return float(np.dot(grid.weights, field))


def mu(field, v_r, theta, p: LuGreParams, grid: PatchGrid) -> float:
    """Normalised force F/F_z = sum_j w_j (sigma0 dz_j + sigma1 (v_r - a dz_j)) + sigma2 v_r."""
    return mu_of_mean(mean_deflection(field, grid), v_r, theta, p)


def mu_of_mean(zbar: float, v_r, theta, p: LuGreParams) -> float:
    """``mu`` from the field's load-weighted mean deflection zbar: the sum is linear in dz_j, so
    F/F_z = (sigma0 - sigma1 a) zbar + sigma1 v_r + sigma2 v_r."""
    a = float(bristle_decay_rate(v_r, theta, p))
    return (p.sigma0 - p.sigma1 * a) * zbar + p.sigma1 * v_r + viscous(v_r, theta, p)


@dataclass(frozen=True)
class LuGreDistributedTire(Tire):
    """The distributed LuGre tire: the bristle field on the patch cells, advanced exactly over each step."""

    MODEL = "LuGreDistributedTire"
    CURVE_NAME = "lugre-distributed"
    CURVE_TITLE = "LuGre distributed, steady field"
    PRESET_TABLE = LUGRE_PRESETS
    PRESETS = {name: p.values for name, p in LUGRE_PRESETS.items()}
    DEFAULT_PRESET = DEFAULT_LUGRE_PRESET
    DEFAULTS = {"n_cells": 50, "load_distribution": 0, "start_in_steady_state": True}

    lugre: LuGreParams
    grid: PatchGrid
    start_steady: bool

    @property
    def n(self) -> int:
        """One state per stored cell."""
        return self.grid.cells

    @classmethod
    def from_values(cls, values, *, check: bool = True):
        """check=False takes the LuGre parameters as given (a preset printed with an erratum, for its curve)."""
        R, v_eps = cls.geometry(values)
        lugre = lugre_params(values)
        lugre = lugre.validated() if check else lugre
        grid = patch_grid(values["n_cells"], lugre.L, values["patch_edges"], values["load_distribution"])
        return cls(R, v_eps, lugre, grid, bool(values["start_in_steady_state"]))

    def initial(self, u):
        """The steady field for the start inputs (a wheel rolling to round-off: undeflected), or 0."""
        if not self.start_steady:
            return np.zeros(self.grid.cells)
        v_r = slip.start_relative_velocity(u["v"], u["omega"], self.R)
        return steady_field(v_r, self.rim_speed(u), u["theta"], self.lugre, self.grid)

    def mu(self, x, u):
        return mu(x, self.v_r(u), u["theta"], self.lugre, self.grid)

    def mean_z(self, x):
        return mean_deflection(x, self.grid)

    def outputs(self, t, x, u, d=None):
        zbar = mean_deflection(x, self.grid)  # once: mu and z both read it
        return self.outputs_from(u, mu_of_mean(zbar, self.v_r(u), u["theta"], self.lugre), zbar)

    def partials(self, t, x, u, d=None, outputs=None):
        """The outputs' slopes in the inputs with the field held: mu reads it only through its mean
        (``mu`` above), so they are the lumped tire's at z = the mean (``Tire.bristle_partials``)."""
        return self.bristle_partials(x, u, outputs)

    def derivatives(self, t, x, u, d=None):
        return field_rate(x, self.v_r(u), self.rim_speed(u), u["theta"], self.lugre, self.grid)

    def step(self, t, h, x, u, d=None):
        return field_step(x, self.v_r(u), self.rim_speed(u), h, u["theta"], self.lugre, self.grid)

    def steady_braking_mu(self, slip_, v, theta, Fz):
        """mu of the steady field on this tire's own grid (cells, edges, load distribution)."""
        def braking(slip_value, v_value):
            v_r, rim_speed = slip.braking_kinematics(slip_value, v_value)
            field = steady_field(v_r, rim_speed, theta, self.lugre, self.grid)
            return -mu(field, v_r, theta, self.lugre, self.grid)

        return np.vectorize(braking, otypes=[float])(slip_, v)

    def reference_curve(self):
        """The steady state of eq. 3.4.11 with this tire's parameters and patch edges: the field's limit
        for N -> infinity, whose peak the thesis takes as lambda*."""
        return LuGreSteadyTire(self.R, self.v_eps, self.lugre, edges=self.grid.edges)
