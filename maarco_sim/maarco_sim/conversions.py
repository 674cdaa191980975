"""The simulator's state as the messages sim_node publishes (serialized, `maarco_ros.wire`), for
the node and for headless runs alike."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import NamedTuple

from maarco_ros.ros_time import Stamp, to_ros_time
from maarco_ros.wire import Transform, encode_clock, encode_drive_state, encode_odometry, encode_tf_message

from maarco_sim.frames import DEFAULT_FRAMES, FrameNames, static_transforms
from maarco_sim.simulator import Simulator


class StepMessages(NamedTuple):
    """What one step publishes, in the order it publishes them (the odometry first: the controller
    answers it; the clock last)."""

    odom: bytes  # nav_msgs/Odometry
    drive_state: bytes  # maarco_msgs/DriveState
    tf: bytes | None  # tf2_msgs/TFMessage with world -> body, or None when /tf is off
    clock: bytes  # rosgraph_msgs/Clock


def serialized_state(sim: Simulator, frames: FrameNames = DEFAULT_FRAMES, publish_tf: bool = True) -> StepMessages:
    """Odometry (pose in the world frame, twist in the body frame), DriveState, the ground-truth
    world -> body transform and the Clock of the current step, stamped with the sim time."""
    stamp = to_ros_time(sim.time_ns)
    state = sim.state
    w, x, y, z = state.quaternion.tolist()
    position = state.position.tolist()
    odom = encode_odometry(stamp, frames.world, frames.body, position, (x, y, z, w), state.velocity.tolist())
    drive = encode_drive_state(stamp, frames.body, sim.applied, sim.saturated, sim.timed_out, sim.rejected_commands)
    tf = (
        encode_tf_message([Transform(stamp, frames.world, frames.body, position, (x, y, z, w))]) if publish_tf else None
    )
    return StepMessages(odom, drive, tf, encode_clock(stamp))


def serialized_static_tf(
    stamp: Stamp, d_hd: float, mounts: Mapping[str, Sequence[float]], frames: FrameNames = DEFAULT_FRAMES
) -> bytes:
    """The one latched /tf_static message: every static transform of `maarco_sim.frames`."""
    return encode_tf_message(
        [
            Transform(stamp, t.parent, t.child, t.translation, t.rotation_xyzw)
            for t in static_transforms(d_hd, mounts, frames)
        ]
    )
