"""`maarco view BAG`: a bag played back to Foxglove over the live view's WebSocket server
(live_view), with the viewer's playback bar: play, pause, speed and seek. The bag's own schemas
are advertised (the .msg text rosbag2 stored with each topic), its messages are sent in the bag's
order at their bag times, and the server's time is the bag's. It starts playing from the bag's
start once a viewer has subscribed to a topic, so that a viewer that connects late misses nothing.
"""

from __future__ import annotations

import dataclasses
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from rosbags.rosbag2 import Reader

from maarco_bringup_scripts.bag_reader import open_bag
from maarco_bringup_scripts.live_view import LiveView, ViewOptions
from maarco_ros.signals import StopRequest

SUBSCRIBE_SETTLE = 0.2  # wall [s] from a viewer's first subscription to the playback's start


@dataclasses.dataclass
class PlaybackClock:
    """Where a playback is in the bag's time [ns], paced by the wall clock times `speed` while
    playing; ROS-free and thread-safe (the server's thread asks, the playing thread reads)."""

    start_ns: int
    end_ns: int
    speed: float = 1.0
    playing: bool = False
    _position_ns: int = 0  # the bag time at the wall time _since
    _since: float = 0.0
    _seek_ns: int | None = None  # a seek came: the playing thread starts again from there
    _lock: threading.Lock = dataclasses.field(default_factory=threading.Lock)

    def __post_init__(self) -> None:
        self._position_ns, self._since = self.start_ns, time.monotonic()

    def now_ns(self, wall: float | None = None) -> int:
        """The bag time the playback has reached, within [start, end]."""
        with self._lock:
            return self._now_ns(time.monotonic() if wall is None else wall)

    def _now_ns(self, wall: float) -> int:
        elapsed = (wall - self._since) * self.speed * 1e9 if self.playing else 0.0
        return min(self.end_ns, self._position_ns + int(elapsed))

    def control(self, play: bool, speed: float, seek_ns: int | None, wall: float | None = None) -> None:
        """What the viewer asked: play or pause, at a speed (> 0), and maybe from another time."""
        if not speed > 0.0:
            raise ValueError(f"a playback speed must be > 0, got {speed!r}")
        wall = time.monotonic() if wall is None else wall
        with self._lock:
            self._position_ns, self._since = self._now_ns(wall), wall
            if seek_ns is not None:
                self._position_ns = self._seek_ns = min(max(seek_ns, self.start_ns), self.end_ns)
            self.playing, self.speed = play, speed

    def take_seek(self) -> int | None:
        """Where the last seek since the last call went [ns of bag time], or None."""
        with self._lock:
            seek, self._seek_ns = self._seek_ns, None
            return seek

    @property
    def ended(self) -> bool:
        return self.now_ns() >= self.end_ns


def view(bag: Path, options: ViewOptions, speed: float = 1.0, on_ready: Callable[[int], None] | None = None) -> int:
    """Serve the bag until Ctrl-C (it waits at its end for a seek or Ctrl-C); returns the exit code."""
    reader = open_bag(bag)
    try:
        with StopRequest().catching() as stop:
            return _serve(reader, options, speed, stop, on_ready)
    finally:
        reader.close()


def _serve(
    reader: Reader, options: ViewOptions, speed: float, stop: StopRequest, on_ready: Callable[[int], None] | None
) -> int:
    clock = PlaybackClock(reader.start_time, max(reader.end_time - 1, reader.start_time), speed)
    live = LiveView(
        dataclasses.replace(options, read_only=True), playback=(clock, (reader.start_time, reader.end_time))
    )
    try:
        for connection in reader.connections:
            live.advertise(connection.topic, connection.msgtype, _bag_schema(connection))
        if on_ready is not None:
            on_ready(live.port)
        while not (stop.requested or live.subscribed.wait(0.05)):
            pass  # a viewer's first subscription starts the playback,
        time.sleep(SUBSCRIBE_SETTLE)  # once the server sends on it (it calls on_subscribe just before)
        clock.control(True, clock.speed, None)
        messages = _messages_from(reader, clock.start_ns)
        pending = next(messages, None)
        while not stop.requested:
            seek = clock.take_seek()
            if seek is not None:
                messages = _messages_from(reader, seek)
                pending = next(messages, None)
            now = clock.now_ns()
            while pending is not None and pending[1] <= now:
                topic, stamp, data = pending
                live.log(topic, stamp, data)
                pending = next(messages, None)
            live.set_time(now)
            live.playback_state(clock)
            time.sleep(0.01)
    finally:
        live.stop()
    return 0


def _messages_from(reader: Reader, start_ns: int) -> Iterator[tuple[str, int, bytes]]:
    for connection, stamp, data in reader.messages(start=start_ns):
        yield connection.topic, stamp, bytes(data)


def _bag_schema(connection: Any) -> str | None:
    """The .msg text the bag stored for a topic (rosbag2's ros2msg), if it has one."""
    definition = getattr(connection, "msgdef", None)
    text = getattr(definition, "data", None)
    return text if isinstance(text, str) and text.strip() else None
