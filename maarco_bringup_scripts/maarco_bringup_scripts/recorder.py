"""`maarco record`: record live topics of any ROS graph to a bag (like `ros2 bag record`).

Raw (serialized) subscriptions, reliable KEEP_ALL so a burst loses nothing, written with rosbags.
A topic given without a type is subscribed once the graph shows its type. The bag timestamp is the
receive time on the node's clock (sim time with --use-sim-time), or with --stamp-from-header the
time the message itself carries (header.stamp, or a Clock's time) for types that start with one.
The bag is flushed to disk every second (see BagWriter), so a killed recorder loses at most that.
On SIGINT/SIGTERM it drains what is queued, then closes the bag; with --until-stamp it also ends by
itself once every stamped, non-latched topic has a message stamped at or after that time (the
orchestrator's end of a run: everything of the last step is in the bag).

For the orchestrator, which imports no rclpy, it also starts a run: it publishes the run's reference
(latched, serialized bytes from a file), resumes the paused simulator once every publisher and the
reference's readers have matched, and notes the wall time of the first /clock.
"""

from __future__ import annotations

import contextlib
import dataclasses
import difflib
import importlib
import os
import struct
import sys
import time
from collections.abc import Callable, Mapping
from pathlib import Path

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.serialization import deserialize_message
from rclpy.signals import SignalHandlerOptions
from rclpy.subscription import Subscription

from maarco_bringup_scripts.bag_schemas import schema
from maarco_bringup_scripts.bag_writer import BagWriter
from maarco_bringup_scripts.live_view import LiveView, ViewOptions
from maarco_bringup_scripts.pausing import PauseRequest
from maarco_bringup_scripts.processes import RunError
from maarco_ros import qos
from maarco_ros.runtime import make_spinner
from maarco_ros.signals import StopRequest, exit_with_parent, teardown_deadline

CLOCK_TOPIC = "/clock"  # rosgraph_msgs/Clock: the live view's time
POLL_PERIOD = 0.05  # how often the graph and the matches are looked at (wall) [s]
DRAIN_TIME = 0.3  # after a stop request, how long queued messages are still taken (wall) [s]
QUIET_TIME = 0.1  # having reached until_stamp, the drain ends once no message came for this long (wall) [s]:
# what is still in flight then (the simulator holds at the end) comes within milliseconds; five polls
# After each batch the recorder lets messages gather for this long (wall) [s] before it takes them all
# (KEEP_ALL queues them): a wake-up per few steps, not one per message, leaves the CPU to the lockstep
BATCH_WAIT = 0.02


STAMPED_FIRST_FIELDS = ("std_msgs/msg/Header", "builtin_interfaces/msg/Time")
_CDR_TIME = {b"\x00\x01": struct.Struct("<iI"), b"\x00\x00": struct.Struct(">iI")}  # by CDR encapsulation


# Types whose time is not their first field: the CDR offset of the one they carry. A TFMessage's is
# its first transform's header.stamp, after the sequence length (a TFMessage without transforms has
# none: it is stamped with the clock).
STAMP_OFFSETS = {"tf2_msgs/msg/TFMessage": 8}


def stamp_offset(msgtype: str) -> int | None:
    """Where in its CDR bytes a message of this type carries sec, nanosec: 4 when its first field
    is a Header or a Time, the offset of STAMP_OFFSETS, else None (not stamped)."""
    if msgtype in STAMP_OFFSETS:
        return STAMP_OFFSETS[msgtype]
    return 4 if schema(msgtype).first_field in STAMPED_FIRST_FIELDS else None


def carried_time_ns(data: bytes, offset: int = 4) -> int | None:
    """The time [ns] a serialized message carries at `offset` (None if it is too short for one)."""
    if len(data) < offset + 8:
        return None
    sec, nanosec = _CDR_TIME[bytes(data[:2])].unpack_from(data, offset)
    return int(sec) * 1_000_000_000 + int(nanosec)


def get_message(msgtype: str) -> type:
    """The rclpy message class of `pkg/msg/Type`."""
    package, _, name = msgtype.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), name)  # type: ignore[no-any-return]


def subscription_qos(latched: bool) -> QoSProfile:
    """Reliable KEEP_ALL (volatile), or reliable transient-local depth 1 for a latched topic."""
    return qos.LATCHED if latched else qos.RECORD


