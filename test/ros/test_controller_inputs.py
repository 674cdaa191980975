"""goal_pose, cmd_vel and cmd_wrench sent to controller_node (a real process, against a real
sim_node process or this test's odometry) by a client that uses only standard message packages."""

import math

import numpy as np
import pytest
from geometry_msgs.msg import PoseStamped, Twist, WrenchStamped
from nav_msgs.msg import Odometry, Path
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from support import RosPeer, start_node, stop

from maarco_control.allocation import allocate
from maarco_msgs.msg import DriveCommand, TrackingStatus
from maarco_ros.qos import LATCHED
from maarco_sim.model import VehicleModel
from maarco_sim.model.kinematics import euler_from_quaternion, quaternion_from_euler

QOS = QoSProfile(depth=1000, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE)


def _goal(frame: str, x: float, z: float, quaternion_xyzw: tuple[float, float, float, float]) -> PoseStamped:
    goal = PoseStamped()
    goal.header.frame_id = frame
    goal.pose.position.x, goal.pose.position.z = x, z
    o = goal.pose.orientation
    o.x, o.y, o.z, o.w = (float(v) for v in quaternion_xyzw)
    return goal


def _stamp(msg: Odometry | Path | TrackingStatus) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def _euler(odom: Odometry) -> np.ndarray:
    o = odom.pose.pose.orientation
    return euler_from_quaternion([o.w, o.x, o.y, o.z])


def test_a_goal_pose_is_planned_published_and_reached(ros_peer: RosPeer, ros_env, tmp_path) -> None:  # type: ignore[no-untyped-def]
    node = ros_peer.node
    odom: list[Odometry] = []
    plans: list[Path] = []
    status: list[TrackingStatus] = []
    node.create_subscription(Odometry, "/maarco/odom", odom.append, QOS)
    node.create_subscription(Path, "/maarco/reference", plans.append, LATCHED)
    node.create_subscription(TrackingStatus, "/maarco/tracking", status.append, QOS)
    goal_pub = node.create_publisher(PoseStamped, "/maarco/goal_pose", 10)  # as RViz's goal tool: reliable
    controller = start_node("maarco_control.controller_node", ros_env, {"use_sim_time": True}, tmp_path)
    sim = start_node("maarco_sim.sim_node", ros_env, {"wait_for_subscribers": 2}, tmp_path)
    try:
        assert ros_peer.spin_until(lambda: len(odom) > 20 and goal_pub.get_subscription_count() >= 1, 60), stop(sim)
        for bad in (
            _goal("map", 0.5, -0.3, (0, 0, 0, 1)),
            _goal("odom", math.nan, -0.3, (0, 0, 0, 1)),
            _goal("odom", 0.5, -0.3, (0, 0, 0, 0)),
        ):
            goal_pub.publish(bad)
        count = len(odom)
        assert ros_peer.spin_until(lambda: len(odom) > count + 20, 30)
        assert plans == [] and status[-1].mode == TrackingStatus.MODE_HOLD  # every bad goal rejected
        goal_pub.publish(_goal("odom", 0.5, -0.3, (0, 0, 0, 1)))
        assert ros_peer.spin_until(lambda: len(plans) == 1, 30), stop(controller)
        end = _stamp(plans[0].poses[-1])
        assert ros_peer.spin_until(lambda: _stamp(odom[-1]) > end + 2.0, 120), stop(controller)
    finally:
        controller_log = stop(controller)
        stop(sim)
    reached = next(o for o in odom if _stamp(o) >= end + 2.0)
    p = reached.pose.pose.position
    assert math.dist((p.x, p.y, p.z), (0.5, 0.0, -0.3)) < 0.01, controller_log
    assert np.max(np.abs(_euler(reached))) < 0.01
    assert plans[0].header.frame_id == "odom" and len(plans[0].poses) > 10
    assert end - _stamp(plans[0].poses[0]) == pytest.approx(1.875 * math.hypot(0.5, 0.3) / 0.2, abs=1e-6)
    assert status[-1].mode == TrackingStatus.MODE_GOAL and status[-1].has_reference
    problems = ("frame_id is 'map', expected 'odom'", "position is not finite", "orientation quaternion has norm 0")
    for problem in problems:
        assert f"rejected goal_pose: {problem}" in controller_log


