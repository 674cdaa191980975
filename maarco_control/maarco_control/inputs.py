"""The checks of the controller's direct inputs (ROS-free): a goal pose, a velocity, a wrench.

Each takes a message's fields as plain values and returns what the tracker needs, or raises
`InvalidInputError` naming the problem (the node logs it and keeps the previous command).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from maarco_control.reference import QUATERNION_NORM_TOLERANCE
from maarco_control.velocity_reference import BodyVelocity
from maarco_sim.model.kinematics import Array, euler_from_quaternion


class InvalidInputError(ValueError):
    """A goal, velocity or wrench command that cannot be followed (the reason is the message)."""


def _finite(name: str, values: Sequence[float]) -> None:
    if not all(math.isfinite(v) for v in values):
        raise InvalidInputError(f"{name} is not finite: {list(values)}")


def goal_pose(frame_id: str, position: Sequence[float], quaternion_xyzw: Sequence[float], world_frame: str) -> Array:
    """The goal [x, y, z, roll, pitch, yaw] [m, rad] of a geometry_msgs/PoseStamped in world_frame."""
    if frame_id != world_frame:
        raise InvalidInputError(f"frame_id is {frame_id!r}, expected {world_frame!r}")
    _finite("position", position)
    _finite("orientation", quaternion_xyzw)
    x, y, z, w = quaternion_xyzw
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if abs(norm - 1.0) > QUATERNION_NORM_TOLERANCE:
        raise InvalidInputError(f"orientation quaternion has norm {norm:.6g}, not 1")
    return np.array([*position, *euler_from_quaternion([w, x, y, z])])


def body_velocity(
    linear: Sequence[float], angular: Sequence[float], max_speed: float, max_angular_rate: float
) -> tuple[BodyVelocity, list[str]]:
    """The velocity command of a geometry_msgs/Twist (body FLU) and notes of what was changed: the
    components that are not actuated (linear.y, angular.x, angular.y) are ignored, and surge, heave
    and yaw rate are clipped to max_speed [m/s] and max_angular_rate [rad/s]."""
    _finite("linear", linear)
    _finite("angular", angular)
    notes = []
    ignored = [
        name
        for name, value in (("linear.y", linear[1]), ("angular.x", angular[0]), ("angular.y", angular[1]))
        if value != 0.0
    ]
    if ignored:
        notes.append(f"{', '.join(ignored)} ignored (sway, roll and pitch rates are not commanded)")

    def clip(name: str, value: float, limit: float) -> float:
        if abs(value) > limit:
            notes.append(f"{name} {value:g} clipped to {math.copysign(limit, value):g}")
            return math.copysign(limit, value)
        return value

    velocity = BodyVelocity(
        surge=clip("linear.x", linear[0], max_speed),
        heave=clip("linear.z", linear[2], max_speed),
        yaw_rate=clip("angular.z", angular[2], max_angular_rate),
    )
    return velocity, notes


def body_wrench(frame_id: str, force: Sequence[float], torque: Sequence[float], body_frame: str) -> Array:
    """The wrench [X, Y, Z, K, M, N] [N, N m] of a geometry_msgs/WrenchStamped in body_frame (an
    empty frame_id is taken as the body frame)."""
    if frame_id not in ("", body_frame):
        raise InvalidInputError(f"frame_id is {frame_id!r}, expected {body_frame!r}")
    _finite("force", force)
    _finite("torque", torque)
    return np.array([*force, *torque], dtype=float)
