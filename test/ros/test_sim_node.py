"""sim_node in a real process, driven over DDS by this test process as a peer."""

import itertools
import math
import subprocess
import sys
from pathlib import Path

import pytest
from nav_msgs.msg import Odometry
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from support import RosPeer, start_node, stop

from maarco_msgs.msg import DriveCommand, DriveState

pytestmark = pytest.mark.usefixtures("executor")  # NodeSpinner; rclpy's executor too where marked
QOS = QoSProfile(depth=100, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE)


class Driver:
    """Answers each odometry with a command (lockstep), recording odometry and drive state."""

    def __init__(self, peer: RosPeer, command) -> None:  # type: ignore[no-untyped-def]
        self.command = command
        self.odom: list[Odometry] = []
        self.states: list[DriveState] = []
        self.pub = peer.node.create_publisher(DriveCommand, "/maarco/drive_cmd", QOS)
        peer.node.create_subscription(Odometry, "/maarco/odom", self.on_odom, QOS)
        peer.node.create_subscription(DriveState, "/maarco/drive_state", self.states.append, QOS)

    def stalled(self, sim: subprocess.Popen[str]) -> str:
        """What a failed wait shows: how far the exchange got on this side, then the simulator's log."""
        return (
            f"{len(self.odom)} odometry messages, drive_cmd matched by {self.pub.get_subscription_count()} "
            f"subscriptions; the simulator's log:\n{stop(sim)}"
        )

    def on_odom(self, msg: Odometry) -> None:
        """`command(k)` gives u, None (no answer) or a list of u and serialized bytes to send."""
        self.odom.append(msg)
        answer = self.command(len(self.odom))
        for u in answer if isinstance(answer, list) else [] if answer is None else [answer]:
            if isinstance(u, bytes):
                self.pub.publish(u)
                continue
            cmd = DriveCommand()
            cmd.header.stamp = msg.header.stamp
            cmd.thrust_left, cmd.thrust_right, cmd.ballast_left, cmd.ballast_right = u
            self.pub.publish(cmd)


def _run(peer: RosPeer, env: dict[str, str], tmp_path: Path, command, steps: int, **params):  # type: ignore[no-untyped-def]
    sim = start_node("maarco_sim.sim_node", env, {"wait_for_subscribers": 1, **params}, tmp_path)
    driver = Driver(peer, command)
    try:
        assert peer.spin_until(lambda: len(driver.odom) >= steps, 60), driver.stalled(sim)
    finally:
        log = stop(sim)
    return driver, log


@pytest.mark.both_spinners
def test_thrust_and_ballast_move_the_vehicle_in_the_right_frames(ros_peer: RosPeer, ros_env, tmp_path) -> None:  # type: ignore[no-untyped-def]
    driver, _ = _run(
        ros_peer,
        ros_env,
        tmp_path,
        lambda k: (0.1, 0.1, 1.0, 1.0),
        101,
        initial_pose=[0.0, 0.0, 0.0, 0.0, 0.0, math.pi / 2],
    )
    last = driver.odom[100]
    assert last.header.frame_id == "odom" and last.child_frame_id == "base_link"
    assert last.header.stamp.sec == 3 and last.header.stamp.nanosec == 0  # 1 s + 100 x 20 ms
    p, v = last.pose.pose.position, last.twist.twist.linear
    assert p.y > 0.03 and abs(p.x) < 1e-6  # facing world +y (yaw 90 deg): forward is +y
    assert p.z > 0.01  # ballast lighter: up
    assert v.x > 0.02 and abs(v.y) < 1e-6  # twist in base_link: forward


def test_nan_command_rejected_and_odometry_stays_finite(ros_peer: RosPeer, ros_env, tmp_path) -> None:  # type: ignore[no-untyped-def]
    def command(k: int) -> tuple[float, ...]:
        return (float("nan"), 1.0, 0.0, 0.0) if k % 2 else (1.0, 1.0, 0.0, 0.0)

    driver, log = _run(ros_peer, ros_env, tmp_path, command, 40)
    for msg in driver.odom:
        values = [msg.pose.pose.position.x, msg.pose.pose.orientation.w, msg.twist.twist.linear.x]
        assert all(math.isfinite(v) for v in values)
    assert driver.odom[-1].pose.pose.position.x > 0
    assert driver.states[-1].rejected_commands >= 15
    assert "rejected non-finite drive command" in log


