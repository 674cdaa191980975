"""`maarco run`: a scenario through the real nodes in separate processes, recorded to a bag.

Starts the recorder, sim_node and controller_node as OS processes (namespace /maarco, a params
file, use_sim_time for the controller) on a ROS domain of its own with localhost discovery,
publishes the scenario as a latched nav_msgs/Path, waits until sim time reaches the scenario's end,
stops every child (SIGINT, then SIGTERM, then SIGKILL), and finalises the bag.
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from types import FrameType
from typing import Any

import rclpy
import yaml
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path as PathMsg
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rosgraph_msgs.msg import Clock

from maarco_bringup_scripts.ros_env import reserved_domain_id, ros_environment
from maarco_bringup_scripts.scenarios import Scenario
from maarco_sim.model import VehicleParams, load_ros_parameters
from maarco_sim.model.kinematics import quaternion_from_euler

NAMESPACE = "/maarco"
RECORDED_TOPICS = {
    f"{NAMESPACE}/odom": "nav_msgs/msg/Odometry",
    f"{NAMESPACE}/reference": "nav_msgs/msg/Path",
    f"{NAMESPACE}/drive_cmd": "maarco_msgs/msg/DriveCommand",
    f"{NAMESPACE}/drive_state": "maarco_msgs/msg/DriveState",
    f"{NAMESPACE}/tracking": "maarco_msgs/msg/TrackingStatus",
    "/clock": "rosgraph_msgs/msg/Clock",
}
LATCHED_TOPICS = {f"{NAMESPACE}/reference"}
CONTROLLER_TOPICS = (f"{NAMESPACE}/drive_cmd", f"{NAMESPACE}/tracking")
START_TIME = 1.0  # sim time of the scenario start [s] (non-zero, see ROS_NOTES.md)
PATH_RATE = 20.0  # [Hz]
STARTUP_TIMEOUT = 60.0  # wall [s]
GRACE = 5.0  # wall seconds per stop signal
RECORDER_NICENESS = 10  # the recorder is not on the lockstep's critical path: it queues (KEEP_ALL)


class RunError(RuntimeError):
    """The run could not complete (the message says why)."""


@dataclasses.dataclass
class RunConfig:
    scenario: Scenario
    bag: Path
    storage: str = "mcap"
    mode: str = "lockstep"
    preset: str = "default"
    params_file: Path | None = None


@dataclasses.dataclass
class RunTiming:
    startup_s: float  # launch to the first sim step [s]
    wall_time_s: float  # the scenario loop [s]


def node_parameters(config: RunConfig) -> dict[str, dict[str, Any]]:
    """The merged parameters of both nodes: the user's file, then what the run sets."""
    user_sim: dict[str, Any] = {}
    user_ctrl: dict[str, Any] = {}
    if config.params_file is not None:
        user_sim = load_ros_parameters(config.params_file, "sim_node")
        user_ctrl = load_ros_parameters(config.params_file, "controller_node")
    VehicleParams.from_mapping({"preset": config.preset, **user_sim})  # validate before starting
    end = START_TIME + config.scenario.duration
    sim = {
        **user_sim,
        "preset": config.preset,
        "time_mode": config.mode,
        "start_time": START_TIME,
        "stop_time": end,
        "exit_at_stop": True,
        "wait_for_subscribers": 2,
        "publish_clock": True,
    }
    ctrl = {"preset": config.preset, **user_ctrl, "use_sim_time": True}
    # "/**/name" matches the node in any namespace (a bare "name" only matches it at the root).
    return {"/**/sim_node": {"ros__parameters": sim}, "/**/controller_node": {"ros__parameters": ctrl}}


