"""controller_node: the MAARCO tracking controller as a ROS 2 node.

Subscribes  odom       (nav_msgs/Odometry)
            reference  (nav_msgs/Path, reliable + transient-local: a late controller still gets it)
Publishes   drive_cmd  (maarco_msgs/DriveCommand, stamped with the odometry it answers)
            tracking   (maarco_msgs/TrackingStatus)
            /diagnostics (diagnostic_msgs/DiagnosticArray, 1 Hz of sim time: maarco_control.health)
            reference_marker (visualization_msgs/MarkerArray, latched: the reference as a line strip)

Parameters: `maarco_control.parameters.CONTROLLER_NODE_PARAMETERS` (docs/parameters.md).
Runs on sim time (use_sim_time) at control_rate: it answers odometry whose stamp is at least one
control period after the last one answered (in lockstep, every odometry message, once). Until a
reference comes it holds station, or with `wait_for_reference` answers nothing: the latest
odometry is then answered as soon as the reference arrives (a scenario run starts on its reference
even if the Path is delivered after the first odometry).
"""

from __future__ import annotations

import sys
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry, Path
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from visualization_msgs.msg import MarkerArray

from maarco_control.conversions import marker_points, serialized_outputs
from maarco_control.health import ControllerHealth
from maarco_control.parameters import CONTROLLER_NODE_PARAMETERS
from maarco_control.reference_builder import ReferenceBuilder
from maarco_control.tracker import Tracker
from maarco_msgs.msg import DriveCommand, TrackingStatus
from maarco_ros import names, qos
from maarco_ros.diagnostics import diagnostic_array
from maarco_ros.parameters import DeclaredParameters
from maarco_ros.ros_time import from_ros_time, to_ros_time
from maarco_ros.runtime import run_node
from maarco_ros.wire import WireError, decode_odometry
from maarco_sim.markers import reference_marker
from maarco_sim.model import VehicleModel, VehicleParams
from maarco_sim.model.kinematics import euler_from_quaternion

WATCHDOG_PERIOD = 0.25  # wall [s]
REFERENCE_POLL = 0.01  # wall [s]: how often a reference the worker built is looked for


class ControllerNode(Node):
    def __init__(self, ros_args: list[str]) -> None:
        super().__init__("controller_node")
        p = DeclaredParameters(self, CONTROLLER_NODE_PARAMETERS, ros_args).values
        rate = p["control_rate"]
        self.period_ns = round(1e9 / rate)
        self.odom_timeout = p["odom_timeout"]
        self.wait_for_reference = p["wait_for_reference"]
        self.unanswered: bytes | None = None  # the latest odometry while waiting for a reference
        self.tracker = Tracker(VehicleModel(VehicleParams.from_mapping(p)), p["lambda_gain"], p["k_gain"])
        self.cmd_pub = self.create_publisher(DriveCommand, names.DRIVE_CMD, qos.PUBLISH)
        self.status_pub = self.create_publisher(TrackingStatus, names.TRACKING, qos.PUBLISH)
        self.health = ControllerHealth(self.tracker, p["position_error_warn"])
        self.diagnostics_pub = self.create_publisher(DiagnosticArray, names.DIAGNOSTICS, qos.PUBLISH)
        self.markers_pub = self.create_publisher(MarkerArray, names.REFERENCE_MARKER, qos.LATCHED)
        # Odometry in, commands and status out, go serialized (raw): see maarco_ros.wire for why.
        self.create_subscription(Odometry, names.ODOM, self.on_odometry, qos.SUBSCRIBE, raw=True)
        # A Path arrives serialized and is decoded and interpolated by a worker thread, off the
        # control loop (a 100,000-pose Path takes seconds); on_reference_poll installs the result.
        self.create_subscription(Path, names.REFERENCE, self.on_reference, qos.LATCHED, raw=True)
        self.reference_builder = ReferenceBuilder(names.WORLD_FRAME)
        self.create_timer(REFERENCE_POLL, self.on_reference_poll, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.last_answered_ns: int | None = None
        self.last_odom_wall: float | None = None  # the watchdog is armed by the first odometry
        self.odom_lost = False
        self.create_timer(WATCHDOG_PERIOD, self.on_watchdog, clock=Clock(clock_type=ClockType.STEADY_TIME))  # wall time
        self.get_logger().info(f"controller at {rate} Hz, waiting for odometry and a reference Path")

    def on_reference(self, data: bytes) -> None:
        self.reference_builder.submit(data)

    def on_reference_poll(self) -> None:
        """Install what the worker has built: the newest valid reference; a WARN for each rejected."""
        for built in self.reference_builder.take():
            if built.reference is None or built.poses is None:
                self.get_logger().warn(f"rejected reference Path: {built.error}; keeping the previous reference")
                continue
            reference, poses = built.reference, built.poses
            self.tracker.set_reference(reference)
            stamp = to_ros_time(poses.stamps_ns[0])
            self.markers_pub.publish(reference_marker(stamp, poses.frame_id, marker_points(poses.positions)))
            self.get_logger().info(
                f"new reference: {len(poses.stamps_ns)} poses from t = {reference.start_time:.3f} s "
                f"to {reference.end_time:.3f} s"
            )
        if self.unanswered is not None and self.tracker.has_reference:
            data, self.unanswered = self.unanswered, None
            self.on_odometry(data)

    def destroy_node(self) -> None:
        self.reference_builder.close()
        super().destroy_node()  # type: ignore[no-untyped-call]

    def on_odometry(self, data: bytes) -> None:
        self.last_odom_wall = time.monotonic()  # (held odometry counts: it is not lost)
        if self.wait_for_reference and not self.tracker.has_reference:
            self.unanswered = data
            return
        try:
            msg = decode_odometry(data)
        except WireError as error:
            self.get_logger().warn(f"rejected odometry: {error}", throttle_duration_sec=1.0)
            return
        stamp_ns = from_ros_time(*msg.stamp)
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
        health = self.health.update(stamp_ns, step)
        if health is not None:
            self.diagnostics_pub.publish(diagnostic_array(msg.stamp, [health]))

    def on_watchdog(self) -> None:
        last = self.last_odom_wall
        if last is not None and not self.odom_lost and time.monotonic() - last > self.odom_timeout:
            self.odom_lost = True
            self.get_logger().warn(f"no odometry for {self.odom_timeout} s: not commanding until it returns")


def main(argv: list[str] | None = None) -> int:
    return run_node(ControllerNode, argv)


if __name__ == "__main__":
    sys.exit(main())