@pytest.mark.both_spinners
def test_malformed_command_rejected_and_parameter_services_answer(ros_peer: RosPeer, ros_env, tmp_path) -> None:  # type: ignore[no-untyped-def]
    """Bytes on drive_cmd that are no DriveCommand are a logged rejection and the node steps on; its
    parameter services (served beside the lean spin loop) answer while it runs."""
    truncated = b"\x00\x01\x00\x00\x05\x00\x00\x00"
    sim = start_node("maarco_sim.sim_node", ros_env, {"wait_for_subscribers": 1}, tmp_path)
    driver = Driver(ros_peer, lambda k: [truncated, (1.0, 1.0, 0.0, 0.0)] if k % 5 == 0 else (1.0, 1.0, 0.0, 0.0))
    parameters = AsyncParameterClient(ros_peer.node, "/maarco/sim_node")
    try:
        assert ros_peer.spin_until(lambda: len(driver.odom) >= 10, 60), driver.stalled(sim)
        answer = parameters.get_parameters(["time_mode", "control_period"])
        assert ros_peer.spin_until(answer.done, 10), stop(sim)
        assert ros_peer.spin_until(lambda: len(driver.odom) >= 50, 60), driver.stalled(sim)
    finally:
        log = stop(sim)
    assert answer.result().values[0].string_value == "lockstep"
    assert answer.result().values[1].double_value == 0.02
    assert driver.odom[-1].twist.twist.linear.x > 0 and driver.states[-1].rejected_commands == 0
    assert "rejected drive command: maarco_msgs/msg/DriveCommand cut short" in log


@pytest.mark.both_spinners
def test_paused_holds_sim_time_until_resumed(ros_peer: RosPeer, ros_env, tmp_path) -> None:  # type: ignore[no-untyped-def]
    """Started paused it publishes nothing; resumed it steps; paused again sim time holds (no stepping
    on after lockstep_timeout), and the command that came meanwhile is answered on resume."""
    sim = start_node("maarco_sim.sim_node", ros_env, {"wait_for_subscribers": 1, "paused": True}, tmp_path)
    driver = Driver(ros_peer, lambda k: (1.0, 1.0, 0.0, 0.0))
    parameters = AsyncParameterClient(ros_peer.node, "/maarco/sim_node")

    def set_paused(value: bool) -> None:
        answer = parameters.set_parameters([Parameter("paused", value=value)])
        assert ros_peer.spin_until(answer.done, 10) and answer.result().results[0].successful

    def wait(seconds: float) -> None:
        ros_peer.spin_until(lambda: False, seconds)

    try:
        assert ros_peer.spin_until(parameters.services_are_ready, 30), stop(sim)
        wait(1.0)  # matched and settled long since
        assert driver.odom == []
        set_paused(False)
        assert ros_peer.spin_until(lambda: len(driver.odom) >= 20, 30), driver.stalled(sim)
        set_paused(True)
        wait(0.2)
        held = len(driver.odom)
        wait(1.5)  # longer than lockstep_timeout
        assert len(driver.odom) == held
        set_paused(False)
        assert ros_peer.spin_until(lambda: len(driver.odom) >= held + 20, 30), driver.stalled(sim)
    finally:
        log = stop(sim)
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in driver.odom]
    assert all(later - earlier == 20_000_000 for earlier, later in itertools.pairwise(stamps)), stamps
    assert "paused: sim time held" in log and "resumed" in log


def test_command_timeout_zeroes_thrust_and_holds_ballast(ros_peer: RosPeer, ros_env, tmp_path) -> None:  # type: ignore[no-untyped-def]
    # Answer the first 5 steps only; lockstep then steps on by itself after lockstep_timeout.
    driver, log = _run(
        ros_peer, ros_env, tmp_path, lambda k: (3.0, 3.0, 2.0, 2.0) if k <= 5 else None, 60, lockstep_timeout=0.05
    )
    late = driver.states[-1]
    assert late.command_timed_out
    assert (late.thrust_left, late.thrust_right) == (0.0, 0.0)
    assert (late.ballast_left, late.ballast_right) == (2.0, 2.0)
    assert "thrust set to zero" in log