@dataclasses.dataclass(frozen=True)
class RecordOptions:
    """What `maarco record` records and when it stops (the orchestrator's options too)."""

    bag: Path | None  # None: nothing stored, the messages only served to the live view
    topics: Mapping[str, str | None]  # topic -> its type, or None: found from the graph
    storage: str = "mcap"
    use_sim_time: bool = False  # stamp with /clock instead of the wall clock
    latched: frozenset[str] = frozenset()  # subscribed transient-local
    stamp_from_header: bool = False  # bag time = the message's header.stamp where it has one
    until_stamp_ns: int | None = None  # stop once every stamped topic (or those of until_topics) reached it
    until_topics: Mapping[str, int | None] | None = None  # topic -> its own last stamp [ns], or None: the common
    ready_when_matched: Mapping[str, int] = dataclasses.field(default_factory=dict)  # topic -> publishers
    ready_file: Path | None = None  # written once those publishers are matched
    reached_file: Path | None = None  # gets time.monotonic() [s] at which until_stamp_ns was reached
    # topic -> (its type, the file of its CDR bytes): published latched from the start (a run's reference)
    publish_latched: Mapping[str, tuple[str, Path]] = dataclasses.field(default_factory=dict)
    published_readers: int = 1  # ready once each published topic has this many subscriptions (its own included)
    resume: str | None = None  # the simulator (its full name) whose `paused` is set false once ready
    started_file: Path | None = None  # gets time.monotonic() [s] at which the first /clock came
    # [wall s] with until_stamp_ns: once a message came, an error (exit code 1) when no topic waited
    # for has carried a later stamp for this long (a run that stalled ends instead of hanging)
    stall_timeout: float | None = None
    warn_unmatched_after: float | None = None  # [wall s]: WARN about a topic with no publisher by then
    view: ViewOptions | None = None  # also serve every message live to Foxglove (live_view)
    steering: Mapping[str, str] = dataclasses.field(default_factory=dict)  # topic -> type viewers may publish


class Unrecorded:
    """What the recorder writes to when it only serves the live view: it counts, it stores nothing
    (BagWriter's interface)."""

    def __init__(self) -> None:
        self.counts: dict[str, int] = {}

    def add_topic(self, topic: str, msgtype: str, latched: bool = False) -> None:
        self.counts[topic] = 0

    def write(self, topic: str, timestamp_ns: int, data: bytes) -> None:
        self.counts[topic] += 1

    def flush_if_due(self) -> None:
        """(nothing to flush)"""

    def close(self) -> None:
        """(nothing to close)"""


