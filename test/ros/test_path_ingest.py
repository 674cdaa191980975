"""A long Path is taken off the control loop: controller_node and sim_node in real processes, in
realtime mode, fed a 100,000-pose Path by this test."""

import numpy as np
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry, Path
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from support import RosPeer, start_node, stop

from maarco_msgs.msg import TrackingStatus
from maarco_ros.qos import LATCHED

QOS = QoSProfile(depth=1000, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE)


def test_a_100000_pose_path_in_realtime_stalls_no_control_cycle(ros_peer: RosPeer, ros_env, tmp_path) -> None:  # type: ignore[no-untyped-def]
    """The Path is decoded and interpolated off the control loop: the simulator never times its
    command out, the odometry keeps its sim-time grid, and the new reference takes over. The Path
    is serialized before the nodes start, so that building it does not load the machine while the
    run is watched. The simulator runs at a quarter of real time, so that a loaded machine (another
    suite beside this one) may hold a process off the CPU for up to 2 s of wall time before the
    0.5 s (sim) command timeout can fire."""
    from rclpy.serialization import serialize_message

    from maarco_msgs.msg import DriveState

    start_ns = 4_000_000_000  # the reference starts at 4 s of sim time (the simulator starts at 1 s)
    long_path = Path()
    long_path.header.frame_id = "odom"
    for k in range(100_000):  # 100 s at 1 kHz
        pose = PoseStamped()
        pose.header.frame_id = "odom"
        pose.header.stamp.sec, pose.header.stamp.nanosec = divmod(start_ns + 1_000_000 * k, 10**9)
        pose.pose.position.x = 1e-5 * k
        pose.pose.orientation.w = 1.0
        long_path.poses.append(pose)
    data = serialize_message(long_path)
    del long_path
    sim = start_node("maarco_sim.sim_node", ros_env, {"time_mode": "realtime", "real_time_factor": 0.25}, tmp_path)
    controller = start_node("maarco_control.controller_node", ros_env, {"use_sim_time": True}, tmp_path)
    states: list[DriveState] = []
    status: list[TrackingStatus] = []
    stamps: list[int] = []
    ros_peer.node.create_subscription(DriveState, "/maarco/drive_state", states.append, QOS)
    ros_peer.node.create_subscription(TrackingStatus, "/maarco/tracking", status.append, QOS)
    ros_peer.node.create_subscription(
        Odometry, "/maarco/odom", lambda m: stamps.append(m.header.stamp.sec * 10**9 + m.header.stamp.nanosec), QOS
    )
    path_pub = ros_peer.node.create_publisher(Path, "/maarco/reference", LATCHED)
    try:
        ok = ros_peer.spin_until(lambda: len(status) > 20 and path_pub.get_subscription_count() == 1, 60)
        assert ok, (stop(controller), stop(sim))
        watched_from, states_from = len(stamps), len(states)
        path_pub.publish(data)
        assert ros_peer.spin_until(lambda: any(s.has_reference for s in status), 60), stop(controller)
        ros_peer.spin_until(lambda: False, 1.0)
    finally:
        controller_log = stop(controller)
        stop(sim)
    assert "new reference: 100000 poses" in controller_log
    assert not any(s.command_timed_out for s in states[states_from:]), "a control cycle stalled past cmd_timeout"
    # Sim time between odometry messages [ns]: the 20 ms grid, but a realtime simulator that gets the
    # CPU late catches up in one step, so on a loaded 2-core machine only a wide bound holds (the
    # controller's part is the command timeout above).
    gaps = np.diff(stamps[watched_from:])
    assert gaps.min() >= 20_000_000 and gaps.max() < 500_000_000, gaps.max()
