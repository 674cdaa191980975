"""Many vehicles at once: the paper's equation of motion and its RK4 integrator over arrays.

    batch = BatchModel([VehicleModel(p) for p in parameter_sets])
    x = batch.initial_state(etas, nus)          # (13, N): [p, q, nu] per column
    x = batch.step(x, u, h)                     # u (4, N) [N], one RK4 step of h [s]

The same equations as `VehicleModel.body_acceleration` and `Integrator` (maarco_sim.model.dynamics,
.integrator), written on rows of (k, N) arrays so that one numpy operation advances every vehicle:
vehicle j has its own coefficients (column j). It is a second implementation of the same physics,
kept equal to the scalar one to rounding by test_batch_model.py; identification simulates all
its windows and parameter perturbations in one batch.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from maarco_sim.model.dynamics import VehicleModel
from maarco_sim.model.integrator import NonFiniteStateError
from maarco_sim.model.kinematics import Array, quaternion_from_euler


class BatchModel:
    """The dynamics of N parameter sets (one column each)."""

    def __init__(self, models: Sequence[VehicleModel]) -> None:
        if not models:
            raise ValueError("a batch needs at least one model")
        self.models = list(models)

        def column(values: Sequence[float]) -> Array:
            return np.array(values, dtype=float)

        c = [m.coeff for m in self.models]
        self.m = column([x.m_T for x in c])
        self.added = np.array([[x.X_udot, x.Y_vdot, x.Z_wdot, x.K_pdot, x.M_qdot, x.N_rdot] for x in c]).T  # (6, N)
        self.inertia = np.array([[x.I_xx, x.I_yy, x.I_zz] for x in c]).T  # (3, N)
        self.mass_diag = np.array([np.diag(m.mass_matrix()) for m in self.models]).T  # (6, N)
        self.quadratic = np.array([[x.X_uu, x.Y_vv, x.Z_ww, x.K_pp, x.M_qq, x.N_rr] for x in c]).T
        self.linear = np.array([m.params.linear_damping for m in self.models]).T
        self.bz = column([x.weight * m.params.z_b for x, m in zip(c, self.models, strict=True)])
        self.d = column([m.params.d_hd for m in self.models])
        self.gains = np.array([m.gains or (1.0, 1.0, 1.0, 1.0) for m in self.models]).T  # (4, N)
        self.any_gains = any(m.gains is not None for m in self.models)

    def __len__(self) -> int:
        return len(self.models)

    def body_acceleration(self, up: Array, nu: Array, u: Array, out: Array | None = None,
                          current_body: Array | None = None) -> Array:  # fmt: skip
        """nu_dot (6, N) for world up in body axes e (3, N), nu (6, N), commands u (4, N) [N];
        written into `out` (6, N) when given. With `current_body` (3, N), the water's velocity in
        body axes [m/s], the added-mass and drag terms act on the velocity relative to the water and
        M_A (v_c x w) is added: WaterBallastModel.body_acceleration's form, drums at half fill."""
        e1, e2, e3 = up
        uu, vv, ww, pp, qq, rr = nu
        t_l, t_r, b_l, b_r = u * self.gains if self.any_gains else u
        m = self.m
        x_ud, y_vd, z_wd, k_pd, m_qd, n_rd = self.added
        if current_body is None:
            ur, vr, wr = uu, vv, ww
            relative = nu
        else:
            cu, cv, cw = current_body
            ur, vr, wr = uu - cu, vv - cv, ww - cw
            relative = np.concatenate([[ur, vr, wr], nu[3:]])
        a1x, a1y, a1z = x_ud * ur, y_vd * vr, z_wd * wr
        a2x, a2y, a2z = k_pd * pp, m_qd * qq, n_rd * rr
        ix, iy, iz = self.inertia[0] * pp, self.inertia[1] * qq, self.inertia[2] * rr
        b_sum = b_l + b_r
        bz, d = self.bz, self.d
        drag = (self.quadratic * np.abs(relative) + self.linear) * relative  # -D(nu_r) nu_r, per axis
        out = np.empty_like(nu) if out is None else out
        out[0] = t_l + t_r + e1 * b_sum - m * (qq * ww - rr * vv) - (a1y * rr - a1z * qq) + drag[0]
        out[1] = e2 * b_sum - m * (rr * uu - pp * ww) - (a1z * pp - a1x * rr) + drag[1]
        out[2] = e3 * b_sum - m * (pp * vv - qq * uu) - (a1x * qq - a1y * pp) + drag[2]
        out[3] = (
            d * e3 * (b_l - b_r)
            - (qq * iz - rr * iy)
            - (a1y * wr - a1z * vr)
            - (a2y * rr - a2z * qq)
            + drag[3]
            - bz * e2
        )
        out[4] = -(rr * ix - pp * iz) - (a1z * ur - a1x * wr) - (a2z * pp - a2x * rr) + drag[4] + bz * e1
        out[5] = (d * (t_r - t_l) + d * e1 * (b_r - b_l) - (pp * iy - qq * ix) - (a1x * vr - a1y * ur)
                  - (a2x * qq - a2y * pp) + drag[5])  # fmt: skip
        if current_body is not None:  # + M_A nu_c_dot, nu_c_dot = v_c x w
            out[0] -= x_ud * (cv * rr - cw * qq)
            out[1] -= y_vd * (cw * pp - cu * rr)
            out[2] -= z_wd * (cu * qq - cv * pp)
        out /= self.mass_diag
        return out

    def inverse_dynamics(self, up: Array, nu: Array, nu_r: Array, nu_r_dot: Array) -> Array:
        """tau (6, N) = M nu_r_dot + C(nu) nu_r + D(nu) nu + g(e) [N, N m]: VehicleModel.inverse_dynamics
        of each column (the controller's term), for e (3, N), nu, nu_r, nu_r_dot (6, N)."""
        e1, e2, _ = up
        uu, vv, ww, pp, qq, rr = nu
        xu, xv, xw, xp, xq, xr = nu_r
        m = self.m
        x_ud, y_vd, z_wd, k_pd, m_qd, n_rd = self.added
        a1x, a1y, a1z = x_ud * uu, y_vd * vv, z_wd * ww
        a2x, a2y, a2z = k_pd * pp, m_qd * qq, n_rd * rr
        ix, iy, iz = self.inertia[0] * pp, self.inertia[1] * qq, self.inertia[2] * rr
        cx = np.array([
            m * (qq * xw - rr * xv) + (a1y * xr - a1z * xq),
            m * (rr * xu - pp * xw) + (a1z * xp - a1x * xr),
            m * (pp * xv - qq * xu) + (a1x * xq - a1y * xp),
            (xq * iz - xr * iy) + (a1y * xw - a1z * xv) + (a2y * xr - a2z * xq),
            (xr * ix - xp * iz) + (a1z * xu - a1x * xw) + (a2z * xp - a2x * xr),
            (xp * iy - xq * ix) + (a1x * xv - a1y * xu) + (a2x * xq - a2y * xp),
        ])  # fmt: skip
        drag = (self.quadratic * np.abs(nu) + self.linear) * nu
        tau: Array = self.mass_diag * nu_r_dot + cx - drag
        tau[3] += self.bz * e2
        tau[4] -= self.bz * e1
        return tau

    def derivative(self, x: Array, u: Array, current: Array | None = None) -> Array:
        """d/dt of the states x (13, N) = [p, q, nu] under u (4, N) (Integrator.derivative's), and
        the world current (3, N) [m/s] in odom if given (WaterBallastIntegrator.derivative's)."""
        _, _, _, qw, qx, qy, qz, vu, vv, vw, wp, wq, wr = x
        r00 = 1.0 - 2.0 * (qy * qy + qz * qz)
        r01 = 2.0 * (qx * qy - qw * qz)
        r02 = 2.0 * (qx * qz + qw * qy)
        r10 = 2.0 * (qx * qy + qw * qz)
        r11 = 1.0 - 2.0 * (qx * qx + qz * qz)
        r12 = 2.0 * (qy * qz - qw * qx)
        r20 = 2.0 * (qx * qz - qw * qy)
        r21 = 2.0 * (qy * qz + qw * qx)
        r22 = 1.0 - 2.0 * (qx * qx + qy * qy)
        out = np.empty_like(x)
        out[0] = r00 * vu + r01 * vv + r02 * vw
        out[1] = r10 * vu + r11 * vv + r12 * vw
        out[2] = r20 * vu + r21 * vv + r22 * vw
        out[3] = 0.5 * (-qx * wp - qy * wq - qz * wr)
        out[4] = 0.5 * (qw * wp + qy * wr - qz * wq)
        out[5] = 0.5 * (qw * wq - qx * wr + qz * wp)
        out[6] = 0.5 * (qw * wr + qx * wq - qy * wp)
        current_body = None
        if current is not None:
            cx, cy, cz = current
            current_body = np.array([r00 * cx + r10 * cy + r20 * cz, r01 * cx + r11 * cy + r21 * cz,
                                     r02 * cx + r12 * cy + r22 * cz])  # fmt: skip
        self.body_acceleration((r20, r21, r22), x[7:13], u, out[7:13], current_body)  # type: ignore[arg-type]
        return out

    def step(self, x: Array, u: Array, h: float, current: Array | None = None) -> Array:
        """One classic RK4 step of h [s] under u (and the world current, if any) held, the
        quaternions normalised; NonFiniteStateError naming the vehicles whose state is not finite."""
        k1 = self.derivative(x, u, current)
        k2 = self.derivative(x + 0.5 * h * k1, u, current)
        k3 = self.derivative(x + 0.5 * h * k2, u, current)
        k4 = self.derivative(x + h * k3, u, current)
        y = x + (h / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)
        norm = np.sqrt(np.sum(y[3:7] ** 2, axis=0))
        bad = ~np.isfinite(norm + y.sum(axis=0)) | (norm == 0.0)
        if bad.any():
            raise NonFiniteStateError(f"integration step of {h} s gave a non-finite state for vehicles "
                                      f"{np.flatnonzero(bad).tolist()}")  # fmt: skip
        y[3:7] /= norm
        return y

    @staticmethod
    def initial_state(etas: Array, nus: Array) -> Array:
        """(13, N) states from eta (N, 6) [m, rad] and nu (N, 6) [m/s, rad/s]."""
        etas, nus = np.atleast_2d(etas), np.atleast_2d(nus)
        quaternions = np.array([quaternion_from_euler(*eta[3:]) for eta in etas])
        return np.concatenate([etas[:, :3].T, quaternions.T, nus.T])

    @staticmethod
    def etas(x: Array) -> Array:
        """(6, N) [x, y, z, roll, pitch, yaw] of the states x (13, N) (ZYX Euler, as
        kinematics.euler_from_quaternion)."""
        return np.concatenate([x[:3], euler_angles(x[3:7])])


def euler_angles(q: Array) -> Array:
    """(3, N) ZYX Euler angles [phi, theta, psi] of unit quaternions q (4, N) = [w, x, y, z]."""
    w, x, y, z = q
    return np.array([
        np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y)),
        np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0)),
        np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)),
    ])  # fmt: skip