def scenario_path(scenario: Scenario) -> PathMsg:
    """The scenario as a nav_msgs/Path sampled at 20 Hz, the first pose (and the header) stamped
    at START_TIME of sim time."""
    path = PathMsg()
    path.header.frame_id = "odom"
    path.header.stamp.sec = int(START_TIME)
    path.header.stamp.nanosec = round((START_TIME % 1) * 1e9)
    times, poses = scenario.samples(PATH_RATE)
    for t, pose in zip(times, poses, strict=True):
        msg = PoseStamped()
        msg.header.frame_id = "odom"
        t_ns = round((START_TIME + t) * 1e9)
        msg.header.stamp.sec, msg.header.stamp.nanosec = t_ns // 1_000_000_000, t_ns % 1_000_000_000
        msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = (float(v) for v in pose[:3])
        w, x, y, z = quaternion_from_euler(*pose[3:])
        msg.pose.orientation.w, msg.pose.orientation.x = float(w), float(x)
        msg.pose.orientation.y, msg.pose.orientation.z = float(y), float(z)
        path.poses.append(msg)
    return path


class Children:
    """The run's child processes, stopped in reverse order of start."""

    def __init__(self, env: dict[str, str], log_dir: Path) -> None:
        self.env = env
        self.log_dir = log_dir
        self.processes: dict[str, subprocess.Popen[bytes]] = {}

    def start(self, name: str, argv: list[str], niceness: int = 0) -> None:
        """Start a child; a positive niceness lets it yield the CPU to the lockstep pair."""
        log = (self.log_dir / f"{name}.log").open("wb")
        command = ["nice", "-n", str(niceness), *argv] if niceness else argv  # nice execs: same PID
        self.processes[name] = subprocess.Popen(command, env=self.env, stdout=log, stderr=subprocess.STDOUT)

    def dead(self) -> list[str]:
        return [n for n, p in self.processes.items() if p.poll() is not None]

    def stop(self, name: str) -> int | None:
        process = self.processes[name]
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
            if process.poll() is not None:
                break
            process.send_signal(sig)
            with contextlib.suppress(subprocess.TimeoutExpired):
                process.wait(GRACE)
        return process.poll()

    def stop_all(self) -> None:
        for name in reversed(list(self.processes)):
            self.stop(name)

    def log_tail(self, name: str, lines: int = 5) -> str:
        text = (self.log_dir / f"{name}.log").read_text(errors="replace").strip().splitlines()
        return "\n".join(text[-lines:])


def run(config: RunConfig) -> RunTiming:
    """Run the scenario; the bag is finalised whatever happens. Raises RunError."""
    parameters = node_parameters(config)
    with reserved_domain_id() as domain, tempfile.TemporaryDirectory(prefix="maarco-run-") as tmp:
        work = Path(tmp)
        params_file = work / "params.yaml"
        params_file.write_text(yaml.safe_dump(parameters))
        env = ros_environment(domain, work)
        children = Children(env, work)
        interrupted = False

        def on_signal(_signum: int, _frame: FrameType | None) -> None:
            nonlocal interrupted
            interrupted = True

        previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
        launch = time.monotonic()
        ready = work / "recorder.ready"
        py = sys.executable
        ros_args = ["--ros-args", "-r", f"__ns:={NAMESPACE}", "--params-file", str(params_file)]
        try:
            topics = [f"{topic}:{msgtype}" for topic, msgtype in RECORDED_TOPICS.items()]
            children.start("controller_node", [py, "-m", "maarco_control.controller_node", *ros_args])
            # Ready once the controller's publishers have matched it: then start the rest.
            children.start(
                "recorder",
                [
                    py,
                    "-m",
                    "maarco_bringup_scripts.cli",
                    "record",
                    *topics,
                    "--bag",
                    str(config.bag),
                    "--storage",
                    config.storage,
                    "--use-sim-time",
                    "--stamp-from-header",
                    "--latched",
                    *LATCHED_TOPICS,
                    "--ready-file",
                    str(ready),
                    "--ready-when-matched",
                    *CONTROLLER_TOPICS,
                ],
                niceness=RECORDER_NICENESS,
            )
            _wait_for(ready.exists, children, "recorder", STARTUP_TIMEOUT, lambda: interrupted)
            sim_argv = [py, "-m", "maarco_sim.sim_node", *ros_args]
            for key in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_LOG_DIR"):
                os.environ[key] = env[key]  # this process's own participant: same domain and range
            timing = _drive(config, children, sim_argv, launch, lambda: interrupted, domain)
        finally:
            children.stop_all()
            for s, handler in previous.items():
                signal.signal(s, handler)
        if not config.bag.exists():
            raise RunError(f"the recorder wrote no bag: {children.log_tail('recorder')}")
        return timing


