"""sim_node: the MAARCO dynamics as a ROS 2 node, a thin adapter around `Simulator` (the plant) and
`SteppingPolicy` (when to step and publish).

Subscribes  drive_cmd   (maarco_msgs/DriveCommand)
            drive_rate_cmd (maarco_msgs/DriveRateCommand: the screws' rates instead; the newest wins; screw_drives)
            water_current/mean (geometry_msgs/Vector3Stamped, odom, latched: the current's mean; with realism)
            faults      (maarco_msgs/DriveFaults, latched: faults to inject, from the next step; maarco_sim.faults)
            sliding_mass_cmd (maarco_msgs/SlidingMassCommand: the pitch actuator's set-point; sliding_mass)
Publishes   odom        (nav_msgs/Odometry: pose in `odom`, twist in `base_link`, REP-103/105)
            drive_state (maarco_msgs/DriveState: what is applied after limits; the ground's contact, the medium)
            sliding_mass_state (maarco_msgs/SlidingMassState: the pitch actuator, every step; sliding_mass)
            /tf         (tf2_msgs/TFMessage: odom -> base_link, ground truth, every step; publish_tf)
            /tf_static  (tf2_msgs/TFMessage, latched: drives, sensor mounts, NED helpers; maarco_sim.frames)
            imu/data, pressure, depth, dvl/twist, gps/fix   (the sensors, seeded noise; maarco_sim.sensors)
            /diagnostics (diagnostic_msgs/DiagnosticArray, 1 Hz of sim time: simulator, drives; maarco_sim.health)
            markers     (visualization_msgs/MarkerArray, 10 Hz of sim time: console, drives, fill, thrust, surface)
            robot_description (std_msgs/String, latched: the URDF of maarco_sim.urdf)
            water_current (geometry_msgs/Vector3Stamped, odom, 10 Hz: the current; with realism)
            /clock      (rosgraph_msgs/Clock, when publish_clock: the node owns sim time)

Parameters: `maarco_sim.parameters.SIM_NODE_PARAMETERS` (docs/parameters.md). `paused` may be set
while the node runs (`maarco pause`, or `ros2 param set /maarco/sim_node paused true` in a native
install); the others are read at start-up.
"""

from __future__ import annotations

import math
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseWithCovarianceStamped, TwistWithCovarianceStamped, Vector3Stamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure, Imu, NavSatFix, Range
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import MarkerArray

from maarco_msgs.msg import (
    DriveCommand,
    DriveFaults,
    DriveRateCommand,
    DriveState,
    SlidingMassCommand,
    SlidingMassState,
)
from maarco_ros import names, qos
from maarco_ros.parameters import DeclaredParameters
from maarco_ros.ros_time import from_ros_time, seconds_to_ns
from maarco_ros.runtime import run_node
from maarco_ros.start_gate import RecorderGate
from maarco_ros.wire import WireError, decode_drive_command, decode_drive_rate_command
from maarco_sim.conversions import SENSOR_TOPICS
from maarco_sim.faults import DriveFaults as Faults
from maarco_sim.outputs import SimulatorOutputs
from maarco_sim.parameters import SIM_NODE_PARAMETERS
from maarco_sim.sim_config import SimConfig
from maarco_sim.simulator import Simulator
from maarco_sim.stepping import Decision, SteppingPolicy

LOCKSTEP_TICK_MAX = 0.05  # wall [s]: the lockstep watchdog runs at least this often
SENSOR_MESSAGES: dict[str, type] = {
    "sensor_msgs/msg/Imu": Imu,
    "sensor_msgs/msg/FluidPressure": FluidPressure,
    "geometry_msgs/msg/PoseWithCovarianceStamped": PoseWithCovarianceStamped,
    "geometry_msgs/msg/TwistWithCovarianceStamped": TwistWithCovarianceStamped,
    "sensor_msgs/msg/NavSatFix": NavSatFix,
    "sensor_msgs/msg/Range": Range,
}