def test_out_of_range_command_is_clipped_and_flagged(ros_peer: RosPeer, ros_env, tmp_path) -> None:  # type: ignore[no-untyped-def]
    driver, _ = _run(ros_peer, ros_env, tmp_path, lambda k: (50.0, -1.0, -9.0, 0.0), 5)
    state = driver.states[-1]
    assert (state.thrust_left, state.thrust_right) == (10.0, -1.0)
    assert state.ballast_left == pytest.approx(-4.9475, abs=1e-4)
    assert state.thrust_left_saturated and state.ballast_left_saturated and not state.thrust_right_saturated


def test_bad_parameter_is_a_clear_error(ros_env, tmp_path) -> None:  # type: ignore[no-untyped-def]
    sim = start_node("maarco_sim.sim_node", ros_env, {"a_cc": 0.01}, tmp_path)
    out, _ = sim.communicate(timeout=30)
    assert sim.returncode == 1
    assert "a_cc" in out and "must exceed b_cc" in out


def test_shipped_parameter_files_start_both_nodes(ros_env) -> None:  # type: ignore[no-untyped-def]
    """maarco_sim/config/sim.yaml and maarco_control/config/controller.yaml, as a user passes them."""
    root = Path(__file__).resolve().parents[2]
    for module, config, started in [
        ("maarco_sim.sim_node", root / "maarco_sim/config/sim.yaml", "lockstep mode"),
        ("maarco_control.controller_node", root / "maarco_control/config/controller.yaml", "controller at 50.0 Hz"),
    ]:
        command = [sys.executable, "-m", module, "--ros-args", "-r", "__ns:=/maarco", "--params-file", str(config)]
        node = subprocess.Popen(command, env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        line = node.stdout.readline() if node.stdout else ""
        log = line + stop(node)
        assert started in log and "Error" not in log, log


def test_parameters_are_declared_from_the_table(ros_peer: RosPeer, ros_env, tmp_path) -> None:  # type: ignore[no-untyped-def]
    """Descriptors with unit and range; an integer taken for a float; start-up parameters refuse
    changes, `paused` takes a checked value; a misspelt key of the node's own section is named."""
    params = tmp_path / "p.yaml"
    params.write_text("/**:\n  ros__parameters:\n    thrust_max: 5\n    k_gain: [1, 1, 1, 1, 1, 1]\n"
                      "/**/sim_node:\n  ros__parameters:\n    integrator_dtt: 0.01\n    paused: true\n")  # fmt: skip
    command = [
        sys.executable,
        "-m",
        "maarco_sim.sim_node",
        "--ros-args",
        "-r",
        "__ns:=/maarco",
        "--params-file",
        str(params),
    ]
    sim = subprocess.Popen(command, env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    client = AsyncParameterClient(ros_peer.node, "/maarco/sim_node")

    def call(future):  # type: ignore[no-untyped-def]
        assert ros_peer.spin_until(future.done, 30), stop(sim)
        return future.result()

    try:
        assert ros_peer.spin_until(client.services_are_ready, 30), stop(sim)
        (thrust_max,) = call(client.get_parameters(["thrust_max"])).values
        assert thrust_max.type == Parameter.Type.DOUBLE.value and thrust_max.double_value == 5.0
        described = {d.name: d for d in call(client.describe_parameters(["thrust_max", "paused"])).descriptors}
        assert "[N]" in described["thrust_max"].description
        assert described["thrust_max"].floating_point_range[0].from_value == 0.0
        assert "read at start-up" in described["thrust_max"].additional_constraints
        assert "settable at run time" in described["paused"].additional_constraints
        refused = call(client.set_parameters([Parameter("integrator_dt", value=0.01)])).results[0]
        assert not refused.successful and "read at start-up only" in refused.reason
        refused = call(client.set_parameters([Parameter("paused", value="no")])).results[0]
        assert not refused.successful and "paused: expected true or false" in refused.reason
        assert call(client.set_parameters([Parameter("paused", value=False)])).results[0].successful
    finally:
        log = stop(sim)
    assert "unknown parameter 'integrator_dtt' ignored (did you mean integrator_dt?)" in log
    assert "k_gain" not in log  # a wildcard section is shared with other nodes: not warned about
    assert "resumed" in log


@pytest.mark.both_spinners
def test_tf_is_the_odometry_pose_and_a_late_subscriber_gets_every_static_frame(
    ros_peer: RosPeer, ros_env, tmp_path
) -> None:  # type: ignore[no-untyped-def]
    from rclpy.qos import DurabilityPolicy
    from tf2_msgs.msg import TFMessage

    tf: list[TFMessage] = []
    ros_peer.node.create_subscription(TFMessage, "/tf", tf.append, QOS)
    driver, _ = _run(ros_peer, ros_env, tmp_path, lambda k: (2.0, 1.0, 0.5, 0.0), 30)
    poses = {(m.header.stamp.sec, m.header.stamp.nanosec): m.pose.pose for m in driver.odom}
    assert len(tf) >= 20
    for message in tf:
        (transform,) = message.transforms
        assert (transform.header.frame_id, transform.child_frame_id) == ("odom", "base_link")
        pose = poses[(transform.header.stamp.sec, transform.header.stamp.nanosec)]
        t, r = transform.transform.translation, transform.transform.rotation
        assert (t.x, t.y, t.z) == (pose.position.x, pose.position.y, pose.position.z)
        assert (r.x, r.y, r.z, r.w) == (pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w)
    assert tf[-1].transforms[0].transform.translation.x > 0.0  # it moved: the pose, not a constant

    sim = start_node("maarco_sim.sim_node", ros_env, {"paused": True}, tmp_path)  # a new simulator, then a late joiner
    try:
        assert ros_peer.spin_until(lambda: "/tf_static" in dict(ros_peer.node.get_topic_names_and_types()), 30)
        ros_peer.spin_until(lambda: False, 1.0)
        latched = QoSProfile(
            depth=1,
            history=HistoryPolicy.KEEP_LAST,
            reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL,
        )
        static: list[TFMessage] = []
        ros_peer.node.create_subscription(TFMessage, "/tf_static", static.append, latched)
        assert ros_peer.spin_until(lambda: bool(static), 30), stop(sim)
        types = dict(ros_peer.node.get_topic_names_and_types())
    finally:
        stop(sim)
    assert types["/tf_static"] == ["tf2_msgs/msg/TFMessage"] and types["/tf"] == ["tf2_msgs/msg/TFMessage"]
    (message,) = static
    children = {t.child_frame_id: t for t in message.transforms}
    assert set(children) == {
        "odom_ned",
        "base_link_frd",
        "drive_left",
        "drive_right",
        "imu_link",
        "pressure_link",
        "dvl_link",
        "gps_link",
        "altimeter_link",
        "ice_range_link",
    }
    assert children["drive_left"].transform.translation.y == pytest.approx(0.335)


def test_tf_can_be_turned_off_and_frames_renamed(ros_peer: RosPeer, ros_env, tmp_path) -> None:  # type: ignore[no-untyped-def]
    from tf2_msgs.msg import TFMessage

    tf: list[TFMessage] = []
    ros_peer.node.create_subscription(TFMessage, "/tf", tf.append, QOS)
    driver, _ = _run(
        ros_peer,
        ros_env,
        tmp_path,
        lambda k: (0.0, 0.0, 0.0, 0.0),
        20,
        publish_tf=False,
        world_frame="world",
        body_frame="hull",
    )
    ros_peer.spin_until(lambda: False, 0.5)
    assert tf == []
    assert (driver.odom[-1].header.frame_id, driver.odom[-1].child_frame_id) == ("world", "hull")


def test_diagnostics_warn_on_a_command_timeout(ros_peer: RosPeer, ros_env, tmp_path) -> None:  # type: ignore[no-untyped-def]
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

    arrays: list[DiagnosticArray] = []
    ros_peer.node.create_subscription(DiagnosticArray, "/diagnostics", arrays.append, QOS)
    _run(ros_peer, ros_env, tmp_path, lambda k: (1.0, 1.0, 0.0, 0.0) if k <= 5 else None, 80, lockstep_timeout=0.05)
    ros_peer.spin_until(lambda: bool(arrays), 5)
    statuses = {s.name: s for s in arrays[0].status}
    assert set(statuses) == {"maarco: simulator", "maarco: drive left", "maarco: drive right"}
    simulator = statuses["maarco: simulator"]
    assert simulator.level == DiagnosticStatus.WARN and "thrust forced to zero" in simulator.message
    assert simulator.hardware_id == "maarco" and {v.key for v in simulator.values} >= {"real-time factor"}
    assert (arrays[0].header.stamp.sec, arrays[0].header.stamp.nanosec) == (2, 0)  # 1 s of sim time after the start


def test_markers_and_a_robot_description_whose_links_are_those_of_tf_static(
    ros_peer: RosPeer, ros_env, tmp_path
) -> None:  # type: ignore[no-untyped-def]
    import xml.etree.ElementTree as ET

    from rclpy.qos import DurabilityPolicy
    from std_msgs.msg import String
    from tf2_msgs.msg import TFMessage
    from visualization_msgs.msg import MarkerArray

    markers: list[MarkerArray] = []
    ros_peer.node.create_subscription(MarkerArray, "/maarco/markers", markers.append, QOS)
    _run(ros_peer, ros_env, tmp_path, lambda k: (1.0, 1.0, 0.0, 0.0), 30)
    ros_peer.spin_until(lambda: len(markers) >= 5, 5)
    assert len(markers) >= 5 and {m.ns for m in markers[-1].markers} >= {
        "maarco/console",
        "maarco/drives",
        "maarco/fill",
        "maarco/thrust",
    }
    latched = QoSProfile(
        depth=1,
        history=HistoryPolicy.KEEP_LAST,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL,
    )
    sim = start_node("maarco_sim.sim_node", ros_env, {"paused": True}, tmp_path)
    descriptions: list[String] = []
    static: list[TFMessage] = []
    try:
        assert ros_peer.spin_until(
            lambda: "/maarco/robot_description" in dict(ros_peer.node.get_topic_names_and_types()), 30
        )
        ros_peer.node.create_subscription(String, "/maarco/robot_description", descriptions.append, latched)
        ros_peer.node.create_subscription(TFMessage, "/tf_static", static.append, latched)
        assert ros_peer.spin_until(lambda: bool(descriptions) and bool(static), 30), stop(sim)
    finally:
        stop(sim)
    links = {link.get("name") for link in ET.fromstring(descriptions[0].data).iter("link")}
    under_body = {t.child_frame_id for t in static[0].transforms if t.header.frame_id == "base_link"}
    assert links == {"base_link"} | under_body


def test_an_injected_fault_acts_and_shows_in_drive_state_and_as_a_diagnostics_error(
    ros_peer: RosPeer, ros_env, tmp_path
) -> None:  # type: ignore[no-untyped-def]
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

    from maarco_msgs.msg import DriveFaults
    from maarco_ros.qos import LATCHED

    arrays: list[DiagnosticArray] = []
    ros_peer.node.create_subscription(DiagnosticArray, "/diagnostics", arrays.append, QOS)
    faults_pub = ros_peer.node.create_publisher(DriveFaults, "/maarco/faults", LATCHED)
    bad, good = DriveFaults(), DriveFaults()
    bad.thrust_efficiency = [2.0, 1.0]
    good.thrust_efficiency, good.ballast_leak = [0.5, 1.0], [0.0, 1e-6]

    def command(k: int) -> tuple[float, ...]:
        if k in (5, 10):
            faults_pub.publish(bad if k == 5 else good)
        return (1.0, 1.0, 0.0, 0.0)

    driver, log = _run(ros_peer, ros_env, tmp_path, command, 160)
    ros_peer.spin_until(lambda: len(arrays) >= 2, 5)
    last = driver.states[-1]
    assert last.thrust_efficiency.tolist() == [0.5, 1.0] and last.ballast_leak.tolist() == [0.0, 1e-6]
    assert (last.thrust_left, last.thrust_right) == (0.5, 1.0) and last.ballast_right < 0.0
    drives = {s.name: s for s in arrays[-1].status}
    left, right = drives["maarco: drive left"], drives["maarco: drive right"]
    assert left.level == DiagnosticStatus.ERROR and left.message == "fault: thrust efficiency 0.5"
    assert right.level == DiagnosticStatus.ERROR and right.message == "fault: ballast leak 1e-06 m^3/s"
    assert "rejected faults: thrust_efficiency must be in [0, 1], got 2.0" in log
    assert "faults injected at t = " in log and "left: thrust efficiency 0.5; right: ballast leak" in log


def test_the_realistic_preset_reports_fills_screw_rates_and_the_water_current(
    ros_peer: RosPeer, ros_env, tmp_path
) -> None:  # type: ignore[no-untyped-def]
    from geometry_msgs.msg import Vector3Stamped

    from maarco_ros.qos import LATCHED

    currents: list[Vector3Stamped] = []
    ros_peer.node.create_subscription(Vector3Stamped, "/maarco/water_current", currents.append, QOS)
    mean_pub = ros_peer.node.create_publisher(Vector3Stamped, "/maarco/water_current/mean", LATCHED)
    new_mean, bad_mean = Vector3Stamped(), Vector3Stamped()
    new_mean.header.frame_id, new_mean.vector.y = "odom", 0.05
    bad_mean.header.frame_id = "map"

    def command(k: int) -> tuple[float, ...]:
        if k in (5, 10):
            mean_pub.publish(bad_mean if k == 5 else new_mean)
        return (0.5, 0.5, -0.5, -0.5)  # forward, and heavier: the pumps fill the drums

    driver, log = _run(ros_peer, ros_env, tmp_path, command, 120, preset="realistic", current_mean=[0.02, 0.0, 0.0])
    ros_peer.spin_until(lambda: len(currents) >= 10, 5)
    last = driver.states[-1]
    assert min(last.rotation_rate) > 0.0 and last.ballast_fill[0] > 0.5 and last.ballast_fill[1] > 0.5
    assert last.ballast_left < 0.0  # heavier: the static net buoyancy of the water taken in
    assert currents[0].header.frame_id == "odom" and currents[0].vector.x == pytest.approx(0.02)
    assert (currents[-1].vector.x, currents[-1].vector.y) == pytest.approx((0.0, 0.05))  # the new mean
    assert "rejected water current mean" in log


def test_the_sliding_mass_follows_its_set_point_and_bad_ones_are_rejected(ros_peer: RosPeer, ros_env, tmp_path) -> None:  # type: ignore[no-untyped-def]
    from maarco_msgs.msg import SlidingMassCommand, SlidingMassState

    states: list[SlidingMassState] = []
    ros_peer.node.create_subscription(SlidingMassState, "/maarco/sliding_mass_state", states.append, QOS)
    mass_pub = ros_peer.node.create_publisher(SlidingMassCommand, "/maarco/sliding_mass_cmd", QOS)

    def command(k: int) -> tuple[float, ...]:
        if k in (5, 10):
            set_point = SlidingMassCommand()
            set_point.position = math.nan if k == 5 else 0.5  # beyond the travel: clipped
            mass_pub.publish(set_point)
        return (0.0, 0.0, 0.0, 0.0)

    driver, log = _run(ros_peer, ros_env, tmp_path, command, 150, sliding_mass=True)
    ros_peer.spin_until(lambda: len(states) >= 140, 5)
    last = states[-1]
    assert last.header.frame_id == "base_link" and last.command == 0.08 and last.saturated
    assert last.rejected_commands == 1 and "rejected sliding mass command nan" in log
    assert 0.0 < last.position < 0.08 and 0.0 < last.velocity <= 0.05  # on its way at the servo's rate
    pitch = 2.0 * math.asin(driver.odom[-1].pose.pose.orientation.y)  # nose down as the CG moves forward
    assert pitch > 0.01


def test_a_sliding_mass_command_without_the_mass_is_a_warning(ros_peer: RosPeer, ros_env, tmp_path) -> None:  # type: ignore[no-untyped-def]
    from maarco_msgs.msg import SlidingMassCommand

    mass_pub = ros_peer.node.create_publisher(SlidingMassCommand, "/maarco/sliding_mass_cmd", QOS)

    def command(k: int) -> tuple[float, ...]:
        if k == 5:
            mass_pub.publish(SlidingMassCommand(position=0.02))
        return (0.0, 0.0, 0.0, 0.0)

    driver, log = _run(ros_peer, ros_env, tmp_path, command, 30)
    assert "sliding mass command ignored: sim_node runs without sliding_mass" in log
    assert all(math.isfinite(o.pose.pose.position.z) for o in driver.odom)


def test_rate_commands_drive_the_screws_on_the_ground_and_drive_state_reports_the_contact(
    ros_peer: RosPeer, ros_env, tmp_path
) -> None:  # type: ignore[no-untyped-def]
    """sim_node with a world of sandy loam: a DriveRateCommand makes the screws turn at its rates
    and the rover drive ahead; DriveState gives the drums' load, sinkage and slip and the medium;
    a NaN rate is rejected and logged, and the last valid rates kept."""
    from maarco_msgs.msg import DriveRateCommand

    world = tmp_path / "loam.yaml"
    world.write_text("ground: {plane: {z0: 5.0}, material: sandy_loam}\n")  # 3 m above the water (surface_z 2)
    rates_pub = ros_peer.node.create_publisher(DriveRateCommand, "/maarco/drive_rate_cmd", QOS)

    def command(k: int) -> None:
        """Answers odometry k, stamped 1 s + (k - 1) x 20 ms (the Driver calls this before any other
        subscription of the peer may have seen that odometry, so the stamp is computed, not looked up)."""
        rate = DriveRateCommand()
        rate.header.stamp.sec, rate.header.stamp.nanosec = divmod(10**9 + (k - 1) * 20_000_000, 10**9)
        rate.rate_left = rate.rate_right = math.nan if k == 50 else 9.0  # beyond screw_n_max: clipped
        rates_pub.publish(rate)

    params = {
        "preset": "realistic",
        "world": str(world),
        "initial_pose": [0.0, 0.0, 5.0665, 0.0, 0.0, 0.0],  # set down on it
        "drive_mount_z": -0.05,
    }
    driver, log = _run(ros_peer, ros_env, tmp_path, command, 200, **params)
    last = driver.states[-1]
    assert last.rate_commanded == [True, True] and last.thrust_left_saturated and last.thrust_right_saturated
    assert last.rotation_rate.tolist() == pytest.approx([5.0, 5.0], abs=1e-3)  # screw_n_max
    assert last.ground_contact == [True, True] and last.medium == DriveState.MEDIUM_GROUND
    assert sum(last.ground_load) == pytest.approx(6.457 * 9.81, rel=0.05) and 0.0 < max(last.sinkage) < 0.005
    assert last.rejected_commands == 1 and "rejected drive rate command [nan, nan" in log
    assert driver.odom[-1].pose.pose.position.x > 0.2, "it drives ahead on its screws"


def test_under_an_ice_sheet_drive_state_says_under_ice(ros_peer: RosPeer, ros_env, tmp_path) -> None:  # type: ignore[no-untyped-def]
    """sim_node with a world of floating ice: the land vehicle, its drums empty and upside down
    just under the sheet, rises against its underside, and DriveState says so."""
    world = tmp_path / "arctic.yaml"
    world.write_text("ice: {thickness: 0.5, leads: [{centre: [5.0, 0.0], radius: 1.0}]}\n")
    underside = 2.0 - 0.5 * 917.0 / 1000.0  # surface_z 2, the vehicle's water 1000 kg/m^3
    params = {
        "preset": "realistic",
        "world": str(world),
        "initial_pose": [0.0, 0.0, underside - 0.15, math.pi, 0.0, 0.0],  # the drums' tips a few cm under it
        "initial_fill": [0.0, 0.0],
        "drive_mount_z": -0.05,
    }
    driver, _ = _run(ros_peer, ros_env, tmp_path, lambda k: (0.0, 0.0, 0.0, 0.0), 150, **params)
    last = driver.states[-1]
    assert last.ground_contact == [True, True] and last.medium == DriveState.MEDIUM_UNDER_ICE
    assert last.ground_load[0] == pytest.approx(last.ground_load[1], rel=1e-3) and last.ground_load[0] > 1.0
    odom = driver.odom[-1]
    assert driver.odom[0].pose.pose.position.z < odom.pose.pose.position.z < underside  # it rose against it
    assert abs(odom.pose.pose.orientation.x) == pytest.approx(1.0, abs=1e-3)  # upside down
