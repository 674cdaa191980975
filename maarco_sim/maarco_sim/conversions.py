"""The simulator's state as the messages sim_node publishes (serialized, `maarco_ros.wire`), for
the node and for headless runs alike."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from maarco_ros import names
from maarco_ros.ros_time import Stamp, to_ros_time
from maarco_ros.wire import (
    GroundFields,
    Transform,
    encode_drive_state,
    encode_odometry,
    encode_stamped,
    encode_tf_message,
)
from maarco_sim.frames import DEFAULT_FRAMES, FrameNames, static_transforms
from maarco_sim.sensors import Reading
from maarco_sim.simulator import Simulator

# Each sensor stream: its topic (relative), message type, and whether its frame is the sensor's own
# (else the world frame).
SENSOR_TOPICS: dict[str, tuple[str, str, bool]] = {
    "imu": (names.IMU, "sensor_msgs/msg/Imu", True),
    "pressure": (names.PRESSURE, "sensor_msgs/msg/FluidPressure", True),
    "depth": (names.DEPTH, "geometry_msgs/msg/PoseWithCovarianceStamped", False),
    "dvl": (names.DVL, "geometry_msgs/msg/TwistWithCovarianceStamped", True),
    "gps": (names.GPS, "sensor_msgs/msg/NavSatFix", True),
    "altimeter": (names.ALTIMETER, "sensor_msgs/msg/Range", True),
    "ice_range": (names.ICE_RANGE, "sensor_msgs/msg/Range", True),
}


def ground_fields(sim: Simulator) -> GroundFields:
    """DriveState's fields of the drives' commands' kind and of the ground (docs/terrain.md)."""
    contact = sim.ground_contact
    rates = sim.rate_command is not None
    return (
        (rates, rates),
        contact.contact,
        contact.load,
        contact.sinkage,
        contact.slip,
        contact.torque,
        contact.belly_load,
        int(sim.medium(contact)),
    )


def serialized_odometry(sim: Simulator, frames: FrameNames = DEFAULT_FRAMES) -> bytes:
    """nav_msgs/Odometry of the current step (pose in the world frame, twist in the body frame),
    stamped with the sim time: what the controller answers, so sim_node sends it first."""
    state = sim.state
    w, x, y, z = state.quaternion.tolist()
    return encode_odometry(
        to_ros_time(sim.time_ns),
        frames.world,
        frames.body,
        state.position.tolist(),
        (x, y, z, w),
        state.velocity.tolist(),
    )


def serialized_drive_state(sim: Simulator, frames: FrameNames = DEFAULT_FRAMES) -> bytes:
    """maarco_msgs/DriveState of the current step: the drives, their faults, water and ground."""
    f = sim.faults
    faults = (f.thrust_efficiency, f.drive_stopped, f.ballast_stuck, f.ballast_leak)
    return encode_drive_state(
        to_ros_time(sim.time_ns),
        frames.body,
        sim.applied,
        sim.saturated,
        sim.timed_out,
        sim.rejected_commands,
        faults,
        sim.fills,
        sim.screw_rates,
        ground_fields(sim),
    )


def serialized_tf(sim: Simulator, frames: FrameNames = DEFAULT_FRAMES) -> bytes:
    """tf2_msgs/TFMessage with the ground-truth world -> body transform of the current step."""
    state = sim.state
    w, x, y, z = state.quaternion.tolist()
    transform = Transform(to_ros_time(sim.time_ns), frames.world, frames.body, state.position.tolist(), (x, y, z, w))
    return encode_tf_message([transform])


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


def serialized_readings(
    readings: Sequence[Reading], frames: FrameNames = DEFAULT_FRAMES
) -> list[tuple[str, int, bytes]]:
    """(relative topic, sim time [ns], serialized message) of each sensor reading."""
    out = []
    for reading in readings:
        topic, msgtype, own_frame = SENSOR_TOPICS[reading.sensor]
        frame = frames.sensor(reading.sensor) if own_frame else frames.world
        out.append(
            (topic, reading.time_ns, encode_stamped(msgtype, to_ros_time(reading.time_ns), frame, reading.values))
        )
    return out
