"""controller_node in a real process against a real sim_node process, fed a Path by this test."""

import math
import pathlib
import subprocess

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry, Path
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from support import RosPeer, start_node, stop

from maarco_msgs.msg import DriveCommand, DriveRateCommand, DriveState, TrackingStatus
from maarco_ros.qos import LATCHED

pytestmark = pytest.mark.usefixtures("executor")  # NodeSpinner; rclpy's executor too where marked
QOS = QoSProfile(depth=100, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE)


def _path(frame: str, x_end: float, stamps: list[float]) -> Path:
    path = Path()
    path.header.frame_id = frame
    for k, t in enumerate(stamps):
        pose = PoseStamped()
        pose.header.frame_id = frame
        pose.header.stamp.sec, pose.header.stamp.nanosec = int(t), round((t % 1) * 1e9)
        s = k / (len(stamps) - 1)
        pose.pose.position.x = x_end * (10 * s**3 - 15 * s**4 + 6 * s**5)
        pose.pose.orientation.w = 1.0
        path.poses.append(pose)
    return path


@pytest.mark.both_spinners
def _odometry(sec: int) -> Odometry:
    """An odometry at rest at the origin, stamped sec [s]."""
    msg = Odometry()
    msg.header.stamp.sec, msg.pose.pose.orientation.w = sec, 1.0
    return msg


def _gated_controller(
    ros_peer: RosPeer, ros_env: dict[str, str], tmp_path: pathlib.Path, **params: object
) -> tuple[subprocess.Popen[str], list[DriveCommand]]:
    """controller_node with wait_for_recorder (and `params`), this peer reading its drive_cmd and
    sending it one odometry stamped 3 s once it has matched: (the node's process, the commands)."""
    controller = start_node(
        "maarco_control.controller_node",
        ros_env,
        {"use_sim_time": False, "wait_for_recorder": True, **params},
        tmp_path,
    )
    commands: list[DriveCommand] = []
    ros_peer.node.create_subscription(DriveCommand, "/maarco/drive_cmd", commands.append, QOS)
    odom_pub = ros_peer.node.create_publisher(Odometry, "/maarco/odom", QOS)
    assert ros_peer.spin_until(lambda: odom_pub.get_subscription_count() == 1, 30), stop(controller)
    odom_pub.publish(_odometry(3))
    return controller, commands


def test_tracks_a_path_and_rejects_a_bad_one(ros_peer: RosPeer, ros_env, tmp_path) -> None:  # type: ignore[no-untyped-def]
    odom: list[Odometry] = []
    status: list[TrackingStatus] = []
    node = ros_peer.node
    node.create_subscription(Odometry, "/maarco/odom", odom.append, QOS)
    node.create_subscription(TrackingStatus, "/maarco/tracking", status.append, QOS)
    path_pub = node.create_publisher(Path, "/maarco/reference", LATCHED)
    path_pub.publish(_path("odom", 0.2, [1.0 + 0.05 * k for k in range(81)]))  # 4 s to x = 0.2 m
    controller = start_node("maarco_control.controller_node", ros_env, {"use_sim_time": True}, tmp_path)
    assert ros_peer.spin_until(lambda: path_pub.get_subscription_count() >= 1, 30), stop(controller)
    sim = start_node("maarco_sim.sim_node", ros_env, {"wait_for_subscribers": 2}, tmp_path)
    try:
        assert ros_peer.spin_until(lambda: len(odom) > 100, 60), stop(controller)
        # A Path in the wrong frame, and one with stamps going backwards: both rejected.
        assert status[-1].has_reference
        path_pub.publish(_path("map", -1.0, [1.0, 2.0, 3.0]))
        assert ros_peer.spin_until(lambda: len(odom) > 150, 30)
        path_pub.publish(_path("odom", -1.0, [1.0, 3.0, 2.0]))
        assert ros_peer.spin_until(lambda: len(odom) > 300, 30)
    finally:
        controller_log = stop(controller)
        stop(sim)
    final = odom[-1].pose.pose.position
    assert final.x == pytest.approx(0.2, abs=1e-3), controller_log
    assert abs(final.y) < 1e-3 and abs(final.y) < 1e-3 and abs(final.z) < 1e-3
    assert all(math.isfinite(s.position_error_norm) for s in status)
    assert max(s.position_error_norm for s in status) < 1e-3
    assert status[-1].has_reference and not any(status[-1].saturated)
    assert "frame_id is 'map'" in controller_log
    assert "not strictly increasing" in controller_log