def _check(children: Children, interrupted, allow: set[str] | None = None) -> None:  # type: ignore[no-untyped-def]
    """Raise RunError on Ctrl-C or when a child (other than those allowed to end) has exited."""
    if interrupted():
        raise RunError("interrupted (Ctrl-C): children stopped, bag finalised")
    dead = [name for name in children.dead() if name not in (allow or set())]
    if dead:
        code = children.processes[dead[0]].returncode
        raise RunError(f"{dead[0]} exited early (code {code}): {children.log_tail(dead[0])}")


def _wait_for(condition, children: Children, what: str, timeout: float, interrupted) -> None:  # type: ignore[no-untyped-def]
    deadline = time.monotonic() + timeout
    while not condition():
        _check(children, interrupted)
        if time.monotonic() > deadline:
            raise RunError(f"{what} did not start within {timeout:.0f} s")
        time.sleep(0.02)


def _drive(
    config: RunConfig, children: Children, sim_argv: list[str], launch: float, interrupted, domain: int
) -> RunTiming:  # type: ignore[no-untyped-def]
    """Publish the Path, start the simulator once the controller and the recorder have it, follow
    /clock to the scenario's end; in this process's own rclpy context."""
    context = rclpy.Context()
    rclpy.init(args=["--ros-args"], context=context, domain_id=domain, signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = Node("maarco_orchestrator", context=context, namespace=NAMESPACE)
        latched = QoSProfile(
            depth=1,
            history=HistoryPolicy.KEEP_LAST,
            reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL,
        )
        path_pub = node.create_publisher(PathMsg, "reference", latched)
        first_clock: list[float] = []

        def on_first_clock(_msg: Clock) -> None:  # the start of the scenario loop; then unsubscribed
            if not first_clock:
                first_clock.append(time.monotonic())

        clock_sub = node.create_subscription(Clock, "/clock", on_first_clock, QoSProfile(depth=1))
        path_pub.publish(scenario_path(config.scenario))
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        deadline = launch + STARTUP_TIMEOUT
        while path_pub.get_subscription_count() < 2:  # the controller and the recorder
            executor.spin_once(timeout_sec=0.02)
            _check(children, interrupted)
            if time.monotonic() > deadline:
                raise RunError(f"the controller did not subscribe to the reference within {STARTUP_TIMEOUT:.0f} s")
        children.start("sim_node", sim_argv)
        while not first_clock:
            executor.spin_once(timeout_sec=0.02)
            _check(children, interrupted)
            if time.monotonic() > deadline:
                raise RunError(f"the simulation did not start within {STARTUP_TIMEOUT:.0f} s")
        node.destroy_subscription(clock_sub)
        # The simulator exits by itself at the scenario's end (exit_at_stop), after its last
        # messages are acknowledged; any other child ending first is a failure.
        sim = children.processes["sim_node"]
        while sim.poll() is None:
            time.sleep(0.02)
            _check(children, interrupted, allow={"sim_node"})
        if sim.returncode != 0:
            raise RunError(f"sim_node failed (code {sim.returncode}): {children.log_tail('sim_node')}")
        finished = time.monotonic()
        return RunTiming(startup_s=first_clock[0] - launch, wall_time_s=finished - first_clock[0])
    finally:
        rclpy.shutdown(context=context)
