"""Fixed-step integration of the MAARCO dynamics with the attitude as a unit quaternion.

State: position p in `odom` [m], quaternion q = [w, x, y, z] (body to world), nu in `base_link`.
    p_dot = R(q) v,   q_dot = 1/2 q (x) [0, omega],   nu_dot = VehicleModel.body_acceleration
Classic RK4 with the input held over the step (zero-order hold of u), the quaternion normalised
after each step. A step that would give a non-finite state raises NonFiniteStateError instead.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np

from maarco_sim.model.dynamics import VehicleModel
from maarco_sim.model.kinematics import Array, euler_from_quaternion, quaternion_from_euler

DEFAULT_STEP = 0.005  # [s]: within 2e-7 of a 1 ms step spinning under full thrust (make bench)


class NonFiniteStateError(ArithmeticError):
    """An integration step produced NaN or infinity; the state was left as it was."""


@dataclasses.dataclass
class VehicleState:
    """Pose and velocity: position [m] in `odom`, quaternion [w, x, y, z], nu in `base_link`."""

    position: Array
    quaternion: Array
    velocity: Array  # nu = [u, v, w, p, q, r] [m/s, rad/s]

    @classmethod
    def from_pose(cls, eta: Array | list[float], nu: Array | list[float] | None = None) -> VehicleState:
        """A state from eta = [x, y, z, roll, pitch, yaw] and optionally nu (zero by default)."""
        eta = np.asarray(eta, dtype=float)
        if eta.shape != (6,) or not np.all(np.isfinite(eta)):
            raise ValueError(f"eta must be 6 finite values, got {eta!r}")
        velocity = np.zeros(6) if nu is None else np.asarray(nu, dtype=float)
        if velocity.shape != (6,) or not np.all(np.isfinite(velocity)):
            raise ValueError(f"nu must be 6 finite values, got {velocity!r}")
        return cls(eta[:3].copy(), quaternion_from_euler(*eta[3:]), velocity.copy())

    def eta(self) -> Array:
        """[x, y, z, roll, pitch, yaw] [m, rad] (ZYX Euler of the quaternion)."""
        return np.concatenate([self.position, euler_from_quaternion(self.quaternion)])

    def as_list(self) -> list[float]:
        return [*self.position.tolist(), *self.quaternion.tolist(), *self.velocity.tolist()]

    @classmethod
    def from_list(cls, x: list[float]) -> VehicleState:
        return cls(np.array(x[:3]), np.array(x[3:7]), np.array(x[7:13]))  # (water fills may follow)


def rk4_step(derivative: Callable[[list[float]], list[float]], x: list[float], h: float, u: list[float]) -> list[float]:
    """One classic RK4 step of h [s] of the state list x = [p, q, nu, ...] (the quaternion at 3:7
    normalised after it) under the input u held; NonFiniteStateError if the result is not finite."""
    half = 0.5 * h
    k1 = derivative(x)
    k2 = derivative([xi + half * ki for xi, ki in zip(x, k1, strict=True)])
    k3 = derivative([xi + half * ki for xi, ki in zip(x, k2, strict=True)])
    k4 = derivative([xi + h * ki for xi, ki in zip(x, k3, strict=True)])
    h6 = h / 6.0
    y = [xi + h6 * (a + 2.0 * (b + c) + d) for xi, a, b, c, d in zip(x, k1, k2, k3, k4, strict=True)]
    norm = math.sqrt(y[3] * y[3] + y[4] * y[4] + y[5] * y[5] + y[6] * y[6])
    if not math.isfinite(norm + sum(y)) or norm == 0.0:
        raise NonFiniteStateError(f"integration step of {h} s gave a non-finite state from x={x} under u={u}")
    y[3:7] = [qi / norm for qi in y[3:7]]
    return y


class Integrator:
    """RK4 of one VehicleModel with a fixed step `dt` [s]."""

    def __init__(self, model: VehicleModel, dt: float = DEFAULT_STEP) -> None:
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt must be a positive number of seconds, got {dt!r}")
        self.model = model
        self.dt = dt

    def derivative(self, x: list[float], u: list[float]) -> list[float]:
        """d/dt of the 13-element state list [p, q, nu] under the input u [N]."""
        _, _, _, qw, qx, qy, qz, vu, vv, vw, wp, wq, wr = x
        # Rows of R(q) (body to world); its third row is e = R^T z, world up in body axes.
        r00 = 1.0 - 2.0 * (qy * qy + qz * qz)
        r01 = 2.0 * (qx * qy - qw * qz)
        r02 = 2.0 * (qx * qz + qw * qy)
        r10 = 2.0 * (qx * qy + qw * qz)
        r11 = 1.0 - 2.0 * (qx * qx + qz * qz)
        r12 = 2.0 * (qy * qz - qw * qx)
        r20 = 2.0 * (qx * qz - qw * qy)
        r21 = 2.0 * (qy * qz + qw * qx)
        r22 = 1.0 - 2.0 * (qx * qx + qy * qy)
        nu_dot = self.model.body_acceleration((r20, r21, r22), x[7:], u)
        return [
            r00 * vu + r01 * vv + r02 * vw,
            r10 * vu + r11 * vv + r12 * vw,
            r20 * vu + r21 * vv + r22 * vw,
            0.5 * (-qx * wp - qy * wq - qz * wr),
            0.5 * (qw * wp + qy * wr - qz * wq),
            0.5 * (qw * wq - qx * wr + qz * wp),
            0.5 * (qw * wr + qx * wq - qy * wp),
            *nu_dot,
        ]

    def step_list(self, x: list[float], u: list[float], dt: float | None = None) -> list[float]:
        """One RK4 step of the state list x under u held constant; raises on a non-finite result."""
        return rk4_step(lambda y: self.derivative(y, u), x, self.dt if dt is None else dt, u)

    def step(self, state: VehicleState, u: Array | list[float], duration: float | None = None) -> VehicleState:
        """The state after `duration` [s] (default one step dt) under u held; a whole number of
        steps of at most dt each. `state` is not modified."""
        u_list = np.asarray(u, dtype=float).tolist()
        if len(u_list) != 4 or not all(math.isfinite(v) for v in u_list):
            raise NonFiniteStateError(f"input u must be 4 finite values [N], got {u_list}")
        total = self.dt if duration is None else duration
        steps = max(1, math.ceil(total / self.dt - 1e-9))
        h = total / steps
        x = state.as_list()
        for _ in range(steps):
            x = self.step_list(x, u_list, h)
        return VehicleState.from_list(x)
