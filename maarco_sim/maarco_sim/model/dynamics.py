"""MAARCO 6-DOF equation of motion (paper eqs. 1-16, docs/model.md; Fossen 2011 notation).

    M nu_dot + C(nu) nu + D(nu) nu + g(eta) = tau(eta, u),   M = M_RB + M_A,  C = C_RB + C_A

eta = [x, y, z, phi, theta, psi] in world `odom` (ENU, z up; ZYX Euler), nu = [u, v, w, p, q, r] in
body `base_link` (FLU), u = [T_L, T_R, b_L, b_R] [N]. The matrix methods give each term as in the
textbook; `acceleration` evaluates the same equation in scalar form, using that M is diagonal
(CM at the origin, principal axes along the body axes, symmetric drives), which is what makes it fast.
"""

from __future__ import annotations

import math

import numpy as np

from maarco_sim.model.coefficients import UNITS, Coefficients
from maarco_sim.model.derivation import derive
from maarco_sim.model.kinematics import Array, skew
from maarco_sim.model.params import VehicleParams


class VehicleModel:
    """The dynamics of one parameter set; immutable after construction."""

    def __init__(self, params: VehicleParams | None = None) -> None:
        self.params = params if params is not None else VehicleParams()
        self.coeff: Coefficients = derive(self.params)
        c = self.coeff
        self._m_rb = np.diag([c.m_T, c.m_T, c.m_T, c.I_xx, c.I_yy, c.I_zz])
        self._m_a = -np.diag([c.X_udot, c.Y_vdot, c.Z_wdot, c.K_pdot, c.M_qdot, c.N_rdot])
        self._mass = self._m_rb + self._m_a
        self._mass_diag = tuple(float(m) for m in np.diag(self._mass))
        self._quadratic_drag = (c.X_uu, c.Y_vv, c.Z_ww, c.K_pp, c.M_qq, c.N_rr)
        self._linear_drag = self.params.linear_damping
        self._buoyancy_moment = c.weight * self.params.z_b  # B z_b [N m]
        self._inertial = (c.m_T, c.X_udot, c.Y_vdot, c.Z_wdot, c.K_pdot, c.M_qdot, c.N_rdot, c.I_xx, c.I_yy, c.I_zz)
        gains = (*self.params.thrust_gain, *self.params.ballast_gain)
        self.gains: tuple[float, float, float, float] | None = None if gains == (1.0,) * 4 else gains
        """Force produced per newton commanded, [T_L, T_R, b_L, b_R]; None when all are 1."""

    # --- the textbook terms -------------------------------------------------------------------
    def coefficients(self) -> dict[str, float]:
        """Derived coefficients by name, SI units (see `maarco_sim.model.coefficients.UNITS`)."""
        c = self.coeff
        return {name: float(getattr(c, name)) for name in UNITS}

    def mass_matrix(self) -> Array:
        """M = M_RB + M_A, 6x6 (symmetric positive definite)."""
        return self._mass.copy()

    def coriolis_matrix(self, nu: Array) -> Array:
        """C(nu) = C_RB(nu) + C_A(nu), 6x6, C_RB as printed in paper eq. 4 (S of eq. 5), C_A eq. 7."""
        c = self.coeff
        v, w = np.asarray(nu[:3], float), np.asarray(nu[3:], float)
        inertia = np.diag([c.I_xx, c.I_yy, c.I_zz])
        a1 = np.array([c.X_udot * v[0], c.Y_vdot * v[1], c.Z_wdot * v[2]])
        a2 = np.array([c.K_pdot * w[0], c.M_qdot * w[1], c.N_rdot * w[2]])
        c_rb = np.zeros((6, 6))
        c_rb[:3, :3] = c.m_T * skew(w)
        c_rb[3:, 3:] = -skew(inertia @ w)
        c_a = np.zeros((6, 6))
        c_a[:3, 3:] = skew(a1)
        c_a[3:, :3] = skew(a1)
        c_a[3:, 3:] = skew(a2)
        return c_rb + c_a

    def damping_matrix(self, nu: Array) -> Array:
        """D(nu) = -diag(X_u|u| |u|, ...) - diag(X_u, ...), 6x6 (paper eq. 16 with its |.| factors),
        so that -D nu is the drag force."""
        quadratic = np.array(self._quadratic_drag) * np.abs(np.asarray(nu, float))
        return -np.diag(quadratic + np.array(self._linear_drag))

    def restoring_forces(self, eta: Array) -> Array:
        """g(eta) = [(W - B) e; -B (r_b x e)] with W = B (neutral hull), 6, [N, N m]: the
        first-principles form of docs/model.md (correction 3 replaces the printed G)."""
        return self._restoring(world_up_in_body(eta[3], eta[4]))

    def input_matrix(self, eta: Array) -> Array:
        """B(eta) G, 6x4, with tau = B(eta) G u for u = [T_L, T_R, b_L, b_R] (docs/control.md,
        Allocation) and G the drives' gains (the identity unless calibrated)."""
        matrix = input_matrix(world_up_in_body(eta[3], eta[4]), self.params.d_hd)
        return matrix if self.gains is None else matrix * np.array(self.gains)

    def produced(self, u: list[float]) -> list[float]:
        """G u: the forces the drives produce for the commands u [N] (u itself unless calibrated)."""
        gains = self.gains
        return list(u) if gains is None else [gains[0] * u[0], gains[1] * u[1], gains[2] * u[2], gains[3] * u[3]]

    def potential_energy(self, eta: Array) -> float:
        """Restoring potential B z_b (1 - cos(theta) cos(phi)) whose gradient is g(eta) [J]."""
        return self._buoyancy_moment * (1.0 - math.cos(eta[4]) * math.cos(eta[3]))

    # --- the equation of motion ---------------------------------------------------------------
    def acceleration(self, eta: Array, nu: Array, u: Array) -> Array:
        """nu_dot = M^-1 (tau(eta, u) - C(nu) nu - D(nu) nu - g(eta)), 6, body frame.

        eta: [x, y, z, phi, theta, psi] [m, rad]; nu: [u, v, w, p, q, r] [m/s, rad/s];
        u: [T_L, T_R, b_L, b_R] [N], applied as given (no limits; times the gains, if any).
        """
        up = world_up_in_body(float(eta[3]), float(eta[4]))
        nu_list = np.asarray(nu, dtype=float).tolist()
        return np.array(self.body_acceleration(up, nu_list, np.asarray(u, dtype=float).tolist()))

    def body_acceleration(self, up: tuple[float, float, float], nu: list[float], u: list[float]) -> list[float]:
        """The same as `acceleration`, given e = R^T z (world up in body axes) and plain floats.

        Only the attitude enters the dynamics (through e), which lets the integrator use a
        quaternion. Written out term by term for speed: M is diagonal.
        """
        e1, e2, e3 = up
        uu, vv, ww, pp, qq, rr = nu
        t_l, t_r, b_l, b_r = u if self.gains is None else self.produced(u)
        m, x_ud, y_vd, z_wd, k_pd, m_qd, n_rd, i_xx, i_yy, i_zz = self._inertial
        d = self.params.d_hd
        # a1 = [X_udot u, Y_vdot v, Z_wdot w], a2 = [K_pdot p, M_qdot q, N_rdot r], I w
        a1x, a1y, a1z = x_ud * uu, y_vd * vv, z_wd * ww
        a2x, a2y, a2z = k_pd * pp, m_qd * qq, n_rd * rr
        ix, iy, iz = i_xx * pp, i_yy * qq, i_zz * rr
        # tau = B(eta) u: thrust along body x and ballast along world up, both at (0, +-d, 0).
        b_sum = b_l + b_r
        # g(eta): the buoyancy couple B z_b about the CM.
        bz = self._buoyancy_moment
        # drag -D(nu) nu: quadratic and linear per axis
        qd, ld = self._quadratic_drag, self._linear_drag
        m0, m1, m2, m3, m4, m5 = self._mass_diag
        # Paper eq. 1 solved for nu_dot, M diagonal (eqs. 3, 6):
        #   nu_dot_i = (tau_i - [C(nu) nu]_i - [D(nu) nu]_i - g_i) / M_ii, with
        # C(nu) nu = [m w x v + a1 x w ; w x (I w) + a1 x v + a2 x w]  (C_RB eq. 4 + C_A eq. 7),
        # D(nu) nu per axis (eq. 16), g = [0, 0, 0, B z_b e2, -B z_b e1, 0] (docs/model.md).
        return [
            (t_l + t_r + e1 * b_sum - m * (qq * ww - rr * vv) - (a1y * rr - a1z * qq) + (qd[0] * abs(uu) + ld[0]) * uu)
            / m0,
            (e2 * b_sum - m * (rr * uu - pp * ww) - (a1z * pp - a1x * rr) + (qd[1] * abs(vv) + ld[1]) * vv) / m1,
            (e3 * b_sum - m * (pp * vv - qq * uu) - (a1x * qq - a1y * pp) + (qd[2] * abs(ww) + ld[2]) * ww) / m2,
            (
                d * e3 * (b_l - b_r)
                - (qq * iz - rr * iy)
                - (a1y * ww - a1z * vv)
                - (a2y * rr - a2z * qq)
                + (qd[3] * abs(pp) + ld[3]) * pp
                - bz * e2
            )
            / m3,
            (
                -(rr * ix - pp * iz)
                - (a1z * uu - a1x * ww)
                - (a2z * pp - a2x * rr)
                + (qd[4] * abs(qq) + ld[4]) * qq
                + bz * e1
            )
            / m4,
            (
                d * (t_r - t_l)
                + d * e1 * (b_r - b_l)
                - (pp * iy - qq * ix)
                - (a1x * vv - a1y * uu)
                - (a2x * qq - a2y * pp)
                + (qd[5] * abs(rr) + ld[5]) * rr
            )
            / m5,
        ]

    def inverse_dynamics(
        self, up: tuple[float, float, float], nu: list[float], nu_r: list[float], nu_r_dot: list[float]
    ) -> list[float]:
        """tau = M nu_r_dot + C(nu) nu_r + D(nu) nu + g(e) [N, N m], body frame: the wrench that
        gives the acceleration nu_r_dot, with C evaluated at nu and applied to nu_r (the controller's
        term). e = R^T z as in `body_acceleration`; written out term by term in the same way."""
        e1, e2, _ = up
        uu, vv, ww, pp, qq, rr = nu
        xu, xv, xw, xp, xq, xr = nu_r
        m, x_ud, y_vd, z_wd, k_pd, m_qd, n_rd, i_xx, i_yy, i_zz = self._inertial
        a1x, a1y, a1z = x_ud * uu, y_vd * vv, z_wd * ww
        a2x, a2y, a2z = k_pd * pp, m_qd * qq, n_rd * rr
        ix, iy, iz = i_xx * pp, i_yy * qq, i_zz * rr
        # The body form of the law (docs/control.md): M nu_r_dot + C(nu) nu_r + D(nu) nu + g, with
        # C(nu) x = [m w x x_v + a1 x x_w ; x_w x (I w) + a1 x x_v + a2 x x_w]  (eqs. 4 and 7)
        cx = (
            m * (qq * xw - rr * xv) + (a1y * xr - a1z * xq),
            m * (rr * xu - pp * xw) + (a1z * xp - a1x * xr),
            m * (pp * xv - qq * xu) + (a1x * xq - a1y * xp),
            (xq * iz - xr * iy) + (a1y * xw - a1z * xv) + (a2y * xr - a2z * xq),
            (xr * ix - xp * iz) + (a1z * xu - a1x * xw) + (a2z * xp - a2x * xr),
            (xp * iy - xq * ix) + (a1x * xv - a1y * xu) + (a2x * xq - a2y * xp),
        )
        bz = self._buoyancy_moment
        g = (0.0, 0.0, 0.0, bz * e2, -bz * e1, 0.0)
        tau = []
        for i, nu_i in enumerate(nu):
            drag = (self._quadratic_drag[i] * abs(nu_i) + self._linear_drag[i]) * nu_i
            tau.append(self._mass_diag[i] * nu_r_dot[i] + cx[i] - drag + g[i])
        return tau

    def _restoring(self, up: tuple[float, float, float]) -> Array:
        e1, e2, _ = up
        bz = self._buoyancy_moment
        return np.array([0.0, 0.0, 0.0, bz * e2, -bz * e1, 0.0])

    def __repr__(self) -> str:
        return f"VehicleModel({self.params!r})"

    def __str__(self) -> str:
        """The derived coefficient table with units."""
        rows = [f"MAARCO vehicle model (z_b = {self.params.z_b} m, rho = {self.params.rho} kg/m^3)"]
        rows += [f"  {name:<12}{value:>14.6g}  {UNITS[name]}" for name, value in self.coefficients().items()]
        return "\n".join(rows)


