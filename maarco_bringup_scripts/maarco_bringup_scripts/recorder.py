"""`maarco record`: record live topics of any ROS graph to a bag (like `ros2 bag record`).

Raw (serialized) subscriptions, reliable KEEP_ALL so a burst loses nothing, written with rosbags.
The bag timestamp is the receive time on the node's clock (sim time with --use-sim-time). On
SIGINT/SIGTERM it drains what is queued, then closes the bag.
"""

from __future__ import annotations

import importlib
import signal
import sys
import time
from pathlib import Path
from types import FrameType

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from maarco_bringup_scripts.bag_writer import BagWriter

DISCOVERY_PERIOD = 0.5  # how often topics of unknown type are looked up [s]


def get_message(msgtype: str) -> type:
    """The rclpy message class of `pkg/msg/Type`."""
    package, _, name = msgtype.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), name)  # type: ignore[no-any-return]


class Recorder(Node):
    """Subscribes each topic as soon as its type is known (given, or discovered in the graph)."""

    def __init__(self, writer: BagWriter, topics: dict[str, str | None], latched: set[str]) -> None:
        super().__init__("maarco_recorder")
        self.writer = writer
        self.pending = dict(topics)
        self.latched = latched
        self.subscribed: set[str] = set()
        self.subscribe_known()
        if self.pending:
            self.create_timer(DISCOVERY_PERIOD, self.subscribe_known)

    def subscribe_known(self) -> None:
        graph = dict(self.get_topic_names_and_types())
        for topic, msgtype in list(self.pending.items()):
            found = msgtype or next(iter(graph.get(topic, [])), None)
            if found is None:
                continue
            del self.pending[topic]
            latched = topic in self.latched
            profile = QoSProfile(
                depth=1 if latched else 1000,
                history=HistoryPolicy.KEEP_LAST if latched else HistoryPolicy.KEEP_ALL,
                reliability=ReliabilityPolicy.RELIABLE,
                durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
            )
            self.writer.add_topic(topic, found, latched)
            self.create_subscription(get_message(found), topic, self._writer_for(topic), profile, raw=True)
            self.subscribed.add(topic)

    def _writer_for(self, topic: str):  # type: ignore[no-untyped-def]
        write = self.writer.write
        clock = self.get_clock()

        def on_message(data: bytes) -> None:
            write(topic, clock.now().nanoseconds, data)

        return on_message


def record(bag: Path, topics: dict[str, str | None], storage: str, use_sim_time: bool,
           latched: set[str], ready_file: Path | None = None) -> int:  # fmt: skip
    """Record until SIGINT/SIGTERM; returns the exit code."""
    stop = False

    def request_stop(_signum: int, _frame: FrameType | None) -> None:
        nonlocal stop
        stop = True

    signal.signal(signal.SIGINT, request_stop)
    signal.signal(signal.SIGTERM, request_stop)
    writer = BagWriter(bag, storage)
    rclpy.init(args=["--ros-args", "-p", f"use_sim_time:={str(use_sim_time).lower()}"],
               signal_handler_options=SignalHandlerOptions.NO)  # fmt: skip
    node = None
    try:
        node = Recorder(writer, topics, latched)
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        if ready_file is not None:
            ready_file.write_text("ready\n")
        while not stop:
            executor.spin_once(timeout_sec=0.1)
        drain_until = time.monotonic() + 0.3  # what is already queued
        while time.monotonic() < drain_until:
            executor.spin_once(timeout_sec=0.05)
    finally:
        writer.close()
        if node is not None:
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    total = sum(writer.counts.values())
    print(f"recorded {total} messages on {len(writer.counts)} topics to {bag}", file=sys.stderr)
    return 0
