"""`maarco bag play`: republish a bag's messages with their recorded timing (like `ros2 bag play`).

The serialized messages are published as they are (no decode), each topic with the QoS it was
recorded with (a latched reference stays transient-local), paced by the bag timestamps divided by
`rate`. With `clock`, /clock is published with the bag time (every message, and at 100 Hz between).
"""

from __future__ import annotations

import dataclasses
import sys
import time
from collections.abc import Sequence
from pathlib import Path

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rosbags.interfaces import QosDurability
from rosbags.rosbag2 import Reader
from rosgraph_msgs.msg import Clock

from maarco_bringup_scripts.bag_reader import BagError, open_bag, select_topics
from maarco_bringup_scripts.recorder import get_message
from maarco_ros import qos
from maarco_ros.ros_time import to_ros_time
from maarco_ros.signals import StopRequest, teardown_deadline

CLOCK_PERIOD = 0.01  # /clock between messages with --clock [s of wall]
DISCOVERY_TIMEOUT = 10.0  # --wait-for-subscribers [s]


@dataclasses.dataclass(frozen=True)
class PlayOptions:
    """What `maarco bag play` plays and how."""

    bag: Path
    rate: float = 1.0  # playback speed factor
    topics: Sequence[str] | None = None  # only these (a leading slash optional); None: all
    clock: bool = False  # publish /clock with the bag time
    loop: bool = False  # play again and again until Ctrl-C
    start_offset: float = 0.0  # skip the bag's first seconds [s]
    wait_for_subscribers: bool = False  # before playing, wait (up to DISCOVERY_TIMEOUT) for a subscriber per topic


def play(options: PlayOptions) -> int:
    """Play the bag until its end (or forever with loop) or SIGINT, with a progress line on stderr
    about once a second; returns the exit code."""
    if not options.rate > 0:
        raise ValueError(f"--rate must be > 0, got {options.rate}")
    reader = open_bag(options.bag)
    try:
        selected = select_topics(reader, list(options.topics) if options.topics else None)
    except BagError:
        reader.close()
        raise
    with StopRequest().catching() as stop:
        return _play(reader, dataclasses.replace(options, topics=None if selected is None else sorted(selected)), stop)


def _play(reader: Reader, options: PlayOptions, stop: StopRequest) -> int:
    bag, rate, clock, loop = options.bag, options.rate, options.clock, options.loop
    topics = None if options.topics is None else set(options.topics)
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = Node("maarco_player")
    try:
        connections = [c for c in reader.connections if topics is None or c.topic in topics]
        if clock:
            connections = [c for c in connections if c.topic != "/clock"]  # the player owns /clock
        if not connections:  # (rosbags would read every topic for an empty selection)
            raise BagError(f"{bag}: nothing to play (no topic left to publish)")
        publishers = {}
        for connection in connections:
            offered = getattr(connection.ext, "offered_qos_profiles", [])
            latched = any(q.durability == QosDurability.TRANSIENT_LOCAL for q in offered)
            profile = qos.LATCHED if latched else qos.PLAY
            publishers[connection.id] = node.create_publisher(
                get_message(connection.msgtype), connection.topic, profile
            )
        clock_pub = node.create_publisher(Clock, "/clock", 10) if clock else None
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        if options.wait_for_subscribers:
            deadline = time.monotonic() + DISCOVERY_TIMEOUT
            while (
                not stop.requested
                and time.monotonic() < deadline
                and any(p.get_subscription_count() == 0 for p in publishers.values())
            ):
                executor.spin_once(timeout_sec=0.02)
        first = reader.start_time + round(options.start_offset * 1e9)
        progress = Progress(bag, (reader.end_time - first) * 1e-9, rate)
        while not stop.requested:
            wall_start = time.monotonic()
            for connection, timestamp, raw in reader.messages(connections=connections):
                if timestamp < first:
                    continue
                due = wall_start + (timestamp - first) * 1e-9 / rate
                while not stop.requested and (wait := due - time.monotonic()) > 0:
                    if clock_pub is not None:
                        _publish_clock(clock_pub, first + round((time.monotonic() - wall_start) * rate * 1e9))
                    executor.spin_once(timeout_sec=min(wait, CLOCK_PERIOD))
                if stop.requested:
                    break
                if clock_pub is not None:
                    _publish_clock(clock_pub, timestamp)
                publishers[connection.id].publish(bytes(raw))
                progress.played((timestamp - first) * 1e-9)
            if not loop:
                break
        for publisher in publishers.values():
            publisher.wait_for_all_acked(rclpy.duration.Duration(seconds=2.0))
        progress.done(stop.requested)
    except (OSError, ValueError) as error:
        raise BagError(f"{bag}: truncated or corrupt ({error})") from None
    finally:
        reader.close()
        with teardown_deadline():
            node.destroy_node()
            rclpy.shutdown()
    return 0


class Progress:
    """A progress line on stderr about once a second, and a last one at the end."""

    PERIOD = 1.0  # wall [s]

    def __init__(self, bag: Path, duration_s: float, rate: float) -> None:
        self.bag, self.duration_s, self.rate = bag, max(duration_s, 0.0), rate
        self.messages = 0
        self.position_s = 0.0
        self.next_report = time.monotonic() + self.PERIOD

    def played(self, position_s: float) -> None:
        self.messages += 1
        self.position_s = position_s
        if time.monotonic() >= self.next_report:
            self.next_report += self.PERIOD
            share = 100.0 * position_s / self.duration_s if self.duration_s else 100.0
            print(
                f"playing {self.bag.name} at {self.rate:g}x: {position_s:.1f} / {self.duration_s:.1f} s "
                f"({share:.0f} %), {self.messages} messages",
                file=sys.stderr,
                flush=True,
            )

    def done(self, interrupted: bool) -> None:
        how = "stopped (Ctrl-C) at" if interrupted else "played"
        print(
            f"{how} {self.position_s:.1f} of {self.duration_s:.1f} s of {self.bag}: {self.messages} messages",
            file=sys.stderr,
            flush=True,
        )


def _publish_clock(publisher, time_ns: int) -> None:  # type: ignore[no-untyped-def]
    msg = Clock()
    msg.clock.sec, msg.clock.nanosec = to_ros_time(time_ns)
    publisher.publish(msg)