def world_up_in_body(phi: float, theta: float) -> tuple[float, float, float]:
    """e = R^T z = [-sin(theta), cos(theta) sin(phi), cos(theta) cos(phi)]."""
    ct = math.cos(theta)
    return (-math.sin(theta), ct * math.sin(phi), ct * math.cos(phi))


def input_matrix(up: tuple[float, float, float], d_hd: float) -> Array:
    """B, 6x4: tau = B u for u = [T_L, T_R, b_L, b_R], e = up (world up in body), d = d_hd [m]."""
    e1, e2, e3 = up
    d = d_hd
    return np.array(
        [
            [1.0, 1.0, e1, e1],
            [0.0, 0.0, e2, e2],
            [0.0, 0.0, e3, e3],
            [0.0, 0.0, d * e3, -d * e3],
            [0.0, 0.0, 0.0, 0.0],
            [-d, d, -d * e1, d * e1],
        ]
    )


def input_wrench(up: tuple[float, float, float], d_hd: float, u: list[float]) -> list[float]:
    """B u [N, N m] in scalars, without building B (see `input_matrix`): thrust along body x and
    ballast along world up, both at (0, +-d_hd, 0)."""
    e1, e2, e3 = up
    t_l, t_r, b_l, b_r = u
    b_sum = b_l + b_r
    return [
        t_l + t_r + e1 * b_sum,
        e2 * b_sum,
        e3 * b_sum,
        d_hd * e3 * (b_l - b_r),
        0.0,
        d_hd * (t_r - t_l) + d_hd * e1 * (b_r - b_l),
    ]