@pytest.mark.both_spinners
def test_malformed_odometry_is_rejected_and_good_odometry_answered(ros_peer: RosPeer, ros_env, tmp_path) -> None:  # type: ignore[no-untyped-def]
    """Bytes on odom that are no Odometry are a logged rejection; the next valid one is answered."""
    controller = start_node("maarco_control.controller_node", ros_env, {"use_sim_time": False}, tmp_path)
    commands: list[DriveCommand] = []
    ros_peer.node.create_subscription(DriveCommand, "/maarco/drive_cmd", commands.append, QOS)
    odom_pub = ros_peer.node.create_publisher(Odometry, "/maarco/odom", QOS)
    good = _odometry(5)
    try:
        assert ros_peer.spin_until(lambda: odom_pub.get_subscription_count() == 1, 30), stop(controller)
        odom_pub.publish(b"\x00\x01\x00\x00" + bytes(40))  # a string length of 0: not CDR of an Odometry
        odom_pub.publish(good)
        assert ros_peer.spin_until(lambda: len(commands) == 1, 30), stop(controller)
    finally:
        log = stop(controller)
    assert commands[0].header.stamp.sec == 5 and math.isfinite(commands[0].thrust_left)
    assert "rejected odometry: nav_msgs/msg/Odometry: bad string length 0" in log


def test_wait_for_reference_answers_the_latest_odometry_on_it(ros_peer: RosPeer, ros_env, tmp_path) -> None:  # type: ignore[no-untyped-def]
    """With wait_for_reference, odometry before any Path is not answered; when the Path comes, the
    latest odometry is answered on it (how a scenario run starts on its reference)."""
    params = {"use_sim_time": False, "wait_for_reference": True}
    controller = start_node("maarco_control.controller_node", ros_env, params, tmp_path)
    commands: list[DriveCommand] = []
    status: list[TrackingStatus] = []
    ros_peer.node.create_subscription(DriveCommand, "/maarco/drive_cmd", commands.append, QOS)
    ros_peer.node.create_subscription(TrackingStatus, "/maarco/tracking", status.append, QOS)
    odom_pub = ros_peer.node.create_publisher(Odometry, "/maarco/odom", QOS)
    path_pub = ros_peer.node.create_publisher(Path, "/maarco/reference", LATCHED)
    try:
        assert ros_peer.spin_until(lambda: odom_pub.get_subscription_count() == 1, 30), stop(controller)
        for sec in (1, 2):
            odom_pub.publish(_odometry(sec))
        ros_peer.spin_until(lambda: False, 0.5)
        assert commands == []
        path_pub.publish(_path("odom", 0.2, [1.0 + 0.05 * k for k in range(41)]))
        assert ros_peer.spin_until(lambda: len(status) == 1, 30), stop(controller)
    finally:
        stop(controller)
    assert [c.header.stamp.sec for c in commands] == [2]
    assert status[0].has_reference


def test_the_start_gate_holds_the_first_odometry_until_the_outputs_have_matched(
    ros_peer: RosPeer, ros_env, tmp_path
) -> None:  # type: ignore[no-untyped-def]
    """With wait_for_recorder, odometry is not answered while drive_cmd has one subscriber and
    tracking none; once a second reader of drive_cmd and readers of tracking and diagnostics have
    matched, the held odometry is answered, once (a recorder misses no first command)."""
    controller, commands = _gated_controller(ros_peer, ros_env, tmp_path)
    try:
        ros_peer.spin_until(lambda: False, 1.0)
        assert commands == []  # one reader of drive_cmd, none of tracking: held
        recorded: list[DriveCommand] = []
        status: list[TrackingStatus] = []
        ros_peer.node.create_subscription(DriveCommand, "/maarco/drive_cmd", recorded.append, QOS)
        ros_peer.node.create_subscription(TrackingStatus, "/maarco/tracking", status.append, QOS)
        ros_peer.node.create_subscription(DiagnosticArray, "/diagnostics", lambda _: None, QOS)
        assert ros_peer.spin_until(lambda: len(commands) == len(recorded) == len(status) == 1, 30), stop(controller)
    finally:
        stop(controller)
    assert commands[0].header.stamp.sec == recorded[0].header.stamp.sec == 3


