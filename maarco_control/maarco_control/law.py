"""The paper's passivity-based tracking law (§IV-A; docs/control.md), in its two algebraically equal forms.

    e = eta - eta_d,  eta_r_dot = eta_d_dot - Lambda e,  S = e_dot + Lambda e
    world form:  tau* = M* eta_r_ddot + C* eta_r_dot + G* - K S,   tau = J^T (tau* + D* eta_dot)
    body form:   tau = M nu_r_dot + C(nu) nu_r + D(nu) nu + g(eta) - J^T K S

M, C, D, g are those of a `maarco_sim.model.VehicleModel` (the controller's own model of the plant).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from maarco_control.parameters import CONTROLLER_NODE_PARAMETERS
from maarco_sim.model import VehicleModel
from maarco_sim.model.kinematics import Array, jacobian, jacobian_derivative, jacobian_inverse, wrap_angle

DEFAULT_LAMBDA: tuple[float, ...] = CONTROLLER_NODE_PARAMETERS.default("lambda_gain")  # [1/s]
DEFAULT_K: tuple[float, ...] = CONTROLLER_NODE_PARAMETERS.default("k_gain")  # [N s/m] and [N m s/rad]


def diagonal_gain(value: float | tuple[float, ...] | list[float] | Array, name: str) -> Array:
    """A positive diagonal 6x6 gain from a scalar or six values."""
    values = np.broadcast_to(np.asarray(value, dtype=float), (6,)) if np.ndim(value) == 0 else np.asarray(value, float)
    if values.shape != (6,) or not np.all(np.isfinite(values)) or np.any(values <= 0.0):
        raise ValueError(f"{name}: expected a positive scalar or six positive values, got {value!r}")
    return np.diag(values)


@dataclasses.dataclass(frozen=True)
class LawOutput:
    """One evaluation of the law."""

    tau: Array  # commanded body wrench [X, Y, Z, K, M, N] [N, N m]
    error: Array  # e = eta - eta_d, roll and yaw wrapped [m, rad]
    error_rate: Array  # e_dot [m/s, rad/s]
    composite_error: Array  # S = e_dot + Lambda e [m/s, rad/s]


class TrackingLaw:
    """tau(eta, nu, eta_d, eta_d_dot, eta_d_ddot) for one model and gains."""

    def __init__(
        self,
        model: VehicleModel,
        lambda_gain: float | tuple[float, ...] | Array = DEFAULT_LAMBDA,
        k_gain: float | tuple[float, ...] | Array = DEFAULT_K,
    ) -> None:
        self.model = model
        self.lambda_matrix = diagonal_gain(lambda_gain, "lambda_gain")
        self.k_matrix = diagonal_gain(k_gain, "k_gain")
        self._lambda = np.diag(self.lambda_matrix).copy()
        self._k = np.diag(self.k_matrix).copy()
        self._lambda_list: list[float] = self._lambda.tolist()
        self._k_list: list[float] = self._k.tolist()

    def errors(self, eta: Array, eta_dot: Array, eta_d: Array, eta_d_dot: Array) -> tuple[Array, Array, Array]:
        """(e, e_dot, S), roll and yaw errors wrapped to (-pi, pi]."""
        e = eta - eta_d
        e[3] = wrap_angle(e[3])
        e[5] = wrap_angle(e[5])
        e_dot = eta_dot - eta_d_dot
        return e, e_dot, e_dot + self._lambda * e

    def body_form(self, eta: Array, nu: Array, eta_d: Array, eta_d_dot: Array, eta_d_ddot: Array) -> LawOutput:
        """The law in the body frame (the one the controller runs), written out in scalars: the
        blocks of J = diag(R, T), J^-1 and J_dot (kinematics.py) applied without building them."""
        x, y, z, phi, theta, psi = eta.tolist()
        uu, vv, ww, pp, qq, rr = nu_list = nu.tolist()
        cf, sf, ct, st = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta)
        cp, sp = math.cos(psi), math.sin(psi)
        tt = st / ct
        # docs/control.md, body form. R (body to world) by rows
        r00, r01, r02 = cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st
        r10, r11, r12 = sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf
        r20, r21, r22 = -st, ct * sf, ct * cf
        # eta_dot = J nu (paper eq. 2)
        dphi = pp + sf * tt * qq + cf * tt * rr
        dtheta = cf * qq - sf * rr
        dpsi = (sf * qq + cf * rr) / ct
        eta_dot = [
            r00 * uu + r01 * vv + r02 * ww,
            r10 * uu + r11 * vv + r12 * ww,
            r20 * uu + r21 * vv + r22 * ww,
            dphi,
            dtheta,
            dpsi,
        ]
        d, d_dot, d_ddot = eta_d.tolist(), eta_d_dot.tolist(), eta_d_ddot.tolist()
        lam, k = self._lambda_list, self._k_list
        e = [x - d[0], y - d[1], z - d[2], wrap_angle(phi - d[3]), theta - d[4], wrap_angle(psi - d[5])]
        e_dot = [eta_dot[i] - d_dot[i] for i in range(6)]
        s = [e_dot[i] + lam[i] * e[i] for i in range(6)]  # the composite error S
        a = [d_dot[i] - lam[i] * e[i] for i in range(6)]  # eta_r_dot
        b = [d_ddot[i] - lam[i] * e_dot[i] for i in range(6)]  # eta_r_ddot
        # nu_r = J^-1 eta_r_dot
        vr = (
            r00 * a[0] + r10 * a[1] + r20 * a[2],
            r01 * a[0] + r11 * a[1] + r21 * a[2],
            r02 * a[0] + r12 * a[1] + r22 * a[2],
        )
        wr = (a[3] - st * a[5], cf * a[4] + ct * sf * a[5], -sf * a[4] + ct * cf * a[5])
        # nu_r_dot = J^-1 (eta_r_ddot - J_dot nu_r): linear R^T b - w x v_r (R_dot = R S(w)),
        # angular T^-1 (b - T_dot w_r)
        sec2 = 1.0 / (ct * ct)
        t01 = cf * tt * dphi + sf * sec2 * dtheta
        t02 = -sf * tt * dphi + cf * sec2 * dtheta
        t21 = (cf * dphi + sf * tt * dtheta) / ct
        t22 = (-sf * dphi + cf * tt * dtheta) / ct
        ba3 = b[3] - (t01 * wr[1] + t02 * wr[2])
        ba4 = b[4] - (-sf * dphi * wr[1] - cf * dphi * wr[2])
        ba5 = b[5] - (t21 * wr[1] + t22 * wr[2])
        nu_r_dot = [
            r00 * b[0] + r10 * b[1] + r20 * b[2] - (qq * vr[2] - rr * vr[1]),
            r01 * b[0] + r11 * b[1] + r21 * b[2] - (rr * vr[0] - pp * vr[2]),
            r02 * b[0] + r12 * b[1] + r22 * b[2] - (pp * vr[1] - qq * vr[0]),
            ba3 - st * ba5,
            cf * ba4 + ct * sf * ba5,
            -sf * ba4 + ct * cf * ba5,
        ]
        tau = self.model.inverse_dynamics((r20, r21, r22), nu_list, [*vr, *wr], nu_r_dot)
        # - J^T K S: linear R^T (K s), angular T^T (K s)
        ks = [k[i] * s[i] for i in range(6)]
        tau[0] -= r00 * ks[0] + r10 * ks[1] + r20 * ks[2]
        tau[1] -= r01 * ks[0] + r11 * ks[1] + r21 * ks[2]
        tau[2] -= r02 * ks[0] + r12 * ks[1] + r22 * ks[2]
        tau[3] -= ks[3]
        tau[4] -= sf * tt * ks[3] + cf * ks[4] + sf / ct * ks[5]
        tau[5] -= cf * tt * ks[3] - sf * ks[4] + cf / ct * ks[5]
        return LawOutput(tau=np.array(tau), error=np.array(e), error_rate=np.array(e_dot), composite_error=np.array(s))

    def world_form(self, eta: Array, nu: Array, eta_d: Array, eta_d_dot: Array, eta_d_ddot: Array) -> LawOutput:
        """The paper's form (eqs. 17-18) with M*, C*, D*, G* (correction 4 of docs/model.md)."""
        j = jacobian(eta)
        j_inv = jacobian_inverse(eta)
        j_inv_t = j_inv.T
        eta_dot = j @ nu
        e, e_dot, s = self.errors(eta, eta_dot, eta_d, eta_d_dot)
        eta_r_dot = eta_d_dot - self._lambda * e
        eta_r_ddot = eta_d_ddot - self._lambda * e_dot
        m_star, c_star = self.world_matrices(eta, nu)
        d_star = j_inv_t @ self.model.damping_matrix(nu) @ j_inv
        g_star = j_inv_t @ self.model.restoring_forces(eta)
        tau_star = m_star @ eta_r_ddot + c_star @ eta_r_dot + g_star - self._k * s
        tau = j.T @ (tau_star + d_star @ eta_dot)
        return LawOutput(tau=tau, error=e, error_rate=e_dot, composite_error=s)

    def world_matrices(self, eta: Array, nu: Array) -> tuple[Array, Array]:
        """(M*, C*) = (J^-T M J^-1, J^-T (C - M J^-1 J_dot) J^-1) at (eta, nu)."""
        j = jacobian(eta)
        j_inv = jacobian_inverse(eta)
        mass = self.model.mass_matrix()
        j_dot = jacobian_derivative(eta, j @ nu)
        m_star = j_inv.T @ mass @ j_inv
        c_star = j_inv.T @ (self.model.coriolis_matrix(nu) - mass @ j_inv @ j_dot) @ j_inv
        return m_star, c_star
