"""controller_node: the MAARCO tracking controller as a ROS 2 node.

Subscribes  odom       (nav_msgs/Odometry)
            reference  (nav_msgs/Path, reliable + transient-local: a late controller still gets it)
Publishes   drive_cmd  (maarco_msgs/DriveCommand, stamped with the odometry it answers)
            tracking   (maarco_msgs/TrackingStatus)

Runs on sim time (use_sim_time) at control_rate: it answers odometry whose stamp is at least one
control period after the last one answered (in lockstep, every odometry message, once). Until a
reference comes it holds station, or with `wait_for_reference` answers nothing: the latest
odometry is then answered as soon as the reference arrives (a scenario run starts on its reference
even if the Path is delivered after the first odometry).
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np
from nav_msgs.msg import Odometry, Path
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from maarco_control.reference import Reference, ReferenceError
from maarco_control.tracker import ControlStep, Tracker
from maarco_msgs.msg import DriveCommand, TrackingStatus
from maarco_sim.model import VehicleModel
from maarco_sim.model.kinematics import euler_from_quaternion
from maarco_sim.node_runtime import PUBLISH_QOS, SUBSCRIBE_QOS, run_node
from maarco_sim.ros_params import declare_vehicle_parameters, from_ros_time
from maarco_sim.wire import (
    Stamp,
    TrackingFields,
    WireError,
    decode_odometry,
    encode_drive_command,
    encode_tracking_status,
)

LATCHED = QoSProfile(
    depth=1,
    history=HistoryPolicy.KEEP_LAST,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
WORLD_FRAME = "odom"


class ControllerNode(Node):
    def __init__(self) -> None:
        super().__init__("controller_node")
        model = VehicleModel(declare_vehicle_parameters(self))
        rate = self.declare_parameter("control_rate", 50.0).value
        if not rate > 0:
            raise ValueError(f"control_rate: {rate!r} is invalid; it must be > 0 Hz")
        self.period_ns = round(1e9 / rate)
        lambda_gain = self.declare_parameter("lambda_gain", [1.0] * 6).value
        k_gain = self.declare_parameter("k_gain", [10.0, 10.0, 10.0, 1.0, 1.0, 1.0]).value
        self.odom_timeout = self.declare_parameter("odom_timeout", 1.0).value
        self.wait_for_reference = bool(self.declare_parameter("wait_for_reference", False).value)
        self.unanswered: bytes | None = None  # the latest odometry while waiting for a reference
        self.tracker = Tracker(model, np.asarray(lambda_gain), np.asarray(k_gain))
        self.cmd_pub = self.create_publisher(DriveCommand, "drive_cmd", PUBLISH_QOS)
        self.status_pub = self.create_publisher(TrackingStatus, "tracking", PUBLISH_QOS)
        # Odometry in, commands and status out, go serialized (raw): see maarco_sim.wire for why.
        self.create_subscription(Odometry, "odom", self.on_odometry, SUBSCRIBE_QOS, raw=True)
        self.create_subscription(Path, "reference", self.on_reference, LATCHED)
        self.last_answered_ns: int | None = None
        self.last_odom_wall = time.monotonic()
        self.odom_lost = False
        self.create_timer(0.25, self.on_watchdog, clock=Clock(clock_type=ClockType.STEADY_TIME))  # wall time
        self.get_logger().info(f"controller at {rate} Hz, waiting for odometry and a reference Path")

    def on_reference(self, msg: Path) -> None:
        try:
            reference = reference_from_path(msg)
        except ReferenceError as error:
            self.get_logger().warn(f"rejected reference Path: {error}; keeping the previous reference")
            return
        self.tracker.set_reference(reference)
        self.get_logger().info(
            f"new reference: {len(msg.poses)} poses from t = {reference.start_time:.3f} s to {reference.end_time:.3f} s"
        )
        if self.unanswered is not None:
            data, self.unanswered = self.unanswered, None
            self.on_odometry(data)

    def on_odometry(self, data: bytes) -> None:
        if self.wait_for_reference and not self.tracker.has_reference:
            self.unanswered = data
            return
        try:
            msg = decode_odometry(data)
        except WireError as error:
            self.get_logger().warn(f"rejected odometry: {error}", throttle_duration_sec=1.0)
            return
        stamp_ns = from_ros_time(*msg.stamp)
        self.last_odom_wall = time.monotonic()
        if self.odom_lost:
            self.odom_lost = False
            self.get_logger().info("odometry is back: commanding again")
        last = self.last_answered_ns
        if last is not None and stamp_ns != last and stamp_ns - last < self.period_ns * 0.999:
            return  # not yet due at control_rate (the same stamp again is answered: a re-published step)
        x, y, z, w = msg.orientation_xyzw
        eta = np.array([*msg.position, *euler_from_quaternion([w, x, y, z])])
        nu = np.array(msg.twist)
        if not (np.all(np.isfinite(eta)) and np.all(np.isfinite(nu))):
            self.get_logger().warn("ignored odometry with non-finite values", throttle_duration_sec=1.0)
            return
        step = self.tracker.update(stamp_ns * 1e-9, eta, nu)
        if not np.all(np.isfinite(step.u)):
            self.get_logger().error("control law gave non-finite commands; not commanding", throttle_duration_sec=1.0)
            return
        self.last_answered_ns = stamp_ns
        command, status = serialized_outputs(msg.stamp, step, self.tracker)
        self.cmd_pub.publish(command)
        self.status_pub.publish(status)

    def on_watchdog(self) -> None:
        if not self.odom_lost and time.monotonic() - self.last_odom_wall > self.odom_timeout:
            self.odom_lost = True
            self.get_logger().warn(f"no odometry for {self.odom_timeout} s: not commanding until it returns")


def reference_from_path(msg: Path) -> Reference:
    """The reference trajectory a Path describes (each pose at its stamp); ReferenceError if invalid."""
    if msg.header.frame_id != WORLD_FRAME:
        raise ReferenceError(f"frame_id is {msg.header.frame_id!r}, expected {WORLD_FRAME!r}")
    times = [from_ros_time(p.header.stamp.sec, p.header.stamp.nanosec) * 1e-9 for p in msg.poses]
    positions = np.array([[p.pose.position.x, p.pose.position.y, p.pose.position.z] for p in msg.poses])
    quaternions = np.array(
        [[p.pose.orientation.w, p.pose.orientation.x, p.pose.orientation.y, p.pose.orientation.z] for p in msg.poses]
    )
    return Reference.from_poses(times, positions, quaternions)


def serialized_outputs(stamp: Stamp, step: ControlStep, tracker: Tracker) -> tuple[bytes, bytes]:
    """The cycle's DriveCommand (in `base_link`) and TrackingStatus (in `odom`), stamped with the
    odometry they answer (sec, nanosec), serialized (maarco_sim.wire)."""
    command = encode_drive_command(stamp, "base_link", step.u.tolist())
    return command, encode_tracking_status(stamp, WORLD_FRAME, tracking_fields(step, tracker))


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


def main(argv: list[str] | None = None) -> int:
    return run_node(ControllerNode, argv)


if __name__ == "__main__":
    sys.exit(main())
