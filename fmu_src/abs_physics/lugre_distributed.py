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

import math
from dataclasses import dataclass

import numpy as np

from . import slip
from .errors import ParameterError, require_choice, require_range
from .lugre import LuGreParams, bristle_decay_rate, mu_of_mean, viscous
from .lugre_2d import LateralParams, mu_slopes, planar_partials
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
    return _steady(v_r, a, _steady_profile(a, c, grid), grid)


def _steady_profile(a, c, grid: PatchGrid):
    """1 - r^(j+1) of ``steady_field`` (None where a = 0: no relaxation, no steady field)."""
    if a == 0.0:
        return None
    r = c / (a + c)
    j = np.arange(1, grid.cells + 1)
    return -np.expm1(j * np.log(r)) if r > 0.0 else None


def _steady(source, a, profile, grid: PatchGrid):
    """(source / a) * profile: the steady field of one component whose source is ``source`` (v_r, or one
    component of the slip velocity vector, whose decay rate a is common to both)."""
    if a == 0.0:
        return np.zeros(grid.cells)
    return (source / a) * profile if profile is not None else np.full(grid.cells, source / a)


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
    target = _steady(v_r, a, _steady_profile(a, c, grid), grid)
    return _relax(field, target, np.exp(-a * h), _poisson(c * h, grid))


def _poisson(mean, grid: PatchGrid):
    """The weights exp(-ch)(ch)^k/k! of the patch's carry over a step (None for no carry)."""
    if mean == 0.0:
        return None
    k = np.arange(grid.cells)
    return np.exp(k * np.log(mean) - mean - grid.log_fact)


def _relax(field, target, decay, poisson):
    """target + exp(-a h) * Poisson(c h) (*) (field - target): one component's exact step."""
    if poisson is None:
        carried = np.asarray(field, dtype=float) - target
    else:
        carried = np.convolve(poisson, np.asarray(field, dtype=float) - target)[: target.size]
    return target + decay * carried


# ------------------------------------------------ the lateral field (combined slip, issue 13)
#
# The same PDE with a bristle vector (Velenis et al. 2005, section 3, with isotropic coefficients and the
# thesis's theta): per component d dz_i/dt + R|omega| d dz_i/dzeta = v_ri - a dz_i, where the decay
# a = theta sigma0 |v_r| / g(|v_r|) depends on the slip speed |v_r| and is common to both components. With
# v_r held each component is the 1D cell system with source v_ri: the same exact step (one set of Poisson
# weights for both), the steady field (v_ri / a)(1 - r^(j+1)) parallel to v_r. At v_ry = 0, |v_r| = |v_rx|
# and the longitudinal field is the 1D one, operation for operation.

def planar_rates(v_r, rim_speed, theta, p: LuGreParams, grid: PatchGrid):
    """(a, c): the common decay rate at |v_r| (v_r = (v_rx, v_ry)) and the transport rate R|omega|/dzeta."""
    return _rates(math.hypot(v_r[0], v_r[1]), rim_speed, theta, p, grid)


def planar_steady_field(v_r, rim_speed, theta, p: LuGreParams, grid: PatchGrid):
    """The steady (dz_x, dz_y) cell fields: (v_ri / a)(1 - r^(j+1)), both along v_r."""
    a, c = planar_rates(v_r, rim_speed, theta, p, grid)
    profile = _steady_profile(a, c, grid)
    return _steady(v_r[0], a, profile, grid), _steady(v_r[1], a, profile, grid)


def planar_field_rate(fields, v_r, rim_speed, theta, p: LuGreParams, grid: PatchGrid):
    """d(dz_x, dz_y)/dt of every stored cell (the semi-discrete PDE), for ODE solvers."""
    a, c = planar_rates(v_r, rim_speed, theta, p, grid)
    rates = []
    for field, source in zip(fields, v_r):
        upstream = np.concatenate(([0.0], field[:-1]))
        rates.append(source - a * field - c * (field - upstream))
    return rates


def planar_field_step(fields, v_r, rim_speed, h, theta, p: LuGreParams, grid: PatchGrid):
    """(dz_x, dz_y) after a step h with v_r and omega held: per component ``field_step``'s exact solution,
    with the decay rate of |v_r|."""
    a, c = planar_rates(v_r, rim_speed, theta, p, grid)
    if a == 0.0 and c == 0.0:
        return tuple(np.array(f, dtype=float) for f in fields)
    profile, poisson, decay = _steady_profile(a, c, grid), _poisson(c * h, grid), np.exp(-a * h)
    return tuple(_relax(f, _steady(source, a, profile, grid), decay, poisson) for f, source in zip(fields, v_r))


def planar_mu_of_mean(zbar, v_r, theta, p: LuGreParams):
    """(mu_x, mu_y) from the fields' load-weighted means: per component
    (sigma0 - sigma1 a) zbar_i + sigma1 v_ri + sigma2' v_ri with a at |v_r| (``mu_of_mean`` in 2D)."""
    a = float(bristle_decay_rate(math.hypot(v_r[0], v_r[1]), theta, p))
    return tuple((p.sigma0 - p.sigma1 * a) * z + p.sigma1 * v + viscous(v, theta, p) for z, v in zip(zbar, v_r))


def mean_deflection(field, grid: PatchGrid) -> float:
    """Load-weighted mean bristle deflection over the patch [m].

    Summed exactly rounded (``math.fsum``), not with ``np.dot``: BLAS picks its dot kernel by CPU and thread
    setup, and a kernel's summation order moved the force by an ulp between two processes on one machine
    (FMPy and the C host, tests/test_portability.py, on an AVX-512 CPU); fsum's result is the same everywhere."""
    return math.fsum((grid.weights * field).tolist())