def test_the_odometry_watchdog_counts_on_the_nodes_clock(ros_peer: RosPeer, ros_env, tmp_path) -> None:  # type: ignore[no-untyped-def]
    """Under use_sim_time a paused simulation (its clock stands) has lost nothing: no WARN; on wall
    time, odometry that stops is a loss: WARN after odom_timeout."""
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient

    odometry: list[Odometry] = []
    ros_peer.node.create_subscription(Odometry, "/maarco/odom", odometry.append, QOS)
    controller = start_node("maarco_control.controller_node", ros_env, {"use_sim_time": True}, tmp_path)
    sim = start_node("maarco_sim.sim_node", ros_env, {"time_mode": "realtime", "wait_for_subscribers": 2}, tmp_path)
    client = AsyncParameterClient(ros_peer.node, "/maarco/sim_node")

    def set_paused(value: bool) -> None:
        assert ros_peer.spin_until(client.services_are_ready, 30), stop(sim)
        future = client.set_parameters([Parameter("paused", value=value)])
        assert ros_peer.spin_until(future.done, 30) and future.result().results[0].successful

    try:
        assert ros_peer.spin_until(lambda: len(odometry) > 20, 60), stop(sim)
        set_paused(True)
        ros_peer.spin_until(lambda: False, 2.5)  # 2.5 wall s, twice odom_timeout
        set_paused(False)
        count = len(odometry)
        assert ros_peer.spin_until(lambda: len(odometry) > count + 10, 30), stop(sim)
    finally:
        stop(sim)
        log = stop(controller)
    assert "no odometry for" not in log, log
    wall_clock = start_node("maarco_control.controller_node", ros_env, {"use_sim_time": False}, tmp_path)
    publisher = ros_peer.node.create_publisher(Odometry, "/maarco/odom", QOS)
    try:
        assert ros_peer.spin_until(lambda: publisher.get_subscription_count() >= 2, 30), stop(wall_clock)  # and ours
        message = _odometry(0)
        for _ in range(5):  # (one sent as the match completes may be missed)
            publisher.publish(message)
            ros_peer.spin_until(lambda: False, 0.1)
        ros_peer.spin_until(lambda: False, 2.5)
    finally:
        log = stop(wall_clock)
    assert "no odometry for 1.0 s: not commanding until it returns" in log, log


def test_on_land_each_odometry_is_answered_with_its_drive_states_medium(ros_peer: RosPeer, ros_env, tmp_path) -> None:  # type: ignore[no-untyped-def]
    """With land: an odometry waits for the DriveState of its stamp (its own topic); on the ground
    the answer is a DriveRateCommand, in the water (once off the ground for land_hold_time) a
    DriveCommand; a DriveState with an unknown medium is a logged rejection."""
    controller = start_node("maarco_control.controller_node", ros_env, {"use_sim_time": False, "land": True}, tmp_path)
    commands: list[DriveCommand] = []
    rates: list[DriveRateCommand] = []
    node = ros_peer.node
    node.create_subscription(DriveCommand, "/maarco/drive_cmd", commands.append, QOS)
    node.create_subscription(DriveRateCommand, "/maarco/drive_rate_cmd", rates.append, QOS)
    odom_pub = node.create_publisher(Odometry, "/maarco/odom", QOS)
    state_pub = node.create_publisher(DriveState, "/maarco/drive_state", QOS)

    def drive_state(sec: int, medium: int) -> DriveState:
        msg = DriveState()
        msg.header.stamp.sec, msg.medium = sec, medium
        return msg

    try:
        assert ros_peer.spin_until(
            lambda: odom_pub.get_subscription_count() == 1 and state_pub.get_subscription_count() == 1, 30
        ), stop(controller)
        odom_pub.publish(_odometry(4))
        ros_peer.spin_until(lambda: False, 0.5)
        assert commands == [] and rates == []  # waiting for its DriveState
        state_pub.publish(drive_state(4, DriveState.MEDIUM_GROUND))
        assert ros_peer.spin_until(lambda: len(rates) == 1, 30), stop(controller)
        state_pub.publish(drive_state(5, 9))
        state_pub.publish(drive_state(6, DriveState.MEDIUM_WATER))
        odom_pub.publish(_odometry(6))  # off the ground for less than land_hold_time: still the land law
        assert ros_peer.spin_until(lambda: len(rates) == 2, 30), stop(controller)
        state_pub.publish(drive_state(7, DriveState.MEDIUM_WATER))
        odom_pub.publish(_odometry(7))
        assert ros_peer.spin_until(lambda: len(commands) == 1, 30), stop(controller)
    finally:
        log = stop(controller)
    assert [r.header.stamp.sec for r in rates] == [4, 6] and commands[0].header.stamp.sec == 7
    assert "rejected drive state: medium 9" in log


def test_the_start_gate_gives_up_on_a_recorder_that_does_not_come(ros_peer: RosPeer, ros_env, tmp_path) -> None:  # type: ignore[no-untyped-def]
    """With wait_for_recorder and no recorder, the held odometry is answered after
    recorder_wait_max, with a WARN naming the topics no recorder matched (never a silent hang)."""
    controller, commands = _gated_controller(ros_peer, ros_env, tmp_path, recorder_wait_max=1.0)
    try:
        assert ros_peer.spin_until(lambda: len(commands) == 1, 30), stop(controller)
    finally:
        log = stop(controller)
    assert commands[0].header.stamp.sec == 3
    assert "no recorder matched /maarco/drive_cmd, /maarco/tracking, /diagnostics within 1 s" in log
