"""Test helper process: prints each DriveCommand received on `drive_cmd` as a JSON line, exits
after N messages (or 30 s)."""

import json
import sys
import time

import rclpy
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from maarco_msgs.msg import DriveCommand


def main() -> int:
    count = int(sys.argv[1])
    rclpy.init()
    node = rclpy.create_node("drive_command_listener")
    received: list[DriveCommand] = []
    qos = QoSProfile(depth=1, history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
    node.create_subscription(DriveCommand, "drive_cmd", received.append, qos)
    deadline = time.monotonic() + 30.0
    while len(received) < count and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
    for msg in received:
        fields = [msg.thrust_left, msg.thrust_right, msg.ballast_left, msg.ballast_right]
        print(json.dumps({"sec": msg.header.stamp.sec, "frame": msg.header.frame_id, "values": fields}))
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
