"""The reference's spline (maarco_control.spline) is scipy's not-a-knot CubicSpline float for float
(three samples: the same parabola to rounding), and its tridiagonal solver is a solver."""

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from maarco_control.spline import SingularSystemError, not_a_knot_coefficients, solve_tridiagonal

RNG = np.random.default_rng(11)


def _knots(n: int, kind: int) -> np.ndarray:
    if kind == 0:
        return np.cumsum(RNG.uniform(0.001, 3.0, n))
    if kind == 1:
        return 1.0 + np.arange(n) / 20.0  # a Path at 20 Hz
    return np.cumsum(RNG.choice([0.01, 1.0, 100.0], n))  # steps that make the elimination pivot


@pytest.mark.parametrize("n", [2, 4, 5, 7, 33, 1141])
@pytest.mark.parametrize("kind", [0, 1, 2])
def test_the_coefficients_are_scipys_bit_for_bit(n: int, kind: int) -> None:
    for scale in (1e-6, 1.0, 1e4):
        x, y = _knots(n, kind), RNG.normal(size=(n, 6)) * scale
        expected = CubicSpline(x, y, axis=0, bc_type="not-a-knot").c
        assert np.array_equal(not_a_knot_coefficients(x, y), expected)


def test_three_samples_give_the_parabola_through_them() -> None:
    x, y = np.array([0.0, 1.0, 3.0]), np.array([[1.0], [2.0], [10.0]])
    c = not_a_knot_coefficients(x, y)
    np.testing.assert_allclose(c, CubicSpline(x, y, axis=0, bc_type="not-a-knot").c, rtol=1e-12, atol=1e-12)
    assert np.allclose(c[0], 0.0)  # no cubic term
    for k, (start, width) in enumerate(((0.0, 1.0), (1.0, 2.0))):
        end = c[0, k] * width**3 + c[1, k] * width**2 + c[2, k] * width + c[3, k]
        assert end == pytest.approx(y[k + 1]) and c[3, k] == y[k] and start == x[k]


def test_the_solver_solves_with_and_without_interchanges() -> None:
    for _ in range(50):
        n = int(RNG.integers(2, 12))
        lower, diagonal, upper = RNG.normal(size=n - 1) * 3, RNG.normal(size=n), RNG.normal(size=n - 1)
        matrix = np.diag(diagonal) + np.diag(lower, -1) + np.diag(upper, 1)
        rhs = RNG.normal(size=(n, 3))
        np.testing.assert_allclose(matrix @ solve_tridiagonal(lower, diagonal, upper, rhs), rhs, atol=1e-8)
    with pytest.raises(SingularSystemError):
        solve_tridiagonal(np.zeros(1), np.zeros(2), np.zeros(1), np.ones((2, 1)))
