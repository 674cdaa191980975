"""The twin live in Foxglove or Lichtblick: a Foxglove WebSocket server (foxglove-sdk) that
carries the twin's topics as the nodes serialize them (docs/running.md, Live view).

Each topic is a channel with its ROS 2 schema (`ros2msg`, the .msg text with its dependencies, as
rosbag2's MCAP files carry it) and `cdr` encoding, so the viewer's 3-D, plot and raw panels decode
it with no plug-in; the payload is the serialized message itself, encapsulation header included.
Sim time (from /clock, or each message's stamp) is the server's time. The recorder process hosts
it (`maarco record --view-port`): it already takes every message serialized, off the lockstep's
critical path, so the view adds no copy or decode to the nodes.
"""

from __future__ import annotations

import dataclasses
import functools
from typing import TYPE_CHECKING

from maarco_bringup_scripts.typestore import typestore

if TYPE_CHECKING:  # foxglove-sdk is imported where a view starts, not by every command
    from foxglove import Channel, Schema

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8765  # Foxglove's default connection (ws://localhost:8765)
SUBPROTOCOL = "foxglove.sdk.v1"  # what foxglove-sdk 0.30 speaks (the Foxglove app speaks it; docs/running.md)


@dataclasses.dataclass(frozen=True)
class ViewOptions:
    """Where the server listens (`maarco run --view --view-host --view-port`)."""

    host: str = DEFAULT_HOST
    port: int = DEFAULT_PORT  # 0: any free port (the chosen one is in LiveView.port)


@functools.cache
def ros2msg_schema(msgtype: str) -> Schema:
    """The `ros2msg` schema of a type (pkg/msg/Name): its .msg text, then each type it uses."""
    from foxglove import Schema

    text, _ = typestore().generate_msgdef(msgtype, ros_version=2)
    return Schema(name=msgtype, encoding="ros2msg", data=text.encode())


class LiveView:
    """A running server and its channels, one per topic."""

    def __init__(self, options: ViewOptions) -> None:
        import foxglove

        self.server = foxglove.start_server(
            name="maarco",
            host=options.host,
            port=options.port,
            capabilities=[foxglove.Capability.Time],
            supported_encodings=["cdr"],
        )
        self.channels: dict[str, Channel] = {}

    @property
    def port(self) -> int:
        """The port it listens on."""
        port: int = self.server.port
        return port

    def advertise(self, topic: str, msgtype: str) -> None:
        """A channel for the topic (its messages are then logged with `log`)."""
        from foxglove import Channel

        if topic not in self.channels:
            self.channels[topic] = Channel(topic, schema=ros2msg_schema(msgtype), message_encoding="cdr")

    def log(self, topic: str, stamp_ns: int, data: bytes) -> None:
        """One serialized (CDR) message of an advertised topic, at sim time stamp_ns."""
        self.channels[topic].log(bytes(data), log_time=stamp_ns)

    def set_time(self, stamp_ns: int) -> None:
        """The server's time, sim time [ns] (the viewer's clock)."""
        self.server.broadcast_time(stamp_ns)

    def stop(self) -> None:
        for channel in self.channels.values():
            channel.close()
        self.server.stop()
