"""The algebraic-loop solver: Newton on x = G(x) with a finite-difference Jacobian, or the FMUs' own."""

import math

import pytest

from abs_cosim.engines.loops import LoopError, _gauss, _linear_solve, _linear_solve_2, solve


class Counted:
    def __init__(self, G):
        self.G, self.calls = G, 0

    def __call__(self, x):
        self.calls += 1
        return self.G(x)


def test_an_affine_loop_like_load_transfer_is_solved_by_one_newton_step():
    # car: Fz = 4000 - 0.3 Fx (load transfer); tire: Fx = -0.9 Fz (braking at mu = 0.9)
    G = Counted(lambda x: [4000.0 - 0.3 * x[1], -0.9 * x[0]])
    fz, fx = solve(G, [4000.0, 0.0], tol=1e-12)
    exact_fz = 4000.0 / (1.0 - 0.27)
    assert fz == pytest.approx(exact_fz, rel=1e-12) and fx == pytest.approx(-0.9 * exact_fz, rel=1e-12)
    assert G.calls <= 7  # G(x0), 2 for the Jacobian, G(x1) (and at most one more Newton step)


def test_a_loop_with_gain_above_one_converges_where_plain_iteration_diverges():
    G = Counted(lambda x: [1.0 - 1.5 * x[0]])  # x <- G(x) diverges (|G'| = 1.5); x* = 0.4
    (x,) = solve(G, [0.0])
    assert x == pytest.approx(0.4, rel=1e-12)


def test_a_nonlinear_loop():
    (x,) = solve(lambda x: [math.cos(x[0])], [1.0])
    assert x == pytest.approx(0.7390851332151607, rel=1e-12)


def test_a_loop_without_a_fixed_point_raises_with_the_last_change():
    with pytest.raises(LoopError, match=r"did not converge in 5 iterations \(relative change"):
        solve(lambda x: [x[0] ** 2 + 1.0], [0.0], max_iterations=5)  # x^2 - x + 1 > 0: no real root


def test_the_small_linear_solver_pivots_and_refuses_a_singular_matrix():
    assert _linear_solve([[0.0, 2.0], [3.0, 1.0]], [4.0, 5.0]) == pytest.approx([1.0, 2.0])
    a = [[4.0, -2.0, 1.0], [-2.0, 4.0, -2.0], [1.0, -2.0, 4.0]]
    x = _linear_solve(a, [11.0, -16.0, 17.0])
    assert [sum(r * xi for r, xi in zip(row, x)) for row in a] == pytest.approx([11.0, -16.0, 17.0], rel=1e-14)
    import numpy as np
    with pytest.raises(np.linalg.LinAlgError):
        _linear_solve([[1.0, 2.0], [2.0, 4.0]], [1.0, 2.0])


def test_the_written_out_2x2_solver_is_the_elimination_to_the_last_bit():
    """The car-tire loop's solve takes the written-out path; a changed bit would change every stop."""
    import random
    import numpy as np
    rng = random.Random(12)
    special = [0.0, -0.0, 1.0, -1.0, 1e-300, 3.0, -3.0, math.inf, math.nan]
    cases = [[rng.uniform(-5, 5) * 10 ** rng.randint(-8, 8) for _ in range(6)] for _ in range(20000)]
    cases += [[rng.choice(special) for _ in range(6)] for _ in range(20000)]
    for a00, a01, a10, a11, b0, b1 in cases:
        try:
            expected = _gauss([[a00, a01], [a10, a11]], [b0, b1])
        except np.linalg.LinAlgError:
            with pytest.raises(np.linalg.LinAlgError):
                _linear_solve_2(a00, a01, a10, a11, b0, b1)
            continue
        got = _linear_solve_2(a00, a01, a10, a11, b0, b1)
        assert [repr(v) for v in got] == [repr(v) for v in expected], (a00, a01, a10, a11, b0, b1)


# ------------------------------------------------------------- with the FMUs' own Jacobian (issue 12)
def test_with_the_exact_jacobian_an_affine_loop_costs_one_newton_step_from_the_previous_solution():
    # the same load-transfer loop, dG/dx given (the FMUs' directional derivatives), started from a
    # previous solution: G(x0) and G(x1), nothing differenced
    G = Counted(lambda x: [4000.0 - 0.3 * x[1], -0.9 * x[0]])
    jac = Counted(lambda _: [[0.0, -0.3], [-0.9, 0.0]])
    fz, fx = solve(G, [5400.0, -4900.0], tol=1e-12, jacobian=lambda: jac(None))
    exact_fz = 4000.0 / (1.0 - 0.27)
    assert fz == pytest.approx(exact_fz, rel=1e-13) and fx == pytest.approx(-0.9 * exact_fz, rel=1e-13)
    assert (G.calls, jac.calls) == (2, 1)


def test_with_the_jacobian_a_known_g0_saves_the_first_evaluation_and_a_fixed_point_costs_nothing():
    G = Counted(lambda x: [4000.0 - 0.3 * x[1], -0.9 * x[0]])
    x = solve(G, [5400.0, -4900.0], jacobian=lambda: [[0.0, -0.3], [-0.9, 0.0]], g0=[4000.0 + 0.3 * 4900.0,
                                                                                     -0.9 * 5400.0])
    assert G.calls == 1 and x == pytest.approx([4000.0 / 0.73, -3600.0 / 0.73], rel=1e-13)
    G.calls = 0
    assert solve(G, x, jacobian=lambda: [[0.0, -0.3], [-0.9, 0.0]]) == x and G.calls == 1


def test_with_the_jacobian_a_nonlinear_loop_converges_quadratically():
    last = {}  # dG/dx at the x G was last called with, as the FMUs give it

    def g(x):
        last["x"] = x[0]
        return [math.cos(x[0])]
    G = Counted(g)
    (x,) = solve(G, [1.0], jacobian=lambda: [[-math.sin(last["x"])]])
    assert x == pytest.approx(0.7390851332151607, rel=1e-12)
    assert G.calls <= 6  # Newton: the error squares each step (1e-1, 1e-3, 1e-6, 1e-12)


def test_with_a_singular_jacobian_it_iterates_and_still_reports_no_fixed_point():
    # dG/dx = 1: F' = 0, Newton has no step; the plain iteration x <- G(x) = x + 1 never settles
    with pytest.raises(LoopError, match=r"did not converge in 4 iterations"):
        solve(lambda x: [x[0] + 1.0], [0.0], max_iterations=4, jacobian=lambda: [[1.0]])
