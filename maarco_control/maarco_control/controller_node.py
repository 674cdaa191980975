"""controller_node: the MAARCO tracking controller as a ROS 2 node.

Subscribes  odom       (nav_msgs/Odometry)
            reference  (nav_msgs/Path, reliable + transient-local: a late controller still gets it)
            goal_pose  (geometry_msgs/PoseStamped, odom: a minimum-jerk plan to it, published on reference)
            cmd_vel    (geometry_msgs/Twist, body FLU: surge, heave, yaw rate; held input_timeout)
            cmd_wrench (geometry_msgs/WrenchStamped, body: allocated only, held input_timeout)
            drive_state (maarco_msgs/DriveState, with water_ballast_mass: the drums' fills for its model)
Publishes   reference  (the plans to goals; latched)
            drive_cmd  (maarco_msgs/DriveCommand, stamped with the odometry it answers)
            sliding_mass_cmd (maarco_msgs/SlidingMassCommand, just before each drive command; sliding_mass)
            tracking   (maarco_msgs/TrackingStatus)
            /diagnostics (diagnostic_msgs/DiagnosticArray, 1 Hz of sim time: maarco_control.health)
            reference_marker (visualization_msgs/MarkerArray, latched: the reference as a line strip)

Parameters: `maarco_control.parameters.CONTROLLER_NODE_PARAMETERS` (docs/parameters.md).
Runs on sim time (use_sim_time) at control_rate: it answers odometry whose stamp is at least one
control period after the last one answered (in lockstep, every odometry message, once). Until the
first input comes it holds station, or with `wait_for_reference` answers nothing: the latest
odometry is then answered as soon as the input arrives (a scenario run starts on its reference
even if the Path is delivered after the first odometry). The newest input wins: a Path, a goal,
cmd_vel or cmd_wrench replaces whatever the controller followed before (maarco_control.tracker).
Bad input on any of them is a WARN naming the problem, and the previous input is kept. With
`input_schedule`, it plays that file's commands open loop instead, and ignores the other inputs.
"""

from __future__ import annotations

import math
import sys
import time
from typing import Any

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, Twist, WrenchStamped
from nav_msgs.msg import Odometry, Path
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from visualization_msgs.msg import MarkerArray

from maarco_control import inputs
from maarco_control.controller_config import ControllerConfig
from maarco_control.conversions import (
    marker_points,
    plan_path_bytes,
    serialized_command,
    serialized_mass_command,
    serialized_status,
)
from maarco_control.goal_planner import GoalLimits, plan_to_goal
from maarco_control.health import ControllerHealth
from maarco_control.parameters import CONTROLLER_NODE_PARAMETERS
from maarco_control.reference_builder import ReferenceBuilder
from maarco_control.tracker import GroundInput, Mode, Tracker
from maarco_msgs.msg import DriveCommand, DriveRateCommand, DriveState, SlidingMassCommand, TrackingStatus
from maarco_ros import names, qos
from maarco_ros.diagnostics import diagnostic_array
from maarco_ros.parameters import DeclaredParameters
from maarco_ros.ros_time import from_ros_time, to_ros_time
from maarco_ros.runtime import run_node
from maarco_ros.start_gate import RecorderGate
from maarco_ros.wire import PathPoses, WireError, decode_fields, decode_odometry
from maarco_sim.markers import reference_marker
from maarco_sim.model.kinematics import Array, euler_from_quaternion, jacobian
from maarco_sim.model.terrain import Medium

WATCHDOG_PERIOD = 0.25  # wall [s]
GROUND_INPUTS_KEPT = 20  # land: DriveStates kept by stamp for the odometry they go with
REFERENCE_POLL = 0.01  # wall [s]: how often a reference the worker built is looked for


