"""Between the controller's library types and its messages, for the node and for headless runs
alike: a nav_msgs/Path to a `Reference`, a `ControlStep` to DriveCommand and TrackingStatus."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from maarco_ros import names
from maarco_ros.ros_time import Stamp, from_ros_time
from maarco_ros.wire import TrackingFields, encode_drive_command, encode_tracking_status

from maarco_control.reference import InvalidReferenceError, Reference
from maarco_control.tracker import ControlStep, Tracker


def reference_from_path(msg: Any, world_frame: str = names.WORLD_FRAME) -> Reference:
    """The reference trajectory a nav_msgs/Path describes (each pose at its stamp);
    InvalidReferenceError when it is not valid."""
    if msg.header.frame_id != world_frame:
        raise InvalidReferenceError(f"frame_id is {msg.header.frame_id!r}, expected {world_frame!r}")
    times = [from_ros_time(p.header.stamp.sec, p.header.stamp.nanosec) * 1e-9 for p in msg.poses]
    positions = np.array([[p.pose.position.x, p.pose.position.y, p.pose.position.z] for p in msg.poses])
    quaternions = np.array(
        [[p.pose.orientation.w, p.pose.orientation.x, p.pose.orientation.y, p.pose.orientation.z] for p in msg.poses]
    )
    return Reference.from_poses(times, positions, quaternions)


MAX_MARKER_POINTS = 2000  # a long Path is drawn with every n-th pose


def reference_markers(msg: Any) -> Any:
    """The Path as a line-strip MarkerArray (visualization_msgs) in its own frame."""
    from maarco_sim.markers import reference_marker

    step = max(1, len(msg.poses) // MAX_MARKER_POINTS)
    chosen = [*msg.poses[::step], msg.poses[-1]] if msg.poses else []
    points = [(p.pose.position.x, p.pose.position.y, p.pose.position.z) for p in chosen]
    stamp = (msg.header.stamp.sec, msg.header.stamp.nanosec)
    return reference_marker(stamp, msg.header.frame_id, points)


def serialized_outputs(
    stamp: Stamp, step: ControlStep, tracker: Tracker, world_frame: str = names.WORLD_FRAME,
    body_frame: str = names.BODY_FRAME,
) -> tuple[bytes, bytes]:  # fmt: skip
    """The cycle's DriveCommand (in the body frame) and TrackingStatus (in the world frame),
    stamped with the odometry they answer."""
    command = encode_drive_command(stamp, body_frame, step.u.tolist())
    return command, encode_tracking_status(stamp, world_frame, tracking_fields(step, tracker))


def tracking_fields(step: ControlStep, tracker: Tracker) -> TrackingFields:
    """What the controller saw and asked for in this cycle (maarco_msgs/TrackingStatus)."""
    eta_d, eta_d_dot, _ = step.desired
    law, allocation = step.law, step.allocation
    error = law.error.tolist()
    reference = tracker.reference
    return TrackingFields(
        desired_pose=eta_d.tolist(),
        desired_velocity=eta_d_dot.tolist(),
        pose_error=error,
        position_error_norm=math.hypot(*error[:3]),
        heading_error=error[5],
        composite_error=law.composite_error.tolist(),
        commanded_wrench=law.tau.tolist(),
        realised_wrench=allocation.realised.tolist(),
        unrealised_wrench=allocation.unrealised.tolist(),
        drive_command=allocation.u.tolist(),
        saturated=allocation.saturated,
        allocation_singular=allocation.singular,
        has_reference=step.has_reference,
        reference_time=step.time - reference.start_time if reference is not None else 0.0,
    )
