"""Solving an algebraic loop between components: x = G(x) at one instant.

x holds the loop's outputs (e.g. the car's F_z and the tire's F_x); G sets every loop input from x and
reads the outputs back. Plain iteration x <- G(x) converges only while the loop gain is below one, which
a stiff transient can exceed (a tire force spike against the car's load transfer), and it converges
slowly near one. So the loop is solved by Newton's method on F(x) = G(x) - x with a finite-difference
Jacobian: the loops here are small (two or three outputs) and nearly affine, so one Newton step usually
lands on the solution and a second confirms it. Plain iteration is the fallback where the Jacobian is
singular.

Where the loop's FMUs give their directional derivatives, the caller passes ``jacobian`` (dG/dx at the
point G last evaluated, ``loop_jacobian``) and the solver takes Newton steps with it: no evaluation of G
per unknown. With ``g0`` = G(x0) already known (the master reads the outputs at the previous point's
solution, which the inputs still hold), a loop whose G is affine (load transfer, F_x = mu F_z) costs one
evaluation of G: the Newton step from x0 lands on the solution and that evaluation confirms it.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np


class LoopError(RuntimeError):
    pass


def _converged(x, g, tol: float) -> bool:
    for xi, gi in zip(x, g):  # a plain loop: this runs twice a step, a generator costs twice as much
        if not abs(gi - xi) <= tol * (1.0 + abs(gi)):
            return False
    return True


def _linear_solve(a: list[list[float]], b: list[float]) -> list[float]:
    """x with a x = b, by Gaussian elimination with partial pivoting; LinAlgError if singular.

    The loops here have two or three unknowns, where plain Python is several times faster than
    numpy's per-call overhead."""
    if len(b) == 2:
        return _linear_solve_2(a[0][0], a[0][1], a[1][0], a[1][1], b[0], b[1])
    return _gauss(a, b)


def _gauss(a: list[list[float]], b: list[float]) -> list[float]:
    """``_linear_solve`` of any size."""
    n = len(b)
    m = [row[:] + [bi] for row, bi in zip(a, b)]
    for col in range(n):
        pivot = max(range(col, n), key=lambda r: abs(m[r][col]))
        if m[pivot][col] == 0.0 or not math.isfinite(m[pivot][col]):
            raise np.linalg.LinAlgError("singular matrix")
        m[col], m[pivot] = m[pivot], m[col]
        for r in range(col + 1, n):
            f = m[r][col] / m[col][col]
            if f:
                for c in range(col, n + 1):
                    m[r][c] -= f * m[col][c]
    x = [0.0] * n
    for r in range(n - 1, -1, -1):
        x[r] = (m[r][n] - sum(m[r][c] * x[c] for c in range(r + 1, n))) / m[r][r]
    return x


def _linear_solve_2(a00, a01, a10, a11, b0, b1) -> list[float]:
    """``_linear_solve`` of a 2 x 2 system (the car-tire loop's), written out: the same operations in
    the same order, so the same result to the last bit, at a fifth of the cost."""
    if abs(a10) > abs(a00):  # the pivot: max() keeps the first of equal magnitudes
        a00, a01, b0, a10, a11, b1 = a10, a11, b1, a00, a01, b0
    if a00 == 0.0 or not math.isfinite(a00):
        raise np.linalg.LinAlgError("singular matrix")
    f = a10 / a00
    if f:
        a11 -= f * a01
        b1 -= f * b0
    if a11 == 0.0 or not math.isfinite(a11):
        raise np.linalg.LinAlgError("singular matrix")
    x1 = b1 / a11
    return [(b0 - (0 + a01 * x1)) / a00, x1]  # 0 +: the generic sum()'s start, for the sign of a zero


def solve(G: Callable[[list], list], x0, tol: float = 1e-12, max_iterations: int = 50, *,
          jacobian: Callable[[], list] | None = None, g0=None, guess=None) -> list[float]:
    """The fixed point of G near x0 (sequences of floats); LoopError (with the last residual) if it
    is not found.

    jacobian : dG/dx (rows) at the x G was last called with (or x0, with ``g0``); None: forward
               differences of G
    g0       : G(x0) if the caller knows it (an evaluation saved)
    guess    : with ``jacobian``, a dG/dx to take the first Newton step with instead of calling it (the
               convergence test decides as for any step; ``LoopJacobian.cut``)"""
    x = [float(v) for v in x0]
    n = len(x)
    if jacobian is not None:
        return _newton(G, x, list(G(x)) if g0 is None else list(g0), tol, max_iterations, jacobian, guess)
    g = list(G(x))
    for _ in range(max_iterations):
        if _converged(x, g, tol):
            return g
        residual = [gi - xi for xi, gi in zip(x, g)]
        jacobian = [[0.0] * n for _ in range(n)]  # of F(x) = G(x) - x, by forward differences
        for j in range(n):
            step = 1e-7 * max(1.0, abs(x[j]))
            probe = list(x)
            probe[j] += step
            column = G(probe)
            for i in range(n):
                jacobian[i][j] = (column[i] - g[i]) / step - (1.0 if i == j else 0.0)
        x = _newton_update(x, g, jacobian, residual)
        g = list(G(x))
    return _last(x, g, tol, max_iterations)


def _newton(G, x, g, tol, max_iterations, jacobian, guess=None) -> list[float]:
    """Newton on F(x) = G(x) - x with the FMUs' dG/dx (``solve``)."""
    for iteration in range(max_iterations):
        if _converged(x, g, tol):
            return g
        residual = [gi - xi for xi, gi in zip(x, g)]
        a = [row[:] for row in guess] if guess is not None and iteration == 0 else jacobian()
        for i in range(len(x)):
            a[i][i] -= 1.0
        x = _newton_update(x, g, a, residual)
        g = list(G(x))
    return _last(x, g, tol, max_iterations)


def _newton_update(x, g, a, residual) -> list[float]:
    """x - a^-1 residual; where a is singular, g (a fixed-point step)."""
    try:
        dx = _linear_solve(a, residual)
    except np.linalg.LinAlgError:
        return g
    return [xi - di for xi, di in zip(x, dx)]


def _last(x, g, tol, max_iterations) -> list[float]:
    """g if the last iterate converged, else LoopError with its relative change."""
    if _converged(x, g, tol):
        return g
    change = max(abs(gi - xi) / (1.0 + abs(gi)) for xi, gi in zip(x, g))
    raise LoopError(f"did not converge in {max_iterations} iterations (relative change {change:.3g})")
