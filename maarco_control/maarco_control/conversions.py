"""Between the controller's library types and its messages, for the node and for headless runs
alike: a nav_msgs/Path to a `Reference` and a goal's plan to a Path, a `ControlStep` to
DriveCommand and TrackingStatus."""

from __future__ import annotations

import math

import numpy as np

from maarco_control.goal_planner import GoalPlan
from maarco_control.reference import InvalidReferenceError, Reference
from maarco_control.tracker import ControlStep, Tracker
from maarco_ros import names
from maarco_ros.ros_time import Stamp
from maarco_ros.wire import (
    PathPoses,
    TrackingFields,
    decode_path,
    encode_drive_command,
    encode_drive_rate_command,
    encode_path,
    encode_stamped,
    encode_tracking_status,
)


def reference_from_path_bytes(data: bytes, world_frame: str = names.WORLD_FRAME) -> tuple[Reference, PathPoses]:
    """The reference a serialized nav_msgs/Path describes, and its poses; InvalidReferenceError or
    WireError when it is not valid. The floats are those of the Path's own fields."""
    poses = decode_path(data)
    if poses.frame_id != world_frame:
        raise InvalidReferenceError(f"frame_id is {poses.frame_id!r}, expected {world_frame!r}")
    times = [stamp * 1e-9 for stamp in poses.stamps_ns]
    reference = Reference.from_poses(
        times, np.array(poses.positions).reshape(-1, 3), np.array(poses.quaternions_wxyz).reshape(-1, 4)
    )
    return reference, poses


def plan_path_bytes(plan: GoalPlan, world_frame: str = names.WORLD_FRAME) -> tuple[bytes, Reference, PathPoses]:
    """A goal's plan as a serialized nav_msgs/Path (stamps rounded to the nanosecond), and the
    reference and poses that Path gives: what is followed is exactly what is published and recorded."""
    poses = PathPoses(
        world_frame,
        [round(t * 1e9) for t in plan.times.tolist()],
        [(x, y, z) for x, y, z in plan.positions.tolist()],
        [(w, x, y, z) for w, x, y, z in plan.quaternions.tolist()],
    )
    data = encode_path(poses)
    reference, decoded = reference_from_path_bytes(data, world_frame)
    return data, reference, decoded


MAX_MARKER_POINTS = 2000  # a long Path is drawn with every n-th pose


def marker_points(positions: list[tuple[float, float, float]]) -> list[tuple[float, float, float]]:
    """At most about MAX_MARKER_POINTS of a Path's positions, the last one always."""
    step = max(1, len(positions) // MAX_MARKER_POINTS)
    return [*positions[::step], positions[-1]] if positions else []


def serialized_command(stamp: Stamp, step: ControlStep, body_frame: str = names.BODY_FRAME) -> bytes:
    """The cycle's command in the body frame, stamped with the odometry it answers: a DriveCommand,
    or a DriveRateCommand where step.rate_command is not None (on the ground)."""
    rates = step.rate_command
    if rates is not None:
        return encode_drive_rate_command(stamp, body_frame, rates)
    return encode_drive_command(stamp, body_frame, step.u.tolist())


def serialized_status(stamp: Stamp, step: ControlStep, tracker: Tracker, world_frame: str = names.WORLD_FRAME) -> bytes:
    """The cycle's TrackingStatus in the world frame, stamped like its command."""
    return encode_tracking_status(stamp, world_frame, tracking_fields(step, tracker))


def serialized_mass_command(stamp: Stamp, step: ControlStep, body_frame: str = names.BODY_FRAME) -> bytes:
    """The cycle's SlidingMassCommand (its set-point along body x [m]), stamped like the drive command."""
    return encode_stamped("maarco_msgs/msg/SlidingMassCommand", stamp, body_frame, (step.mass_command,))


def tracking_fields(step: ControlStep, tracker: Tracker) -> TrackingFields:
    """What the controller saw and asked for in this cycle (maarco_msgs/TrackingStatus)."""
    eta_d, eta_d_dot, _ = step.desired
    law, allocation = step.law, step.allocation
    land = tracker.land if step.land is not None else None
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
        mode=int(step.mode),
        sliding_mass_command=allocation.mass_command,
        sliding_mass_saturated=allocation.mass_saturated,
        land_mode=int(step.land_mode),
        medium=int(step.medium),
        rate_command=step.land.rates.tolist() if step.land is not None else (0.0, 0.0),
        slip_estimate=1.0 - land.response.advance / land.lead if land is not None else 0.0,
        difference_response=(land.response.sideways, land.response.turn) if land is not None else (0.0, 0.0),
    )
