"""The benchmark's baseline: a bare rclpy ping-pong of nav_msgs/Odometry between two processes
(plain SingleThreadedExecutor, typed messages, reliable QoS), as docs/runtime.md describes it.

`python tools/pingpong.py echo` is the echo side; `round_trip_ms()` starts it on a domain of its own
and returns the median round trip [ms].
"""

from __future__ import annotations

import contextlib
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

import rclpy
from nav_msgs.msg import Odometry
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from maarco_bringup_scripts.ros_env import reserved_domain_id, ros_environment, use_in_this_process

QOS = QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE)


def echo() -> int:
    """Answer each Odometry on `ping` on `pong` until killed."""
    rclpy.init()
    node = rclpy.create_node("pingpong_echo")
    pong = node.create_publisher(Odometry, "pong", QOS)
    node.create_subscription(Odometry, "ping", pong.publish, QOS)
    with contextlib.suppress(KeyboardInterrupt, ExternalShutdownException):  # SIGTERM from the benchmark
        rclpy.spin(node)
    return 0


@contextlib.contextmanager
def benchmark_node(name: str, domain: int) -> Iterator[tuple[Node, SingleThreadedExecutor]]:
    """A node of this process on `domain` (its own rclpy context) and an executor spinning it,
    shut down on leaving."""
    context = rclpy.Context()
    rclpy.init(args=["--ros-args"], context=context, domain_id=domain)
    try:
        node = rclpy.create_node(name, context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        yield node, executor
    finally:
        rclpy.shutdown(context=context)


def round_trip_ms(round_trips: int = 2000) -> float:
    """Median wall time of one ping -> echo -> pong [ms], after 200 warm-up round trips."""
    with reserved_domain_id() as domain, tempfile.TemporaryDirectory(prefix="maarco-pingpong-") as tmp:
        env = ros_environment(domain, Path(tmp))
        use_in_this_process(env)  # this side too: localhost discovery, the same profile
        echo_process = subprocess.Popen([sys.executable, __file__, "echo"], env=env)
        try:
            with benchmark_node("pingpong", domain) as (node, executor):
                answered: list[float] = []
                ping = node.create_publisher(Odometry, "ping", QOS)
                node.create_subscription(Odometry, "pong", lambda _msg: answered.append(time.perf_counter()), QOS)
                deadline = time.monotonic() + 30.0
                while ping.get_subscription_count() < 1 or node.count_publishers("pong") < 1:
                    executor.spin_once(timeout_sec=0.05)
                    if time.monotonic() > deadline:
                        raise RuntimeError("the ping-pong echo process did not match")
                time.sleep(0.5)
                times = []
                for k in range(round_trips + 200):
                    sent = time.perf_counter()
                    ping.publish(Odometry())
                    while len(answered) <= k:
                        executor.spin_once(timeout_sec=1.0)
                    times.append(answered[k] - sent)
                return statistics.median(times[200:]) * 1e3
        finally:
            echo_process.terminate()
            echo_process.wait(timeout=10)


if __name__ == "__main__":
    sys.exit(echo() if sys.argv[1:] == ["echo"] else print(f"{round_trip_ms():.3f} ms") or 0)
