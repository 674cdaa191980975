"""The tracker's PATH mode for one column of a batch, compiled with Numba (ROS-free): the body-form
law (maarco_control.law) and the allocation (maarco_control.allocation) in the same order as the
scalar forms, on the paper's model of each vehicle's controller. `batch._BatchController` builds
the table and is the interface; test_batch_loop.py holds the batch to single runs.

Column j of the states x (17, N) is maarco_sim.model.batch's [p, q, nu, ...]; the controller's
figures for vehicle j are row j of `table` (N, len(Col)).
"""

from __future__ import annotations

import enum
import math

import numba
import numpy as np

from maarco_sim.model.batch_kernel import Flags
from maarco_sim.model.compiled import compiled
from maarco_sim.model.kinematics import Array


class Col(enum.IntEnum):
    """The columns of a vehicle's row of the controller's table."""

    M = 0  # m_T [kg]
    ADDED = 1  # 6: X_udot ... N_rdot (Fossen's signs) [kg, kg m^2]
    INERTIA = 7  # 3: I_xx, I_yy, I_zz [kg m^2]
    MASS_DIAG = 10  # 6: the diagonal of M [kg, kg m^2]
    QUADRATIC = 16  # 6: X_uu ... N_rr
    LINEAR = 22  # 6: the linear damping
    BZ = 28  # W z_b [N m]
    D = 29  # d_hd [m]
    GAINS = 30  # 4: the drives' force per newton commanded
    LIMITS = 34  # 4: T_max, T_max, b_max, b_max [N]
    LAMBDA = 38  # 6: lambda [1/s]
    K = 44  # 6: K [N s/m, N m s/rad]
    COUNT = 50


@compiled(inline=True)
def wrap(angle: float) -> float:
    """The angle wrapped to (-pi, pi] [rad] (kinematics.wrap_angle)."""
    wrapped = angle - 2.0 * math.pi * np.rint(angle / (2.0 * math.pi))
    return math.pi if wrapped == -math.pi else wrapped


@compiled(inline=True)
def euler(qw: float, qx: float, qy: float, qz: float) -> tuple[float, float, float]:
    """ZYX Euler angles (phi, theta, psi) [rad] of a unit quaternion (kinematics.euler_from_quaternion)."""
    return (math.atan2(2.0 * (qw * qx + qy * qz), 1.0 - 2.0 * (qx * qx + qy * qy)),
            math.asin(min(max(2.0 * (qw * qy - qz * qx), -1.0), 1.0)),
            math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz)))  # fmt: skip


