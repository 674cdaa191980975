"""The simulator's state as the messages sim_node publishes (serialized, `maarco_ros.wire`), for
the node and for headless runs alike."""

from __future__ import annotations

from maarco_ros import names
from maarco_ros.ros_time import to_ros_time
from maarco_ros.wire import encode_clock, encode_drive_state, encode_odometry

from maarco_sim.simulator import Simulator


def serialized_state(
    sim: Simulator, world_frame: str = names.WORLD_FRAME, body_frame: str = names.BODY_FRAME
) -> tuple[bytes, bytes, bytes]:
    """Odometry (pose in the world frame, twist in the body frame), DriveState and Clock of the
    current step, stamped with the sim time."""
    stamp = to_ros_time(sim.time_ns)
    state = sim.state
    w, x, y, z = state.quaternion.tolist()
    odom = encode_odometry(stamp, world_frame, body_frame, state.position.tolist(), (x, y, z, w),
                           state.velocity.tolist())  # fmt: skip
    drive = encode_drive_state(stamp, body_frame, sim.applied, sim.saturated, sim.timed_out, sim.rejected_commands)
    return odom, drive, encode_clock(stamp)