class SimNode(Node):
    def __init__(self, ros_args: list[str]) -> None:
        super().__init__("sim_node")
        self.parameters = DeclaredParameters(self, SIM_NODE_PARAMETERS, ros_args)
        config = SimConfig.from_values(self.parameters.values)
        self.sim = Simulator.from_config(config)
        self.parameters.on_change["current_mean"] = self.on_current_mean
        self.policy = SteppingPolicy(
            mode=config.time_mode,
            period_ns=seconds_to_ns(config.control_period),
            publish_period_ns=round(1e9 / config.publish_rate),
            real_time_factor=config.real_time_factor,
            lockstep_timeout=config.lockstep_timeout,
            stop_time_ns=seconds_to_ns(config.stop_time) if config.stop_time > 0 else None,
            wait_for_subscribers=config.wait_for_subscribers,
            paused=config.paused,
            last_publish=time.monotonic(),
            wait_for_mass_command=config.wait_for_mass_command,
        )
        self.parameters.on_change["paused"] = self.on_paused
        self.outputs = SimulatorOutputs(self.sim, config, config.time_mode, time.monotonic())
        self.odom_pub = self.create_publisher(Odometry, names.ODOM, qos.PUBLISH)
        self.publishers_by_topic = {  # what SimulatorOutputs.step gives, by topic
            names.ODOM: self.odom_pub,
            names.DRIVE_STATE: self.create_publisher(DriveState, names.DRIVE_STATE, qos.PUBLISH),
            names.DIAGNOSTICS: self.create_publisher(DiagnosticArray, names.DIAGNOSTICS, qos.PUBLISH),
            names.MARKERS: self.create_publisher(MarkerArray, names.MARKERS, qos.PUBLISH),
            **{
                topic: self.create_publisher(SENSOR_MESSAGES[msgtype], topic, qos.PUBLISH)
                for sensor, (topic, msgtype, _) in SENSOR_TOPICS.items()
                if getattr(config, f"{sensor}_rate") > 0
            },
        }
        if self.sim.current is not None:
            self.publishers_by_topic[names.WATER_CURRENT] = self.create_publisher(
                Vector3Stamped, names.WATER_CURRENT, qos.PUBLISH
            )
            self.create_subscription(Vector3Stamped, names.WATER_CURRENT_MEAN, self.on_current_mean_msg, qos.LATCHED)
        if config.sliding_mass:
            self.publishers_by_topic[names.SLIDING_MASS_STATE] = self.create_publisher(
                SlidingMassState, names.SLIDING_MASS_STATE, qos.PUBLISH
            )
        self.create_subscription(SlidingMassCommand, names.SLIDING_MASS_CMD, self.on_mass_command, qos.SUBSCRIBE)
        if config.publish_tf:
            self.publishers_by_topic[names.TF] = self.create_publisher(TFMessage, names.TF, qos.PUBLISH)
        if config.publish_clock:  # the node owns sim time
            self.publishers_by_topic[names.CLOCK] = self.create_publisher(Clock, names.CLOCK, qos.PUBLISH)
        latched = {names.TF_STATIC: TFMessage, names.ROBOT_DESCRIPTION: String}
        for topic, _, data in self.outputs.static():
            self.create_publisher(latched[topic], topic, qos.LATCHED).publish(data)
        # Messages go in and out serialized (raw): see maarco_ros.wire for why.
        self.create_subscription(DriveCommand, names.DRIVE_CMD, self.on_command, qos.SUBSCRIBE, raw=True)
        self.create_subscription(DriveRateCommand, names.DRIVE_RATE_CMD, self.on_rate_command, qos.SUBSCRIBE, raw=True)
        self.create_subscription(DriveFaults, names.FAULTS, self.on_faults, qos.LATCHED)
        if config.time_mode == "lockstep":
            tick = min(config.control_period, config.lockstep_timeout / 2, LOCKSTEP_TICK_MAX)
            self.create_timer(tick, self.on_lockstep_tick)
        else:  # publish_rate is in sim time: the wall timer runs real_time_factor times faster
            self.create_timer(1.0 / (config.publish_rate * config.real_time_factor), self.on_realtime_tick)
        self.get_logger().info(
            f"{config.time_mode} mode, control period {config.control_period} s, preset {config.preset} "
            f"(z_b = {config.vehicle.z_b} m), start at t = {config.start_time} s"
        )
        self.recorder_gate = RecorderGate(config.recorder_wait_max) if config.wait_for_recorder else None
        self.start_logged = False  # the start gate's opening is logged once (a stalled test's log shows it)
        self.apply(self.policy.try_start(time.monotonic(), self.subscribers(), self.sim.time_ns))

    # --- events -------------------------------------------------------------------------------
    def on_command(self, data: bytes) -> None:
        try:
            msg = decode_drive_command(data)
        except WireError as error:
            self.get_logger().warn(f"rejected drive command: {error}", throttle_duration_sec=1.0)
            return
        hold, decision = self.policy.on_command(from_ros_time(*msg.stamp), self.sim.time_ns)
        if not hold:
            return
        if not self.sim.command(list(msg.u)):
            self.get_logger().warn(
                f"rejected non-finite drive command {list(msg.u)} ({self.sim.rejected_commands} so far); "
                "keeping the last valid one",
                throttle_duration_sec=1.0,
            )
        self.apply(decision)

    def on_rate_command(self, data: bytes) -> None:
        try:
            msg = decode_drive_rate_command(data)
        except WireError as error:
            self.get_logger().warn(f"rejected drive rate command: {error}", throttle_duration_sec=1.0)
            return
        hold, decision = self.policy.on_command(from_ros_time(*msg.stamp), self.sim.time_ns)
        if not hold:
            return
        if not self.sim.command_rates(list(msg.command)):
            if self.sim.realism.screws is None:
                reason = "sim_node runs without screw_drives (on in the realistic preset): a rate needs a screw"
            else:
                reason = f"not finite ({self.sim.rejected_commands} rejected so far); keeping the last valid one"
            self.get_logger().warn(
                f"rejected drive rate command {list(msg.command)}: {reason}", throttle_duration_sec=1.0
            )
        self.apply(decision)

    def on_mass_command(self, msg: SlidingMassCommand) -> None:
        stamp_ns = from_ros_time(msg.header.stamp.sec, msg.header.stamp.nanosec)
        hold, decision = self.policy.on_mass_command(stamp_ns, self.sim.time_ns)
        if not hold:
            return
        if not self.sim.command_sliding_mass(msg.position):
            self._warn_mass_command(msg.position)
        self.apply(decision)  # (a rejected set-point answers its step all the same: the last one is kept)

    def _warn_mass_command(self, position: float) -> None:
        if self.sim.realism.sliding_mass is None:
            self.get_logger().warn(
                "sliding mass command ignored: sim_node runs without sliding_mass (set it true)",
                throttle_duration_sec=5.0,
            )
        else:
            self.get_logger().warn(
                f"rejected sliding mass command {position} ({self.sim.rejected_mass_commands} so far); "
                "keeping the last valid one",
                throttle_duration_sec=1.0,
            )

    def on_faults(self, msg: DriveFaults) -> None:
        try:
            faults = Faults(
                thrust_efficiency=tuple(msg.thrust_efficiency.tolist()),
                drive_stopped=tuple(msg.drive_stopped),
                ballast_stuck=tuple(msg.ballast_stuck),
                ballast_leak=tuple(msg.ballast_leak.tolist()),
            )
        except ValueError as error:
            self.get_logger().warn(f"rejected faults: {error}; keeping the previous ones")
            return
        self.sim.set_faults(faults)
        described = [
            f"{side}: {', '.join(faults.describe(i))}" for i, side in enumerate(("left", "right")) if faults.describe(i)
        ]
        if described:
            self.get_logger().warn(f"faults injected at t = {self.sim.time_ns * 1e-9:.3f} s: {'; '.join(described)}")
        else:
            self.get_logger().info(f"faults cleared at t = {self.sim.time_ns * 1e-9:.3f} s")

    def on_lockstep_tick(self) -> None:
        self.apply(self.policy.on_lockstep_tick(time.monotonic(), self.subscribers(), self.sim.time_ns))

    def on_realtime_tick(self) -> None:
        self.apply(self.policy.on_realtime_tick(time.monotonic(), self.subscribers(), self.sim.time_ns))

    def on_current_mean(self, mean: list[float]) -> None:
        if self.sim.current is None:
            self.get_logger().warn(
                "current_mean set at run time, but the simulator was started without realism: "
                "start it with a current_mean or current_sigma (or preset realistic)"
            )
            return
        self.sim.current.set_mean(mean)
        self.get_logger().info(f"current mean now {list(mean)} m/s")

    def on_current_mean_msg(self, msg: Vector3Stamped) -> None:
        v = msg.vector
        mean = [v.x, v.y, v.z]
        if msg.header.frame_id not in ("", names.WORLD_FRAME) or not all(math.isfinite(c) for c in mean):
            self.get_logger().warn(
                f"rejected water current mean {mean} in frame {msg.header.frame_id!r}: "
                f"expected finite values in {names.WORLD_FRAME!r}; keeping the previous one"
            )
            return
        self.on_current_mean(mean)

    def on_paused(self, paused: bool) -> None:
        self.get_logger().info("paused: sim time held" if paused else "resumed")
        self.apply(self.policy.set_paused(paused, time.monotonic(), self.subscribers(), self.sim.time_ns))

    def subscribers(self) -> int:
        """Odometry subscribers, for the start gate; with wait_for_recorder counted once every other
        per-step output has matched it too (maarco_ros.start_gate). Not asked once started: it
        costs calls into rcl."""
        if self.policy.started:
            return 0
        gate = self.recorder_gate
        if gate is not None and not gate.open:
            if self.policy.paused:  # (no start while paused: the wait counts from the resume)
                return 0
            others = [
                (publisher, 1) for publisher in self.publishers_by_topic.values() if publisher is not self.odom_pub
            ]
            if not gate.check(others):
                return 0
            if gate.given_up:
                self.get_logger().warn(gate.warning("starting"))
        return self.odom_pub.get_subscription_count()

    # --- actions ------------------------------------------------------------------------------
    def apply(self, decision: Decision) -> None:
        if decision.warning is not None:
            self.get_logger().warn(decision.warning, throttle_duration_sec=2.0)
        if decision.step_ns > 0:
            self.step(decision.step_ns)
        elif decision.publish:
            if not self.start_logged:  # the start gate opened (a start only publishes: off the steps' path)
                self.start_logged = True
                self.get_logger().info(
                    f"started: the first odometry goes out ({self.odom_pub.get_subscription_count()} subscriptions)"
                )
            self.publish_state()

    def step(self, duration_ns: int) -> None:
        was_timed_out = self.sim.timed_out
        error = self.sim.step(duration_ns)
        if error is not None:
            self.get_logger().error(f"integration failed, state held: {error}", throttle_duration_sec=1.0)
        if self.sim.timed_out and not was_timed_out:
            self.get_logger().warn("no valid drive command for cmd_timeout: thrust set to zero, ballast held")
        self.outputs.stepped()
        self.publish_state()

    def publish_state(self) -> None:
        """The step's messages, in the order of SimulatorOutputs.step (odometry first, clock last)."""
        for topic, _, data in self.outputs.step(time.monotonic(), self.policy.paused):
            publisher = self.publishers_by_topic.get(topic)
            if publisher is not None:
                publisher.publish(data)
        self.policy.published(time.monotonic())


def main(argv: list[str] | None = None) -> int:
    return run_node(SimNode, argv)


if __name__ == "__main__":
    sys.exit(main())
