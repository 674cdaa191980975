"""The reference's interpolant: the not-a-knot cubic spline through a Path's samples, in numpy.

    c = not_a_knot_coefficients(times, etas)     # (4, N-1, 6): c[0] (t - t_k)^3 + ... + c[3] on [t_k, t_k+1]

The spline's first derivatives s_k solve a tridiagonal system: the interior rows are C2
continuity, the end rows make the third derivative continuous across the second and the last but
one knot (de Boor, A Practical Guide to Splines, ch. IV). The system is solved by Gaussian
elimination with partial pivoting, in the order of LAPACK's dgtsv, and the segments' coefficients
are those of the cubic Hermite form, so that the result is, float for float, the one
scipy.interpolate.CubicSpline(bc_type="not-a-knot") gives for N != 3 (test/unit/test_spline.py
holds it there), without importing scipy.interpolate (half a second of every run's start).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


class SingularSystemError(ArithmeticError):
    """The tridiagonal system has a zero pivot (knots that coincide)."""


def solve_tridiagonal(lower: Array, diagonal: Array, upper: Array, rhs: Array) -> Array:
    """x of A x = rhs for the tridiagonal A (lower (n-1,), diagonal (n,), upper (n-1,)) and rhs
    (n, k): Gaussian elimination with partial pivoting (row interchanges where |a_i,i| < |a_i+1,i|),
    then back substitution, each operation as LAPACK's dgtsv does it."""
    n = len(diagonal)
    dl, d, du = [float(v) for v in lower], [float(v) for v in diagonal], [float(v) for v in upper]
    columns = [[float(v) for v in column] for column in np.asarray(rhs, dtype=float).reshape(n, -1).T]
    for i in range(n - 1):
        if abs(d[i]) >= abs(dl[i]):  # no interchange
            if d[i] == 0.0:
                raise SingularSystemError(f"zero pivot in row {i}")
            fact = dl[i] / d[i]
            d[i + 1] = d[i + 1] - fact * du[i]
            for b in columns:
                b[i + 1] = b[i + 1] - fact * b[i]
            dl[i] = 0.0
        else:  # rows i and i + 1 interchanged; dl[i] holds the fill-in of row i's second superdiagonal
            fact = d[i] / dl[i]
            d[i] = dl[i]
            temp = d[i + 1]
            d[i + 1] = du[i] - fact * temp
            if i < n - 2:
                dl[i] = du[i + 1]
                du[i + 1] = -fact * dl[i]
            du[i] = temp
            for b in columns:
                temp = b[i]
                b[i] = b[i + 1]
                b[i + 1] = temp - fact * b[i + 1]
    if d[n - 1] == 0.0:
        raise SingularSystemError(f"zero pivot in row {n - 1}")
    for b in columns:
        b[n - 1] = b[n - 1] / d[n - 1]
        if n > 1:
            b[n - 2] = (b[n - 2] - du[n - 2] * b[n - 1]) / d[n - 2]
        for i in range(n - 3, -1, -1):
            b[i] = (b[i] - du[i] * b[i + 1] - dl[i] * b[i + 2]) / d[i]
    return np.array(columns, dtype=float).T.reshape(np.shape(rhs))


def not_a_knot_coefficients(x: Array, y: Array) -> Array:
    """The not-a-knot cubic spline through (x_k, y_k), x (n,) strictly increasing, n >= 2, y (n, k):
    its coefficients (4, n-1, k), highest power first, of each segment in (t - x_k). With two
    samples it is the straight line, with three the parabola through them."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    n = len(x)
    dx = np.diff(x)
    dxr = dx.reshape(n - 1, 1)
    slope = np.diff(y, axis=0) / dxr
    if n == 2:
        s = np.vstack([slope[0], slope[0]])
    else:
        diagonal, upper, lower = np.zeros(n), np.zeros(n - 1), np.zeros(n - 1)
        b = np.empty((n, y.shape[1]))
        diagonal[1:-1] = 2 * (dx[:-1] + dx[1:])
        upper[1:] = dx[:-1]
        lower[:-1] = dx[1:]
        b[1:-1] = 3 * (dxr[1:] * slope[:-1] + dxr[:-1] * slope[1:])
        if n == 3:  # both end conditions are the same one: the parabola (s_0 + s_1 = 2 slope_0, ...)
            diagonal[0], upper[0], b[0] = 1.0, 1.0, 2 * slope[0]
            diagonal[-1], lower[-1], b[-1] = 1.0, 1.0, 2 * slope[1]
        else:
            d = x[2] - x[0]
            diagonal[0], upper[0] = dx[1], d
            b[0] = ((dxr[0] + 2 * d) * dxr[1] * slope[0] + dxr[0] ** 2 * slope[1]) / d
            d = x[-1] - x[-3]
            diagonal[-1], lower[-1] = dx[-2], d
            b[-1] = (dxr[-1] ** 2 * slope[-2] + (2 * d + dxr[-1]) * dxr[-2] * slope[-1]) / d
        s = solve_tridiagonal(lower, diagonal, upper, b)
    t = (s[:-1] + s[1:] - 2 * slope) / dxr
    return np.stack((t / dxr, (slope - s[:-1]) / dxr - t, s[:-1], y[:-1]))