def mu(field, v_r, theta, p: LuGreParams, grid: PatchGrid) -> float:
    """Normalised force F/F_z = sum_j w_j (sigma0 dz_j + sigma1 (v_r - a dz_j)) + sigma2 v_r."""
    return mu_of_mean(mean_deflection(field, grid), v_r, theta, p)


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
        """Two states per stored cell: the longitudinal field, then the lateral one."""
        return 2 * self.grid.cells

    def fields(self, x):
        """(dz_x, dz_y): the state's two halves (slices of the list or array the caller holds)."""
        m = self.grid.cells
        return x[:m], x[m:]

    @staticmethod
    def longitudinal_only(u, fields) -> bool:
        """No side slip and no lateral deflection: the 1D tire's arithmetic applies, and costs what it did
        before the lateral field (the quarter car's case)."""
        return u.get("vy", 0.0) == 0.0 and not any(fields[1])

    def slip_velocity(self, u):
        return self.v_r(u), -u.get("vy", 0.0)

    @classmethod
    def from_values(cls, values, *, check: bool = True):
        """check=False takes the LuGre parameters as given (a preset printed with an erratum, for its curve)."""
        R, v_eps = cls.geometry(values)
        lugre = lugre_params(values)
        lugre = lugre.validated() if check else lugre
        grid = patch_grid(values["n_cells"], lugre.L, values["patch_edges"], values["load_distribution"])
        return cls(R, v_eps, lugre, grid, bool(values["start_in_steady_state"]))

    def initial(self, u):
        """The steady fields for the start inputs (a wheel rolling to round-off without side slip:
        undeflected), or 0."""
        if not self.start_steady:
            return np.zeros(self.n)
        v_r = slip.start_relative_velocity(u["v"], u["omega"], self.R), -u.get("vy", 0.0)
        return np.concatenate(planar_steady_field(v_r, self.rim_speed(u), u["theta"], self.lugre, self.grid))

    def planar_mu(self, x, u):
        zbar = tuple(mean_deflection(f, self.grid) for f in self.fields(x))
        return planar_mu_of_mean(zbar, self.slip_velocity(u), u["theta"], self.lugre)

    def mu(self, x, u):
        return self.planar_mu(x, u)[0]

    def mean_z(self, x):
        return mean_deflection(self.fields(x)[0], self.grid)

    def outputs(self, t, x, u, d=None):
        m = self.grid.cells
        zbar = mean_deflection(x[:m], self.grid)  # once: mu and z both read it
        lateral = x[m:]
        if u.get("vy", 0.0) == 0.0 and not any(lateral):  # ``longitudinal_only``, inline: the hottest FMU
            return self.outputs_from(u, mu_of_mean(zbar, self.v_r(u), u["theta"], self.lugre), zbar)
        mu_x, mu_y = planar_mu_of_mean((zbar, mean_deflection(lateral, self.grid)), self.slip_velocity(u),
                                       u["theta"], self.lugre)
        return self.outputs_from(u, mu_x, zbar, mu_y=mu_y)  # M_z = 0: see the README

    def partials(self, t, x, u, d=None, outputs=None):
        """The outputs' slopes in the inputs with the fields held: mu reads them only through their means
        (``planar_mu_of_mean``), so they are the lumped 2D tire's at z = the means (``lugre_2d.mu_slopes``);
        without side slip the longitudinal ones are ``Tire.bristle_partials``' (the 1D tire's numbers)."""
        fields = self.fields(x)
        zbar = (mean_deflection(fields[0], self.grid), mean_deflection(fields[1], self.grid))
        v_r = self.slip_velocity(u)
        iso = LateralParams.like(self.lugre)
        slopes = mu_slopes(zbar, v_r, u["theta"], self.lugre, iso)
        mu_x, mu_y = planar_mu_of_mean(zbar, v_r, u["theta"], self.lugre)
        out = planar_partials(self, slopes, u, mu_x, mu_y)
        if self.longitudinal_only(u, fields):
            out.update({k: v for k, v in self.bristle_partials(x, u, outputs).items() if k in ("Fx", "mu")})
            out["Fx"]["vy"] = out["mu"]["vy"] = 0.0
        return out

    def derivatives(self, t, x, u, d=None):
        fields = self.fields(x)
        if self.longitudinal_only(u, fields):
            rate_x = field_rate(fields[0], self.v_r(u), self.rim_speed(u), u["theta"], self.lugre, self.grid)
            return np.concatenate((rate_x, np.zeros(self.grid.cells)))  # the reference engine's ODE
        return np.concatenate(planar_field_rate(fields, self.slip_velocity(u), self.rim_speed(u), u["theta"],
                                                self.lugre, self.grid))

    def step(self, t, h, x, u, d=None):
        fields = self.fields(x)
        if self.longitudinal_only(u, fields):  # the quarter car's case: the 1D step, the lateral field stays 0
            new_x = field_step(fields[0], self.v_r(u), self.rim_speed(u), h, u["theta"], self.lugre, self.grid)
            return new_x.tolist() + [0.0] * self.grid.cells  # Python floats: the adapter's list() and sum() are cheaper
        return np.concatenate(planar_field_step(fields, self.slip_velocity(u), self.rim_speed(u), h, u["theta"],
                                                self.lugre, self.grid)).tolist()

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