class ControllerNode(Node):
    def __init__(self, ros_args: list[str]) -> None:
        super().__init__("controller_node")
        config = ControllerConfig.from_values(DeclaredParameters(self, CONTROLLER_NODE_PARAMETERS, ros_args).values)
        self.period_ns = round(1e9 / config.control_rate)
        self.odom_timeout = config.odom_timeout
        self.wait_for_reference = config.wait_for_reference
        self.recorder_gate = RecorderGate(config.recorder_wait_max) if config.wait_for_recorder else None
        self.unanswered: bytes | None = None  # the latest odometry while waiting for a reference or the gate
        self.tracker = Tracker.from_config(config)
        if self.tracker.schedule is not None:
            self.get_logger().info(f"playing {config.input_schedule} open loop ({self.tracker.schedule.duration:g} s)")
        self.max_speed, self.max_angular_rate = config.max_speed, config.max_angular_rate
        self.goal_limits = GoalLimits(
            config.max_speed,
            config.max_angular_rate,
            config.goal_min_duration,
            config.goal_turn_distance,
            config.goal_sample_period,
        )
        self.latest: tuple[int, Array, Array] | None = None  # the newest odometry: stamp [ns], eta, nu
        self.own_plan: bytes | None = None  # the goal plan this node published on reference
        self.warned: dict[str, float] = {}  # per kind of rejected input: when last shown (wall)
        self.cmd_pub = self.create_publisher(DriveCommand, names.DRIVE_CMD, qos.PUBLISH)
        self.land = config.land  # on the ground the land law's rates go on drive_rate_cmd
        self.rate_pub = (
            self.create_publisher(DriveRateCommand, names.DRIVE_RATE_CMD, qos.PUBLISH) if self.land else None
        )
        self.ground_inputs: dict[int, GroundInput] = {}  # land: the latest DriveStates' by stamp [ns]
        self.status_pub = self.create_publisher(TrackingStatus, names.TRACKING, qos.PUBLISH)
        self.mass_pub = (
            self.create_publisher(SlidingMassCommand, names.SLIDING_MASS_CMD, qos.PUBLISH)
            if config.sliding_mass
            else None
        )
        self.health = ControllerHealth(self.tracker, config.position_error_warn)
        self.diagnostics_pub = self.create_publisher(DiagnosticArray, names.DIAGNOSTICS, qos.PUBLISH)
        self.markers_pub = self.create_publisher(MarkerArray, names.REFERENCE_MARKER, qos.LATCHED)
        # Odometry in, commands and status out, go serialized (raw): see maarco_ros.wire for why.
        self.create_subscription(Odometry, names.ODOM, self.on_odometry, qos.SUBSCRIBE, raw=True)
        # A Path arrives serialized and is decoded and interpolated by a worker thread, off the
        # control loop (a 100,000-pose Path takes seconds); on_reference_poll installs the result.
        self.create_subscription(Path, names.REFERENCE, self.on_reference, qos.LATCHED, raw=True)
        self.reference_builder = ReferenceBuilder(names.WORLD_FRAME)
        self.plan_pub = self.create_publisher(Path, names.REFERENCE, qos.LATCHED)
        self.create_subscription(PoseStamped, names.GOAL_POSE, self.on_goal, qos.SUBSCRIBE)
        self.create_subscription(Twist, names.CMD_VEL, self.on_cmd_vel, qos.INPUT)
        self.create_subscription(WrenchStamped, names.CMD_WRENCH, self.on_cmd_wrench, qos.INPUT)
        self.water_ballast_mass = config.water_ballast_mass
        if config.water_ballast_mass or config.land:  # the drums' water in the law's model; the medium
            self.create_subscription(DriveState, names.DRIVE_STATE, self.on_drive_state, qos.SUBSCRIBE, raw=True)
        self.create_timer(REFERENCE_POLL, self.on_reference_poll, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.last_answered_ns: int | None = None
        self.last_odom_wall: float | None = None  # the watchdog is armed by the first odometry
        self.last_odom_stamp_ns: int | None = None
        self.odom_lost = False
        self.use_sim_time = bool(self.get_parameter("use_sim_time").value)
        self.create_timer(WATCHDOG_PERIOD, self.on_watchdog, clock=Clock(clock_type=ClockType.STEADY_TIME))  # wall time
        self.get_logger().info(
            f"controller at {config.control_rate} Hz, waiting for odometry and a reference Path, goal or command"
        )

    def on_reference(self, data: bytes) -> None:
        if data != self.own_plan:  # a goal's plan is installed when it is made, not when it comes back
            self.reference_builder.submit(data)

    def on_drive_state(self, data: bytes) -> None:
        try:
            fields = decode_fields("maarco_msgs/msg/DriveState", data, older=True)
        except WireError as error:
            self.get_logger().warn(f"rejected drive state: {error}", throttle_duration_sec=1.0)
            return
        fills = fields.get("ballast_fill", (0.5, 0.5))
        if self.water_ballast_mass and all(math.isfinite(f) and 0.0 <= f <= 1.0 for f in fills):
            self.tracker.set_water_fill(0.5 * (fills[0] + fills[1]))
        if self.land:
            self.on_ground_input(fields)

    def on_ground_input(self, fields: dict[str, Any]) -> None:
        """Keep the DriveState's medium and screw rates by its stamp; answer the odometry that waited for it."""
        rates = fields.get("rotation_rate", (0.0, 0.0))
        try:
            medium = Medium(fields.get("medium", Medium.WATER))
        except ValueError:
            medium = None
        if medium is None or not all(math.isfinite(n) for n in rates):
            self.get_logger().warn(
                f"rejected drive state: medium {fields.get('medium')}, rates {rates}", throttle_duration_sec=1.0
            )
            return
        stamp_ns = from_ros_time(fields["header.stamp.sec"], fields["header.stamp.nanosec"])
        self.ground_inputs[stamp_ns] = GroundInput(medium, (float(rates[0]), float(rates[1])))
        while len(self.ground_inputs) > GROUND_INPUTS_KEPT:
            del self.ground_inputs[next(iter(self.ground_inputs))]
        if self.unanswered is not None and self.last_odom_stamp_ns == stamp_ns:
            data, self.unanswered = self.unanswered, None
            self.on_odometry(data)

    def ignored_while_open_loop(self, topic: str) -> bool:
        """True (with a WARN) when an input schedule plays: it has the drives to itself."""
        if self.tracker.mode != Mode.OPEN_LOOP:
            return False
        self.warn_at_most_every_second(f"ignored {topic}: playing the input_schedule open loop", f"{topic} open loop")
        return True

    def on_goal(self, msg: PoseStamped) -> None:
        """Plan from the newest odometry to the goal, follow the plan and publish it on reference."""
        if self.ignored_while_open_loop("goal_pose"):
            return
        p, q = msg.pose.position, msg.pose.orientation
        try:
            goal = inputs.goal_pose(msg.header.frame_id, (p.x, p.y, p.z), (q.x, q.y, q.z, q.w), names.WORLD_FRAME)
            if self.latest is None:
                raise inputs.InvalidInputError("no odometry yet to plan from")
        except inputs.InvalidInputError as error:
            self.reject("goal_pose", error)
            return
        stamp_ns, eta, nu = self.latest
        plan = plan_to_goal(stamp_ns * 1e-9, eta, jacobian(eta) @ nu, goal, self.goal_limits)
        self.own_plan, reference, poses = plan_path_bytes(plan, names.WORLD_FRAME)
        self.tracker.set_reference(reference, Mode.GOAL)
        self.plan_pub.publish(self.own_plan)
        self.publish_reference_marker(poses)
        x, y, z = goal[:3]
        self.get_logger().info(
            f"goal ({x:.3f}, {y:.3f}, {z:.3f}) m, yaw {goal[5]:.3f} rad: {len(plan.legs)} legs, "
            f"{plan.duration:.2f} s, ending at t = {reference.end_time:.3f} s"
        )

    def reject(self, topic: str, error: Exception) -> None:
        problem = str(error).split(":")[0]  # the kind of problem, without the values
        self.warn_at_most_every_second(f"rejected {topic}: {error}; keeping the previous input", f"{topic} {problem}")

    def warn_at_most_every_second(self, text: str, kind: str) -> None:
        """A WARN, shown at most once per wall second for each kind of problem: a stream of bad
        inputs does not flood the console, and every different problem is shown."""
        now = time.monotonic()
        if now - self.warned.get(kind, -math.inf) >= 1.0:
            self.warned[kind] = now
            self.get_logger().warn(text)

    def on_cmd_vel(self, msg: Twist) -> None:
        """Follow a body velocity (surge, heave, yaw rate) for input_timeout of sim time."""
        if self.ignored_while_open_loop("cmd_vel"):
            return
        linear, angular = msg.linear, msg.angular
        try:
            velocity, notes = inputs.body_velocity(
                (linear.x, linear.y, linear.z), (angular.x, angular.y, angular.z), self.max_speed, self.max_angular_rate
            )
            if self.latest is None:
                raise inputs.InvalidInputError("no odometry yet")
        except inputs.InvalidInputError as error:
            self.reject("cmd_vel", error)
            return
        for note in notes:
            self.warn_at_most_every_second(f"cmd_vel: {note}", f"cmd_vel {note.split()[0]}")
        self.tracker.command_velocity(self.latest[0] * 1e-9, velocity)

    def on_cmd_wrench(self, msg: WrenchStamped) -> None:
        """Allocate a body wrench, bypassing the tracking law, for input_timeout of sim time."""
        if self.ignored_while_open_loop("cmd_wrench"):
            return
        f, m = msg.wrench.force, msg.wrench.torque
        try:
            wrench = inputs.body_wrench(msg.header.frame_id, (f.x, f.y, f.z), (m.x, m.y, m.z), names.BODY_FRAME)
            if self.latest is None:
                raise inputs.InvalidInputError("no odometry yet")
        except inputs.InvalidInputError as error:
            self.reject("cmd_wrench", error)
            return
        self.tracker.command_wrench(self.latest[0] * 1e-9, wrench)

    def on_reference_poll(self) -> None:
        """Install what the worker has built: the newest valid reference; a WARN for each rejected."""
        for built in self.reference_builder.take():
            if built.reference is None or built.poses is None:
                self.get_logger().warn(f"rejected reference Path: {built.error}; keeping the previous reference")
                continue
            reference, poses = built.reference, built.poses
            self.tracker.set_reference(reference, Mode.PATH)  # (kept as a record only while open loop)
            self.publish_reference_marker(poses)
            self.get_logger().info(
                f"new reference: {len(poses.stamps_ns)} poses from t = {reference.start_time:.3f} s "
                f"to {reference.end_time:.3f} s"
            )
        waiting = self.wait_for_reference and not self.tracker.has_reference
        if self.unanswered is not None and not waiting and self.gate_open():
            data, self.unanswered = self.unanswered, None
            self.on_odometry(data)

    def gate_open(self) -> bool:
        """Whether the start gate is open: with wait_for_recorder, once drive_cmd (and
        sliding_mass_cmd) has matched the simulator and the recorder, and tracking and diagnostics
        the recorder (maarco_ros.start_gate); once open, never asked again."""
        gate = self.recorder_gate
        if gate is None or gate.open:
            return True
        outputs = [(self.cmd_pub, 2), (self.status_pub, 1), (self.diagnostics_pub, 1)]
        if self.mass_pub is not None:
            outputs.append((self.mass_pub, 2))
        if self.rate_pub is not None:
            outputs.append((self.rate_pub, 2))
        if gate.check(outputs) and gate.given_up:
            self.get_logger().warn(gate.warning("answering"))
        return gate.open

    def publish_reference_marker(self, poses: PathPoses) -> None:
        stamp = to_ros_time(poses.stamps_ns[0])
        self.markers_pub.publish(reference_marker(stamp, poses.frame_id, marker_points(poses.positions)))

    def destroy_node(self) -> None:
        self.reference_builder.close()
        super().destroy_node()  # type: ignore[no-untyped-call]

    def on_odometry(self, data: bytes) -> None:
        self.last_odom_wall = time.monotonic()  # (held odometry counts: it is not lost)
        try:
            msg = decode_odometry(data)
        except WireError as error:
            self.get_logger().warn(f"rejected odometry: {error}", throttle_duration_sec=1.0)
            return
        stamp_ns = from_ros_time(*msg.stamp)
        x, y, z, w = msg.orientation_xyzw
        eta = np.array([*msg.position, *euler_from_quaternion([w, x, y, z])])
        nu = np.array(msg.twist)
        if not (np.all(np.isfinite(eta)) and np.all(np.isfinite(nu))):
            self.get_logger().warn("ignored odometry with non-finite values", throttle_duration_sec=1.0)
            return
        self.latest = (stamp_ns, eta, nu)
        self.last_odom_stamp_ns = stamp_ns
        ground = self.ground_inputs.get(stamp_ns) if self.land else None
        waiting_for_ground = self.land and ground is None  # (its DriveState comes on its own topic)
        if (self.wait_for_reference and not self.tracker.has_reference) or waiting_for_ground or not self.gate_open():
            self.unanswered = data
            return
        if self.odom_lost:
            self.odom_lost = False
            self.get_logger().info("odometry is back: commanding again")
        last = self.last_answered_ns
        if last is not None and stamp_ns != last and stamp_ns - last < self.period_ns * 0.999:
            return  # not yet due at control_rate (the same stamp again is answered: a re-published step)
        step = self.tracker.update(stamp_ns * 1e-9, eta, nu, ground)
        if not np.all(np.isfinite(step.u)):
            self.get_logger().error("control law gave non-finite commands; not commanding", throttle_duration_sec=1.0)
            return
        self.last_answered_ns = stamp_ns
        if self.mass_pub is not None:  # first: in lockstep the simulator steps once it has both
            self.mass_pub.publish(serialized_mass_command(msg.stamp, step))
        command = serialized_command(msg.stamp, step)
        if step.rate_command is not None and self.rate_pub is not None:
            self.rate_pub.publish(command)
        else:
            self.cmd_pub.publish(command)
        self.status_pub.publish(serialized_status(msg.stamp, step, self.tracker))  # after: off the lockstep's path
        health = self.health.update(stamp_ns, step)
        if health is not None:
            self.diagnostics_pub.publish(diagnostic_array(msg.stamp, [health]))

    def on_watchdog(self) -> None:
        """WARN once the odometry has been missing for odom_timeout on this node's clock: under
        use_sim_time the simulator's clock (a paused or finished simulation, whose clock stands,
        has lost nothing), else wall time."""
        if self.odom_lost or self.last_odom_wall is None:
            return
        if self.use_sim_time:
            last = self.last_odom_stamp_ns
            missing = (self.get_clock().now().nanoseconds - last) * 1e-9 if last is not None else 0.0
            clock = " of sim time"
        else:
            missing, clock = time.monotonic() - self.last_odom_wall, ""
        if missing > self.odom_timeout:
            self.odom_lost = True
            self.get_logger().warn(f"no odometry for {self.odom_timeout} s{clock}: not commanding until it returns")


def main(argv: list[str] | None = None) -> int:
    return run_node(ControllerNode, argv)


if __name__ == "__main__":
    sys.exit(main())
