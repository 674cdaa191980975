"""sim_node: the MAARCO dynamics as a ROS 2 node.

Subscribes  drive_cmd   (maarco_msgs/DriveCommand)
Publishes   odom        (nav_msgs/Odometry: pose in `odom`, twist in `base_link`, REP-103/105)
            drive_state (maarco_msgs/DriveState: what is applied after limits)
            /clock      (rosgraph_msgs/Clock, when publish_clock: the node owns sim time)

time_mode `lockstep`: advance by one control_period each time the command answering the current
odometry stamp arrives (deterministic, as fast as the two processes exchange messages); after
lockstep_timeout wall seconds without it, step on at real-time pace (the command times out).
time_mode `realtime`: paced by the wall clock times real_time_factor.

`paused` (settable at run time, e.g. `ros2 param set /maarco/sim_node paused true`) holds sim time:
nothing is stepped or published until it is false again; a command that arrives meanwhile is
held and, in lockstep, answered by a step on resume.
"""

from __future__ import annotations

import math
import sys
import time

from nav_msgs.msg import Odometry
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock

from maarco_msgs.msg import DriveCommand, DriveState
from maarco_sim.model import ActuatorDynamics, NonFiniteStateError, VehicleModel
from maarco_sim.node_runtime import PUBLISH_QOS, SUBSCRIBE_QOS, run_node
from maarco_sim.ros_params import declare_vehicle_parameters, from_ros_time, to_ros_time
from maarco_sim.simulator import Simulator
from maarco_sim.wire import WireError, decode_drive_command, encode_clock, encode_drive_state, encode_odometry

TIME_MODES = ("lockstep", "realtime")
START_SETTLE = 0.3  # wall seconds the subscribers must have matched before the first odometry


