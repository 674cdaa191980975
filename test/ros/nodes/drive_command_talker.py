"""Test helper process: publishes N DriveCommand messages with known values on `drive_cmd`."""

import sys
import time

import rclpy
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from maarco_msgs.msg import DriveCommand


def expected(i: int) -> tuple[float, float, float, float]:
    return (0.5 * i, -0.25 * i, 1e-3 * i, -1e-6 * i)


def main() -> int:
    count = int(sys.argv[1])
    rclpy.init()
    node = rclpy.create_node("drive_command_talker")
    qos = QoSProfile(depth=1, history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
    pub = node.create_publisher(DriveCommand, "drive_cmd", qos)
    deadline = time.monotonic() + 20.0
    while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
    if pub.get_subscription_count() == 0:
        print("no subscriber", file=sys.stderr)
        return 1
    for i in range(count):
        msg = DriveCommand()
        msg.header.stamp.sec = i
        msg.header.frame_id = "base_link"
        msg.thrust_left, msg.thrust_right, msg.ballast_left, msg.ballast_right = expected(i)
        pub.publish(msg)
    ok = pub.wait_for_all_acked(rclpy.duration.Duration(seconds=10.0))
    node.destroy_node()
    rclpy.shutdown()
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
