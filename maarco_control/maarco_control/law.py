"""The paper's passivity-based tracking law (§IV-A, CONTROL.md), in its two algebraically equal forms.

    e = eta - eta_d,  eta_r_dot = eta_d_dot - Lambda e,  S = e_dot + Lambda e
    world form:  tau* = M* eta_r_ddot + C* eta_r_dot + G* - K S,   tau = J^T (tau* + D* eta_dot)
    body form:   tau = M nu_r_dot + C(nu) nu_r + D(nu) nu + g(eta) - J^T K S

M, C, D, g are those of a `maarco_sim.model.VehicleModel` (the controller's own model of the plant).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from maarco_sim.model import VehicleModel
from maarco_sim.model.kinematics import Array, jacobian, jacobian_derivative, jacobian_inverse, wrap_angle

DEFAULT_LAMBDA = (1.0,) * 6  # [1/s]
DEFAULT_K = (10.0, 10.0, 10.0, 1.0, 1.0, 1.0)  # [N s/m] and [N m s/rad]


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
        self._mass_diag = np.diag(model.mass_matrix()).copy()

    def errors(self, eta: Array, eta_dot: Array, eta_d: Array, eta_d_dot: Array) -> tuple[Array, Array, Array]:
        """(e, e_dot, S), roll and yaw errors wrapped to (-pi, pi]."""
        e = eta - eta_d
        e[3] = wrap_angle(e[3])
        e[5] = wrap_angle(e[5])
        e_dot = eta_dot - eta_d_dot
        return e, e_dot, e_dot + self._lambda * e

    def body_form(self, eta: Array, nu: Array, eta_d: Array, eta_d_dot: Array, eta_d_ddot: Array) -> LawOutput:
        """The law in the body frame (the one the controller runs)."""
        j = jacobian(eta)
        j_inv = jacobian_inverse(eta)
        eta_dot = j @ nu
        e, e_dot, s = self.errors(eta, eta_dot, eta_d, eta_d_dot)
        eta_r_dot = eta_d_dot - self._lambda * e
        eta_r_ddot = eta_d_ddot - self._lambda * e_dot
        nu_r = j_inv @ eta_r_dot
        nu_r_dot = j_inv @ (eta_r_ddot - jacobian_derivative(eta, eta_dot) @ nu_r)
        model = self.model
        tau = (
            self._mass_diag * nu_r_dot
            + model.coriolis_matrix(nu) @ nu_r
            + model.damping_matrix(nu) @ nu
            + model.restoring_forces(eta)
            - j.T @ (self._k * s)
        )
        return LawOutput(tau=tau, error=e, error_rate=e_dot, composite_error=s)

    def world_form(self, eta: Array, nu: Array, eta_d: Array, eta_d_dot: Array, eta_d_ddot: Array) -> LawOutput:
        """The paper's form (eqs. 17-18) with M*, C*, D*, G* (the G* correction of MODEL.md)."""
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