def test_cmd_vel_moves_the_vehicle_then_it_holds(ros_peer: RosPeer, ros_env, tmp_path) -> None:  # type: ignore[no-untyped-def]
    """Realtime (at twice real time), as teleop is used: 0.1 m/s surge at 20 Hz (sim time) for 5 s,
    then a stop."""
    node = ros_peer.node
    odom: list[Odometry] = []
    teleop = node.create_publisher(Twist, "/maarco/cmd_vel", 10)
    surge, stop_twist, bad = Twist(), Twist(), Twist()
    surge.linear.x, bad.angular.z = 0.1, math.nan
    sent = {"start": None, "next": 0.0, "stopped": False, "count": 0}

    def on_odom(msg: Odometry) -> None:
        odom.append(msg)
        t = _stamp(msg)
        if sent["start"] is None or sent["stopped"] or t < sent["next"]:
            return
        if t - sent["start"] >= 5.0:
            teleop.publish(stop_twist)
            sent["stopped"] = True
            return
        sent["count"] += 1
        teleop.publish(bad if sent["count"] == 50 else surge)  # one NaN mid-stream
        sent["next"] = t + 0.05

    node.create_subscription(Odometry, "/maarco/odom", on_odom, QOS)
    controller = start_node("maarco_control.controller_node", ros_env, {"use_sim_time": True}, tmp_path)
    sim = start_node(
        "maarco_sim.sim_node",
        ros_env,
        {"time_mode": "realtime", "real_time_factor": 2.0, "wait_for_subscribers": 2},
        tmp_path,
    )
    try:
        assert ros_peer.spin_until(lambda: len(odom) > 20 and teleop.get_subscription_count() >= 1, 60), stop(sim)
        sent["start"] = sent["next"] = _stamp(odom[-1])
        assert ros_peer.spin_until(lambda: sent["stopped"], 30), stop(controller)
        stopped_at = _stamp(odom[-1])
        assert ros_peer.spin_until(lambda: _stamp(odom[-1]) > stopped_at + 7.0, 30), stop(controller)
    finally:
        controller_log = stop(controller)
        stop(sim)
    final = odom[-1].pose.pose.position
    assert final.x == pytest.approx(0.5, abs=0.02), controller_log
    assert abs(final.y) < 0.01 and abs(final.z) < 0.01
    second_before = next(o for o in odom if _stamp(o) >= _stamp(odom[-1]) - 1.0).pose.pose.position
    assert abs(final.x - second_before.x) < 2e-3  # holding its pose
    assert "rejected cmd_vel: angular is not finite" in controller_log