class Recorder(Node):
    """Subscribes each topic as soon as its type is known; writes every message to the bag."""

    def __init__(self, writer: BagWriter | Unrecorded, options: RecordOptions) -> None:
        """With options.warn_unmatched_after, WARN once about each topic asked for that has no
        publisher by then (a misspelt name records nothing)."""
        super().__init__("maarco_recorder")
        self.topics = list(options.topics)
        after = options.warn_unmatched_after
        self.warn_unmatched_at = None if after is None else time.monotonic() + after
        # The topics `reached` waits for (None: every stamped one), each with its own last stamp [ns]
        # or None for the common one.
        self.until_topics = options.until_topics
        self.writer = writer
        self.view = LiveView(options.view, options.steering) if options.view is not None else None
        self.steering_publishers = {  # what viewers may publish, put on DDS from this thread (on_poll)
            topic: (get_message(msgtype), self.create_publisher(get_message(msgtype), topic, qos.SUBSCRIBE))
            for topic, msgtype in (self.view.steering if self.view is not None else {}).items()
        }
        self.stamp_from_header = options.stamp_from_header
        self.pending = dict(options.topics)
        self.latched = options.latched
        self.subscriptions_by_topic: dict[str, Subscription] = {}
        self.last_stamp_ns: dict[str, int] = {}  # of the stamped, non-latched topics
        self.advanced_at: float | None = None  # wall time [s] a topic of last_stamp_ns last advanced
        self.ready_when_matched = options.ready_when_matched
        self.ready_file = options.ready_file
        self.published_readers = options.published_readers
        self.publications = []
        for topic, (msgtype, file) in options.publish_latched.items():
            publisher = self.create_publisher(get_message(msgtype), topic, qos.LATCHED)
            publisher.publish(file.read_bytes())
            self.publications.append(publisher)
        self.resume_target = options.resume
        self.resume_request: PauseRequest | None = None
        self.failure: str | None = None  # why the run cannot go on (the simulator refused to resume, a stall)
        self.started_file = options.started_file
        self.subscribe_known()
        # On the steady clock: with use_sim_time a ROS timer would wait for /clock.
        self.create_timer(POLL_PERIOD, self.on_poll, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def on_poll(self) -> None:
        if self.steering_publishers:
            self.steer()
        if self.pending:
            self.subscribe_known()
        if self.warn_unmatched_at is not None and time.monotonic() >= self.warn_unmatched_at:
            self.warn_unmatched_at = None
            self.warn_about_unmatched()
        self.writer.flush_if_due()
        if self.ready_file is not None and self.is_ready():
            self.ready_file.write_text("ready\n")
            self.ready_file = None
            if self.resume_target is not None:
                self.resume_request = PauseRequest(self, self.resume_target, False)
        if self.resume_request is not None:
            try:
                if self.resume_request.poll():
                    self.resume_request = None
            except RunError as error:
                self.failure = str(error)

    def is_ready(self) -> bool:
        """Every publisher of ready_when_matched matched, and every own publication read by
        published_readers subscriptions."""
        return all(
            topic in self.subscriptions_by_topic and self.subscriptions_by_topic[topic].get_publisher_count() >= count
            for topic, count in self.ready_when_matched.items()
        ) and all(publisher.get_subscription_count() >= self.published_readers for publisher in self.publications)

    def steer(self) -> None:
        """What viewers published on the steering topics, checked (it must deserialize as its type)
        and put on DDS as the nodes' inputs; the rest refused with a WARN here and in the viewer."""
        assert self.view is not None
        accepted, refused = self.view.take_steering()
        for message in accepted:
            msg_class, publisher = self.steering_publishers[message.topic]
            try:
                deserialize_message(message.data, msg_class)
            except Exception as error:  # rclpy raises its own error types for malformed CDR
                refused.append(f"{message.topic}: not a valid {message.schema_name} ({type(error).__name__})")
                continue
            publisher.publish(message.data)
        for reason in refused:
            self.get_logger().warn(f"live view: refused a viewer's message on {reason}", throttle_duration_sec=1.0)
            self.view.warn(f"refused: {reason}")

    def warn_about_unmatched(self) -> None:
        """A WARN for each topic asked for that no publisher offers, with the closest names the
        graph has."""
        graph = [name for name, _ in self.get_topic_names_and_types()]
        for topic in self.topics:
            subscription = self.subscriptions_by_topic.get(topic)
            if subscription is not None and subscription.get_publisher_count() > 0:
                continue
            close = difflib.get_close_matches(topic, graph, n=3)
            hint = f"; did you mean {' or '.join(close)}?" if close else ""
            self.get_logger().warn(f"no publisher of {topic} yet: nothing of it is recorded until one appears{hint}")

    def subscribe_known(self) -> None:
        graph = dict(self.get_topic_names_and_types()) if any(t is None for t in self.pending.values()) else {}
        for topic, msgtype in list(self.pending.items()):
            found = msgtype or next(iter(graph.get(topic, [])), None)
            if found is None:
                continue
            del self.pending[topic]
            latched = topic in self.latched
            self.writer.add_topic(topic, found, latched)
            if self.view is not None:
                self.view.advertise(topic, found)
            offset = stamp_offset(found) if self.stamp_from_header else None
            if offset is not None and not latched and (self.until_topics is None or topic in self.until_topics):
                self.last_stamp_ns[topic] = -1
            self.subscriptions_by_topic[topic] = self.create_subscription(
                get_message(found), topic, self._writer_for(topic, offset), subscription_qos(latched), raw=True
            )

    def _writer_for(self, topic: str, offset: int | None) -> Callable[[bytes], None]:
        """The callback that writes a topic's messages: stamped with the time they carry at
        `offset` (see stamp_offset), or with the node's clock."""
        write: Callable[[str, int, bytes], None] = self.writer.write
        view = self.view
        if view is not None:  # the bag, and the live view with sim time from /clock

            def to_both(topic: str, stamp_ns: int, data: bytes) -> None:
                self.writer.write(topic, stamp_ns, data)
                view.log(topic, stamp_ns, data)
                if topic == CLOCK_TOPIC:
                    view.set_time(stamp_ns)

            write = to_both

        clock = self.get_clock()
        last = self.last_stamp_ns
        started_file = self.started_file if topic == CLOCK_TOPIC else None  # the first /clock: the run started

        def on_message(data: bytes) -> None:
            nonlocal started_file
            if started_file is not None:
                started_file.write_text(f"{time.monotonic()!r}\n")
                started_file = None
            stamp = carried_time_ns(data, offset) if offset is not None else None
            if stamp is None:
                write(topic, clock.now().nanoseconds, data)
                return
            if topic in last:
                if stamp > last[topic]:
                    self.advanced_at = time.monotonic()
                last[topic] = stamp
            write(topic, stamp, data)

        return on_message

    def stalled(self, timeout: float) -> str | None:
        """Why the run is stuck, once no topic waited for has advanced for `timeout` wall seconds
        since it last did (None before the first message, or while it advances)."""
        if self.advanced_at is None or time.monotonic() - self.advanced_at < timeout:
            return None
        behind = ", ".join(
            f"{topic} at {last * 1e-9:.3f} s" if last >= 0 else f"{topic} never"
            for topic, last in sorted(self.last_stamp_ns.items(), key=lambda item: item[1])
        )
        return f"the run stalled: no topic advanced for {timeout:g} s (wall); the last stamps: {behind}"

    def reached(self, stamp_ns: int) -> bool:
        """Every stamped, non-latched topic waited for (and no topic still pending) has reached
        stamp_ns, or its own last stamp of `until_topics`."""
        own = self.until_topics or {}
        if self.pending or not self.last_stamp_ns:
            return False
        return all(last >= (own.get(topic) or stamp_ns) for topic, last in self.last_stamp_ns.items())


def record(options: RecordOptions) -> int:
    """Record until SIGINT/SIGTERM (or options.until_stamp_ns, see the module); returns the exit code."""
    with StopRequest().catching() as stop:
        exit_with_parent()
        batch_scheduling()
        return _record(options, stop)


def batch_scheduling() -> None:
    """Linux's SCHED_BATCH for every thread of this process, those that rclpy starts later included
    (they inherit it): a message or a batch to take no longer wakes the recorder ahead of the nodes
    that run the lockstep, while its share of a busy CPU stays that of niceness 0 (docs/runtime.md,
    "The recorder yields on wake-up"). Nothing where the platform has no such policy."""
    if not hasattr(os, "SCHED_BATCH"):
        return
    for thread in os.listdir("/proc/self/task"):  # (numpy's BLAS threads start at its import)
        with contextlib.suppress(OSError):  # (a thread that ended meanwhile)
            os.sched_setscheduler(int(thread), os.SCHED_BATCH, os.sched_param(0))


def _record(options: RecordOptions, stop: StopRequest) -> int:
    writer = BagWriter(options.bag, options.storage) if options.bag is not None else Unrecorded()
    rclpy.init(
        args=["--ros-args", "-p", f"use_sim_time:={str(options.use_sim_time).lower()}"],
        signal_handler_options=SignalHandlerOptions.NO,
    )
    node = None
    until_stamp_ns = options.until_stamp_ns
    exit_code = 0
    try:
        node = Recorder(writer, options)
        spinner = make_spinner(node, take_all=True)
        while not stop.requested and not (until_stamp_ns is not None and node.reached(until_stamp_ns)):
            spinner.spin_once(timeout_sec=0.1)
            time.sleep(BATCH_WAIT)
            if options.stall_timeout is not None and node.failure is None:
                node.failure = node.stalled(options.stall_timeout)
            if node.failure is not None:
                print(f"[ERROR] {node.failure}", file=sys.stderr, flush=True)
                exit_code = 1
                break
        if options.reached_file is not None and not stop.requested and exit_code == 0:
            options.reached_file.write_text(f"{time.monotonic()!r}\n")
        drain_until = time.monotonic() + DRAIN_TIME
        seen, quiet_since = sum(writer.counts.values()), time.monotonic()
        while time.monotonic() < drain_until:
            spinner.spin_once(timeout_sec=0.02)
            total = sum(writer.counts.values())
            if total != seen:
                seen, quiet_since = total, time.monotonic()
            elif not stop.requested and time.monotonic() - quiet_since >= QUIET_TIME:
                break  # the run's end reached and nothing more in flight
    finally:
        writer.close()  # the bag first, whatever the teardown does
        if node is not None and node.view is not None:
            node.view.stop()
        with teardown_deadline():
            if node is not None:
                node.destroy_node()
            if rclpy.ok():
                rclpy.shutdown()
    counts = ", ".join(f"{topic} {count}" for topic, count in writer.counts.items())
    where = options.bag if options.bag is not None else "the live view only"
    print(f"recorded {sum(writer.counts.values())} messages to {where}: {counts}", file=sys.stderr)
    return exit_code
