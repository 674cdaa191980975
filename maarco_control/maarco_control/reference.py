"""Reference trajectory eta_d(t) from time-stamped poses (what a nav_msgs/Path carries).

A not-a-knot cubic spline per DOF through the samples (C2, exact at the samples), with roll and yaw
unwrapped first; the first pose is held before the start and the last after the end (zero rates).
Poses are in world `odom`: position [m] and a unit quaternion [w, x, y, z] (body to world).
"""

from __future__ import annotations

import bisect
from collections.abc import Sequence

import numpy as np

from maarco_control.spline import not_a_knot_coefficients
from maarco_sim.model.kinematics import Array, euler_from_quaternion

QUATERNION_NORM_TOLERANCE = 1e-3


class InvalidReferenceError(ValueError):
    """The samples do not make a valid reference trajectory (the reason is the message)."""


class Reference:
    """eta_d, eta_d_dot, eta_d_ddot at any time t [s] (same clock as the sample stamps)."""

    def __init__(self, times: Sequence[float] | Array, etas: Array) -> None:
        """From stamps t_k [s] and poses eta_k = [x, y, z, roll, pitch, yaw] (N x 6, unwrapped)."""
        self.times = np.asarray(times, dtype=float)
        self.etas = np.asarray(etas, dtype=float)
        self._breaks = self.times.tolist()
        # The cubic's coefficients (c3, c2, c1, c0) per segment and DOF, (4, N-1, 6); each segment's
        # as plain floats once it is first sampled (a long Path has many that are never used).
        self._coefficients = not_a_knot_coefficients(self.times, self.etas) if len(self.times) >= 2 else None
        self._segments: dict[int, list[list[float]]] = {}

    @classmethod
    def from_poses(cls, times: Sequence[float] | Array, positions: Array, quaternions: Array) -> Reference:
        """Validated reference from stamps [s], positions (N x 3) [m], quaternions (N x 4) [w,x,y,z].

        Raises InvalidReferenceError when empty, stamps not strictly increasing, values not finite, or a
        quaternion not of unit norm.
        """
        t = np.asarray(times, dtype=float)
        p = np.asarray(positions, dtype=float).reshape(-1, 3)
        q = np.asarray(quaternions, dtype=float).reshape(-1, 4)
        if len(t) == 0:
            raise InvalidReferenceError("the path has no poses")
        if not (len(t) == len(p) == len(q)):
            raise InvalidReferenceError(f"{len(t)} stamps for {len(p)} positions and {len(q)} orientations")
        for name, values in (("stamp", t), ("position", p), ("orientation", q)):
            bad = np.flatnonzero(~np.all(np.isfinite(values.reshape(len(t), -1)), axis=1))
            if bad.size:
                raise InvalidReferenceError(f"pose {bad[0]}: {name} is not finite")
        steps = np.diff(t)
        if np.any(steps <= 0.0):
            k = int(np.flatnonzero(steps <= 0.0)[0])
            raise InvalidReferenceError(f"stamps not strictly increasing at pose {k + 1} ({t[k + 1]} s after {t[k]} s)")
        norms = np.linalg.norm(q, axis=1)
        off = np.flatnonzero(np.abs(norms - 1.0) > QUATERNION_NORM_TOLERANCE)
        if off.size:
            raise InvalidReferenceError(f"pose {off[0]}: orientation quaternion has norm {norms[off[0]]:.6g}, not 1")
        etas = np.empty((len(t), 6))
        etas[:, :3] = p
        etas[:, 3:] = [euler_from_quaternion(qk) for qk in q]
        etas[:, 3] = np.unwrap(etas[:, 3])
        etas[:, 5] = np.unwrap(etas[:, 5])
        return cls(t, etas)

    @classmethod
    def hold(cls, eta: Array, time: float = 0.0) -> Reference:
        """A reference that keeps one pose at all times (station keeping)."""
        return cls([time], np.asarray(eta, dtype=float).reshape(1, 6))

    @property
    def start_time(self) -> float:
        return float(self.times[0])

    @property
    def end_time(self) -> float:
        return float(self.times[-1])

    def sample(self, t: float) -> tuple[Array, Array, Array]:
        """(eta_d, eta_d_dot, eta_d_ddot) at time t [s]: [m, rad], per s, per s^2."""
        breaks = self._breaks
        if len(breaks) < 2 or t <= breaks[0]:
            return self.etas[0].copy(), np.zeros(6), np.zeros(6)
        if t >= breaks[-1]:
            return self.etas[-1].copy(), np.zeros(6), np.zeros(6)
        k = bisect.bisect_right(breaks, t) - 1
        dt = t - breaks[k]
        segment = self._segments.get(k)
        if segment is None:
            assert self._coefficients is not None
            segment = self._segments[k] = self._coefficients[:, k, :].T.tolist()
        position = [((c3 * dt + c2) * dt + c1) * dt + c0 for c3, c2, c1, c0 in segment]
        velocity = [(3.0 * c3 * dt + 2.0 * c2) * dt + c1 for c3, c2, c1, _ in segment]
        acceleration = [6.0 * c3 * dt + 2.0 * c2 for c3, c2, _, _ in segment]
        return np.array(position), np.array(velocity), np.array(acceleration)