class SimNode(Node):
    def __init__(self) -> None:
        super().__init__("sim_node")
        params = declare_vehicle_parameters(self)
        get = self._declare
        self.time_mode = str(get("time_mode", "lockstep"))
        if self.time_mode not in TIME_MODES:
            raise ValueError(f"time_mode: {self.time_mode!r}; choose one of {', '.join(TIME_MODES)}")
        period = _positive(get("control_period", 0.02), "control_period")
        self.period_ns = round(period * 1e9)
        self.real_time_factor = _positive(get("real_time_factor", 1.0), "real_time_factor")
        publish_rate = _positive(get("publish_rate", 50.0), "publish_rate")
        self.publish_period_ns = round(1e9 / publish_rate)
        self.lockstep_timeout = _positive(get("lockstep_timeout", 1.0), "lockstep_timeout")
        start_time = get("start_time", 1.0)
        initial_pose = list(get("initial_pose", [0.0] * 6))
        if len(initial_pose) != 6:
            raise ValueError(f"initial_pose: expected [x, y, z, roll, pitch, yaw], got {initial_pose}")
        self.publish_clock = bool(get("publish_clock", True))
        stop_time = float(get("stop_time", 0.0))  # type: ignore[arg-type]
        self.stop_time_ns = round(stop_time * 1e9) if stop_time > 0 else None
        self.wait_for_subscribers = int(get("wait_for_subscribers", 0))  # type: ignore[call-overload]
        self.paused = bool(get("paused", False))
        self.step_on_resume = False
        self.add_on_set_parameters_callback(self.on_set_parameters)
        dynamics = ActuatorDynamics(
            thrust_time_constant=get("thrust_time_constant", 0.0),
            ballast_time_constant=get("ballast_time_constant", 0.0),
            thrust_rate_limit=get("thrust_rate_limit", 0.0),
            ballast_rate_limit=get("ballast_rate_limit", 0.0),
        )
        self.sim = Simulator(
            VehicleModel(params),
            initial_pose,
            start_time_ns=round(start_time * 1e9),
            integrator_dt=_positive(get("integrator_dt", 0.005), "integrator_dt"),
            cmd_timeout=_positive(get("cmd_timeout", 0.5), "cmd_timeout"),
            actuator_dynamics=dynamics,
        )
        self.odom_pub = self.create_publisher(Odometry, "odom", PUBLISH_QOS)
        self.state_pub = self.create_publisher(DriveState, "drive_state", PUBLISH_QOS)
        self.clock_pub = self.create_publisher(Clock, "/clock", PUBLISH_QOS) if self.publish_clock else None
        # Messages go in and out serialized (raw): see maarco_sim.wire for why.
        self.create_subscription(DriveCommand, "drive_cmd", self.on_command, SUBSCRIBE_QOS, raw=True)
        self.had_controller = False
        self.started = False
        self.subscribed_since: float | None = None
        self.last_publish_wall = time.monotonic()
        if self.time_mode == "lockstep":
            self.create_timer(min(period, self.lockstep_timeout / 2, 0.05), self.on_lockstep_watchdog)
        else:
            # publish_rate is in sim time: the wall timer runs real_time_factor times faster.
            self.create_timer(1.0 / (publish_rate * self.real_time_factor), self.on_realtime_tick)
            self.realtime_anchor = (time.monotonic(), self.sim.time_ns)
        self.get_logger().info(
            f"{self.time_mode} mode, control period {period} s, preset z_b = {params.z_b} m, "
            f"start at t = {start_time} s"
        )
        self.start_when_subscribed()

    def start_when_subscribed(self) -> None:
        """Publish the first odometry once `wait_for_subscribers` subscribers (controller, recorder)
        have matched for START_SETTLE seconds (both sides of every match), so nobody misses the
        start of a run; not while paused."""
        if self.started or self.paused:
            return
        if self.odom_pub.get_subscription_count() < self.wait_for_subscribers:
            self.subscribed_since = None
            return
        now = time.monotonic()
        if self.subscribed_since is None:
            self.subscribed_since = now
        if self.wait_for_subscribers == 0 or now - self.subscribed_since >= START_SETTLE:
            self.started = True
            self.publish_state()

    def _declare(self, name: str, default: object) -> object:
        return self.declare_parameter(name, default).value

    def on_set_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        """`paused` takes effect at once; the other parameters are read at start-up only."""
        for parameter in parameters:  # (rclpy has checked the types against the declarations)
            if parameter.name == "paused":
                self.set_paused(parameter.value)
        return SetParametersResult(successful=True)

    def set_paused(self, paused: bool) -> None:
        if paused == self.paused:
            return
        self.paused = paused
        self.get_logger().info("paused: sim time held" if paused else "resumed")
        if paused:
            return
        self.last_publish_wall = time.monotonic()  # no lockstep timeout for the time spent paused
        if self.time_mode == "realtime":
            self.realtime_anchor = (time.monotonic(), self.sim.time_ns)
        if not self.started:
            self.start_when_subscribed()
        elif self.step_on_resume:
            self.step_on_resume = False
            self.step(self.period_ns)

    # --- inputs -------------------------------------------------------------------------------
    def on_command(self, data: bytes) -> None:
        try:
            msg = decode_drive_command(data)
        except WireError as error:
            self.get_logger().warn(f"rejected drive command: {error}", throttle_duration_sec=1.0)
            return
        stamp = from_ros_time(*msg.stamp)
        if self.time_mode == "lockstep" and stamp != self.sim.time_ns:
            return  # answers an earlier step (a re-published odometry): already stepped
        u = list(msg.u)
        if not self.sim.command(u):
            self.get_logger().warn(
                f"rejected non-finite drive command {u} ({self.sim.rejected_commands} so far); "
                "keeping the last valid one",
                throttle_duration_sec=1.0,
            )
        self.had_controller = True
        if self.time_mode == "lockstep":
            if self.paused:
                self.step_on_resume = True
            else:
                self.step(self.period_ns)

    # --- time ---------------------------------------------------------------------------------
    def on_lockstep_watchdog(self) -> None:
        if self.paused:
            return
        if not self.started:
            self.start_when_subscribed()
            return
        if time.monotonic() - self.last_publish_wall < self.lockstep_timeout:
            return
        if self.had_controller:
            self.get_logger().warn(
                "no command for the current step: stepping on at real-time pace", throttle_duration_sec=2.0
            )
            self.step(self.period_ns)
            self.last_publish_wall -= self.lockstep_timeout  # keep stepping every period
        else:
            self.publish_state()  # a late controller gets the current odometry

    def on_realtime_tick(self) -> None:
        """Advance to the wall clock (times real_time_factor) in whole odometry periods, so the
        odometry stays on the publish_rate grid of sim time."""
        if not self.started or self.paused:
            self.start_when_subscribed()
            self.realtime_anchor = (time.monotonic(), self.sim.time_ns)
            return
        wall0, sim0 = self.realtime_anchor
        elapsed_ns = (time.monotonic() - wall0) * self.real_time_factor * 1e9
        target = sim0 + int(elapsed_ns // self.publish_period_ns) * self.publish_period_ns
        if target > self.sim.time_ns:
            self.step(target - self.sim.time_ns)

    def step(self, duration_ns: int) -> None:
        if self.stop_time_ns is not None:
            duration_ns = min(duration_ns, self.stop_time_ns - self.sim.time_ns)
            if duration_ns <= 0:
                return  # the run is over: hold the final state
        was_timed_out = self.sim.timed_out
        try:
            self.sim.advance(duration_ns)
        except NonFiniteStateError as error:
            self.get_logger().error(f"integration failed, state held: {error}", throttle_duration_sec=1.0)
            self.sim.time_ns += duration_ns
        if self.sim.timed_out and not was_timed_out:
            self.get_logger().warn("no valid drive command for cmd_timeout: thrust set to zero, ballast held")
        self.publish_state()

    # --- outputs ------------------------------------------------------------------------------
    def publish_state(self) -> None:
        """The step's odometry first (the controller answers it), then drive state and clock."""
        odom, drive, clock = serialized_state(self.sim)
        self.odom_pub.publish(odom)
        self.state_pub.publish(drive)
        if self.clock_pub is not None:
            self.clock_pub.publish(clock)
        self.last_publish_wall = time.monotonic()


def serialized_state(sim: Simulator) -> tuple[bytes, bytes, bytes]:
    """Odometry (pose in `odom`, twist in `base_link`), DriveState and Clock of the current step,
    serialized (maarco_sim.wire)."""
    stamp = to_ros_time(sim.time_ns)
    state = sim.state
    w, x, y, z = state.quaternion.tolist()
    odom = encode_odometry(stamp, "odom", "base_link", state.position.tolist(), (x, y, z, w), state.velocity.tolist())
    drive = encode_drive_state(stamp, "base_link", sim.applied, sim.saturated, sim.timed_out, sim.rejected_commands)
    return odom, drive, encode_clock(stamp)


def _positive(value: object, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not (math.isfinite(value) and value > 0):
        raise ValueError(f"{name}: {value!r} is invalid; it must be a positive number")
    return float(value)


def main(argv: list[str] | None = None) -> int:
    return run_node(SimNode, argv)


if __name__ == "__main__":
    sys.exit(main())