@compiled(inline=True)
def _control(p: Array, x: Array, j: int, desired: Array, singular_e3: float, u: Array) -> bool:
    """The law and the allocation for column j: u (8) = [T_L, T_R, b_L, b_R] before the gains and
    limits, then the wanted [X, Z, K, N]; True when the vehicle is near the allocation's
    singularity (|e3| < singular_e3), where the caller solves it by damped least squares."""
    phi, theta, psi = euler(x[3, j], x[4, j], x[5, j], x[6, j])
    uu, vv, ww, pp, qq, rr = x[7, j], x[8, j], x[9, j], x[10, j], x[11, j], x[12, j]
    cf, sf, ct, st = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    tt = st / ct
    r00, r01, r02 = cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st
    r10, r11, r12 = sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf
    r20, r21, r22 = -st, ct * sf, ct * cf
    dphi = pp + sf * tt * qq + cf * tt * rr
    dtheta = cf * qq - sf * rr
    dpsi = (sf * qq + cf * rr) / ct
    eta_dot = (r00 * uu + r01 * vv + r02 * ww, r10 * uu + r11 * vv + r12 * ww, r20 * uu + r21 * vv + r22 * ww,
               dphi, dtheta, dpsi)  # fmt: skip
    eta = (x[0, j], x[1, j], x[2, j], phi, theta, psi)
    s = np.empty(6)
    a = np.empty(6)
    b = np.empty(6)
    for i in range(6):
        e = eta[i] - desired[0, i]
        if i in (3, 5):  # roll and yaw
            e = wrap(e)
        e_dot = eta_dot[i] - desired[1, i]
        lam = p[Col.LAMBDA + i]
        s[i] = e_dot + lam * e
        a[i] = desired[1, i] - lam * e
        b[i] = desired[2, i] - lam * e_dot
    vr0 = r00 * a[0] + r10 * a[1] + r20 * a[2]
    vr1 = r01 * a[0] + r11 * a[1] + r21 * a[2]
    vr2 = r02 * a[0] + r12 * a[1] + r22 * a[2]
    wr0, wr1, wr2 = a[3] - st * a[5], cf * a[4] + ct * sf * a[5], -sf * a[4] + ct * cf * a[5]
    sec2 = 1.0 / (ct * ct)
    t01 = cf * tt * dphi + sf * sec2 * dtheta
    t02 = -sf * tt * dphi + cf * sec2 * dtheta
    t21 = (cf * dphi + sf * tt * dtheta) / ct
    t22 = (-sf * dphi + cf * tt * dtheta) / ct
    ba3 = b[3] - (t01 * wr1 + t02 * wr2)
    ba4 = b[4] - (-sf * dphi * wr1 - cf * dphi * wr2)
    ba5 = b[5] - (t21 * wr1 + t22 * wr2)
    nu_r_dot = (r00 * b[0] + r10 * b[1] + r20 * b[2] - (qq * vr2 - rr * vr1),
                r01 * b[0] + r11 * b[1] + r21 * b[2] - (rr * vr0 - pp * vr2),
                r02 * b[0] + r12 * b[1] + r22 * b[2] - (pp * vr1 - qq * vr0),
                ba3 - st * ba5, cf * ba4 + ct * sf * ba5, -sf * ba4 + ct * cf * ba5)  # fmt: skip
    # tau = M nu_r_dot + C(nu) nu_r + D(nu) nu + g(e) (VehicleModel.inverse_dynamics) - K s in the body
    m = p[Col.M]
    a1x, a1y, a1z = p[Col.ADDED] * uu, p[Col.ADDED + 1] * vv, p[Col.ADDED + 2] * ww
    a2x, a2y, a2z = p[Col.ADDED + 3] * pp, p[Col.ADDED + 4] * qq, p[Col.ADDED + 5] * rr
    ix, iy, iz = p[Col.INERTIA] * pp, p[Col.INERTIA + 1] * qq, p[Col.INERTIA + 2] * rr
    cx = (m * (qq * vr2 - rr * vr1) + (a1y * wr2 - a1z * wr1),
          m * (rr * vr0 - pp * vr2) + (a1z * wr0 - a1x * wr2),
          m * (pp * vr1 - qq * vr0) + (a1x * wr1 - a1y * wr0),
          (wr1 * iz - wr2 * iy) + (a1y * vr2 - a1z * vr1) + (a2y * wr2 - a2z * wr1),
          (wr2 * ix - wr0 * iz) + (a1z * vr0 - a1x * vr2) + (a2z * wr0 - a2x * wr2),
          (wr0 * iy - wr1 * ix) + (a1x * vr1 - a1y * vr0) + (a2x * wr1 - a2y * wr0))  # fmt: skip
    nu = (uu, vv, ww, pp, qq, rr)
    tau = np.empty(6)
    for i in range(6):
        drag = (p[Col.QUADRATIC + i] * abs(nu[i]) + p[Col.LINEAR + i]) * nu[i]
        tau[i] = p[Col.MASS_DIAG + i] * nu_r_dot[i] + cx[i] - drag
    tau[3] += p[Col.BZ] * r21
    tau[4] -= p[Col.BZ] * r20
    ks = np.empty(6)
    for i in range(6):
        ks[i] = p[Col.K + i] * s[i]
    tau[0] -= r00 * ks[0] + r10 * ks[1] + r20 * ks[2]
    tau[1] -= r01 * ks[0] + r11 * ks[1] + r21 * ks[2]
    tau[2] -= r02 * ks[0] + r12 * ks[1] + r22 * ks[2]
    tau[3] -= ks[3]
    tau[4] -= sf * tt * ks[3] + cf * ks[4] + sf / ct * ks[5]
    tau[5] -= cf * tt * ks[3] - sf * ks[4] + cf / ct * ks[5]
    # the allocation: X, Z, K, N onto [T_L, T_R, b_L, b_R]
    e1, e3, d = -st, ct * cf, p[Col.D]
    ballast_sum = tau[2] / e3
    ballast_diff = tau[3] / (d * e3)
    thrust_sum = tau[0] - e1 * ballast_sum
    thrust_diff = tau[5] / d + e1 * ballast_diff
    u[0] = 0.5 * (thrust_sum - thrust_diff)
    u[1] = 0.5 * (thrust_sum + thrust_diff)
    u[2] = 0.5 * (ballast_sum + ballast_diff)
    u[3] = 0.5 * (ballast_sum - ballast_diff)
    u[4], u[5], u[6], u[7] = tau[0], tau[2], tau[3], tau[5]  # for the caller's damped solution
    return abs(e3) < singular_e3


@compiled(parallel=True)
def control(table: Array, x: Array, desired: Array, singular_e3: float, threads: int) -> tuple[Array, Flags]:
    """(u (8, N): the allocated [T_L, T_R, b_L, b_R] before the gains and limits, then the wanted
    [X, Z, K, N]; near (N,): |e3| < singular_e3) for the states x (17, N) and the reference
    `desired` (3, 6): [eta_d, eta_d_dot, eta_d_ddot] [m, rad, m/s, rad/s, ...]."""
    n = x.shape[1]
    u = np.empty((8, n))
    near = np.zeros(n, dtype=np.bool_)
    threads = max(1, min(threads, n))
    for t in numba.prange(threads):
        _control_columns(table, x, desired, singular_e3, t * n // threads, (t + 1) * n // threads, u, near)
    return u, near


@compiled()
def _control_columns(table: Array, x: Array, desired: Array, singular_e3: float, first: int, end: int, u: Array,
                     near: Flags) -> None:  # fmt: skip
    uj = np.empty(8)
    for j in range(first, end):
        near[j] = _control(table[j], x, j, desired, singular_e3, uj)
        for i in range(8):
            u[i, j] = uj[i]