def test_cmd_wrench_is_allocated_and_a_bad_one_keeps_the_previous(ros_peer: RosPeer, ros_env, tmp_path) -> None:  # type: ignore[no-untyped-def]
    node = ros_peer.node
    commands: list[DriveCommand] = []
    status: list[TrackingStatus] = []
    command_sub = node.create_subscription(DriveCommand, "/maarco/drive_cmd", commands.append, QOS)
    status_sub = node.create_subscription(TrackingStatus, "/maarco/tracking", status.append, QOS)
    odom_pub = node.create_publisher(Odometry, "/maarco/odom", QOS)
    wrench_pub = node.create_publisher(WrenchStamped, "/maarco/cmd_wrench", 10)
    controller = start_node("maarco_control.controller_node", ros_env, {"use_sim_time": False}, tmp_path)
    roll, pitch = 0.1, -0.05
    qw, qx, qy, qz = quaternion_from_euler(roll, pitch, 0.3)

    def send_odometry(sec: int, nanosec: int, first: bool = False) -> int:
        """One odometry, answered; the first is re-sent until answered (sent as the match completes,
        it may be missed; the same stamp again is answered again, so only the first)."""
        msg = Odometry()
        msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
        o = msg.pose.pose.orientation
        o.x, o.y, o.z, o.w = qx, qy, qz, qw
        count = len(commands)
        for _ in range(30 if first else 1):
            odom_pub.publish(msg)
            if ros_peer.spin_until(lambda: len(commands) > count and len(status) > count, 1.0 if first else 30.0):
                return count
        raise AssertionError(stop(controller))

    def send_wrench(frame: str, force: tuple[float, float, float], torque: tuple[float, float, float]) -> None:
        msg = WrenchStamped()
        msg.header.frame_id = frame
        msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z = force
        msg.wrench.torque.x, msg.wrench.torque.y, msg.wrench.torque.z = torque
        wrench_pub.publish(msg)
        ros_peer.spin_until(lambda: False, 0.3)  # delivered before the next odometry

    try:
        pubs, subs = (odom_pub, wrench_pub), (command_sub, status_sub)

        def matched() -> bool:
            return all(p.get_subscription_count() == 1 for p in pubs) and all(
                s.get_publisher_count() == 1 for s in subs
            )

        assert ros_peer.spin_until(matched, 30), stop(controller)
        send_odometry(1, 0, first=True)
        del commands[1:], status[1:]  # (an answer to a re-sent first one)
        send_wrench("base_link", (2.0, 0.0, 0.5), (0.02, 0.0, -0.05))
        send_odometry(1, 20_000_000)
        send_wrench("odom", (9.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        send_wrench("base_link", (math.nan, 0.0, 0.0), (0.0, 0.0, 0.0))
        send_odometry(1, 40_000_000)
        send_odometry(2, 0)  # 0.98 s after the wrench: timed out, holding station
    finally:
        log = stop(controller)
    model = VehicleModel()
    wrench = np.array([2.0, 0.0, 0.5, 0.02, 0.0, -0.05])
    expected = allocate(wrench, roll, pitch, model.params.d_hd, model.coeff.thrust_max, model.coeff.ballast_max).u
    for command in commands[1:3]:
        got = [command.thrust_left, command.thrust_right, command.ballast_left, command.ballast_right]
        np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12)
    assert [s.mode for s in status] == [
        TrackingStatus.MODE_HOLD,
        TrackingStatus.MODE_WRENCH,
        TrackingStatus.MODE_WRENCH,
        TrackingStatus.MODE_HOLD,
    ]
    assert "rejected cmd_wrench: frame_id is 'odom', expected 'base_link'" in log
    assert "rejected cmd_wrench: force is not finite" in log


def test_with_water_ballast_mass_the_controller_takes_the_fills_from_drive_state(
    ros_peer: RosPeer, ros_env, tmp_path
) -> None:  # type: ignore[no-untyped-def]
    from maarco_msgs.msg import DriveState

    node = ros_peer.node
    commands: list[DriveCommand] = []
    command_sub = node.create_subscription(DriveCommand, "/maarco/drive_cmd", commands.append, QOS)
    odom_pub = node.create_publisher(Odometry, "/maarco/odom", QOS)
    state_pub = node.create_publisher(DriveState, "/maarco/drive_state", QOS)
    params = {"use_sim_time": False, "water_ballast_mass": True}
    controller = start_node("maarco_control.controller_node", ros_env, params, tmp_path)

    def answer(sec: int) -> DriveCommand:
        msg = Odometry()
        msg.header.stamp.sec = sec
        msg.pose.pose.orientation.w = 1.0
        msg.twist.twist.linear.x = 0.1  # moving: the law's inertial terms matter
        count = len(commands)
        odom_pub.publish(msg)
        assert ros_peer.spin_until(lambda: len(commands) > count, 30), stop(controller)
        return commands[-1]

    try:

        def matched() -> bool:
            return (
                odom_pub.get_subscription_count() == 1
                and state_pub.get_subscription_count() == 1
                and (command_sub.get_publisher_count() == 1)
            )

        assert ros_peer.spin_until(matched, 30), stop(controller)
        answer(1)  # the hold pose is taken here
        trim = answer(2)
        full = DriveState()
        full.ballast_fill = [1.0, 1.0]
        state_pub.publish(full)
        ros_peer.spin_until(lambda: False, 0.3)
        heavier = answer(3)
    finally:
        stop(controller)
    assert heavier.thrust_left != trim.thrust_left  # the law's model now carries a litre more per drum
