"""Rigid-body kinematics in the frames of docs/model.md (world `odom` ENU z up, body FLU).

Euler angles are ZYX (roll phi, pitch theta, yaw psi), R = Rz(psi) Ry(theta) Rx(phi) maps body to
world; quaternions are [w, x, y, z] of the same rotation. eta_dot = J(eta) nu (Fossen 2011, ch. 2).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


def rotation_matrix(phi: float, theta: float, psi: float) -> Array:
    """R(Theta), body to world, 3x3."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    return np.array(
        [
            [cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st],
            [sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf],
            [-st, ct * sf, ct * cf],
        ]
    )


def euler_rate_matrix(phi: float, theta: float) -> Array:
    """T(Theta): Euler-angle rates from body angular velocity, 3x3; singular at theta = +-90 deg."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, tt = math.cos(theta), math.tan(theta)
    return np.array([[1.0, sf * tt, cf * tt], [0.0, cf, -sf], [0.0, sf / ct, cf / ct]])


def jacobian(eta: Array) -> Array:
    """J(eta) = diag(R, T), 6x6, such that eta_dot = J nu."""
    j = np.zeros((6, 6))
    j[:3, :3] = rotation_matrix(eta[3], eta[4], eta[5])
    j[3:, 3:] = euler_rate_matrix(eta[3], eta[4])
    return j


def jacobian_inverse(eta: Array) -> Array:
    """J(eta)^-1 = diag(R^T, T^-1), 6x6."""
    phi, theta = eta[3], eta[4]
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    j_inv = np.zeros((6, 6))
    j_inv[:3, :3] = rotation_matrix(phi, theta, eta[5]).T
    j_inv[3:, 3:] = [[1.0, 0.0, -st], [0.0, cf, ct * sf], [0.0, -sf, ct * cf]]
    return j_inv


def jacobian_derivative(eta: Array, eta_dot: Array) -> Array:
    """dJ/dt along eta_dot, 6x6 (analytic)."""
    phi, theta, psi = eta[3], eta[4], eta[5]
    dphi, dtheta, dpsi = eta_dot[3], eta_dot[4], eta_dot[5]
    r = rotation_matrix(phi, theta, psi)
    # R_dot = R S(omega_body), with omega_body = T^-1 Theta_dot.
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    p = dphi - st * dpsi
    q = cf * dtheta + ct * sf * dpsi
    rr = -sf * dtheta + ct * cf * dpsi
    j_dot = np.zeros((6, 6))
    j_dot[:3, :3] = r @ skew(np.array([p, q, rr]))
    tt = st / ct
    sec2 = 1.0 / ct**2
    j_dot[3:, 3:] = [
        [0.0, cf * tt * dphi + sf * sec2 * dtheta, -sf * tt * dphi + cf * sec2 * dtheta],
        [0.0, -sf * dphi, -cf * dphi],
        [0.0, (cf * dphi + sf * tt * dtheta) / ct, (-sf * dphi + cf * tt * dtheta) / ct],
    ]
    return j_dot


def skew(v: Array) -> Array:
    """S(v), 3x3, with S(v) x = v x x."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


Rows = tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]]


def rotation_from_quaternion(q: Sequence[float]) -> Rows:
    """R (body to world) of a unit quaternion [w, x, y, z], by rows, as plain floats (its third
    row is e = R^T z, the world up in body axes)."""
    w, x, y, z = q
    return (
        (1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)),
        (2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)),
        (2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)),
    )


def quaternion_from_euler(phi: float, theta: float, psi: float) -> Array:
    """Unit quaternion [w, x, y, z] of the ZYX Euler angles."""
    cf, sf = math.cos(phi / 2), math.sin(phi / 2)
    ct, st = math.cos(theta / 2), math.sin(theta / 2)
    cp, sp = math.cos(psi / 2), math.sin(psi / 2)
    return np.array(
        [
            cf * ct * cp + sf * st * sp,
            sf * ct * cp - cf * st * sp,
            cf * st * cp + sf * ct * sp,
            cf * ct * sp - sf * st * cp,
        ]
    )


def euler_from_quaternion(q: Array | list[float]) -> Array:
    """ZYX Euler angles [phi, theta, psi] of the quaternion [w, x, y, z] (normalised first)."""
    w, x, y, z = (float(v) for v in q)
    n2 = w * w + x * x + y * y + z * z
    if n2 != 1.0:
        n = math.sqrt(n2)
        w, x, y, z = w / n, x / n, y / n, z / n
    phi = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    theta = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x))))
    psi = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return np.array([phi, theta, psi])


def wrap_angle(angle: float) -> float:
    """The angle wrapped to (-pi, pi] [rad]."""
    wrapped = math.remainder(angle, 2.0 * math.pi)
    return math.pi if wrapped == -math.pi else wrapped
