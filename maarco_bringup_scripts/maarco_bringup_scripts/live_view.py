"""The twin live in Foxglove or Lichtblick: a Foxglove WebSocket server (foxglove-sdk) that
carries the twin's topics as the nodes serialize them (docs/running.md, Live view).

Each topic is a channel with its ROS 2 schema (`ros2msg`, the .msg text with its dependencies, as
rosbag2's MCAP files carry it) and `cdr` encoding, so the viewer's 3-D, plot and raw panels decode
it with no plug-in; the payload is the serialized message itself, encapsulation header included.
Sim time (from /clock, or each message's stamp) is the server's time. The recorder process hosts
it (`maarco record --view-port`): it already takes every message serialized, off the lockstep's
critical path, so the view adds no copy or decode to the nodes.

Unless read-only, a viewer may steer: what it publishes on the steering topics (a goal, a velocity,
a wrench, with their ROS types in CDR) is queued here, from the server's thread, for the recorder's
own thread to check and put on DDS (`take_steering`); anything else a client publishes is refused.
"""

from __future__ import annotations

import dataclasses
import functools
import queue
import threading
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, NamedTuple, Protocol

if TYPE_CHECKING:  # foxglove-sdk and the schemas are imported where a view starts, not by every command
    from foxglove import Channel, Schema

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8765  # Foxglove's default connection (ws://localhost:8765)
SUBPROTOCOL = "foxglove.sdk.v1"  # what foxglove-sdk 0.30 speaks (the Foxglove app speaks it; docs/running.md)


@dataclasses.dataclass(frozen=True)
class ViewOptions:
    """Where the server listens (`maarco run --view --view-host --view-port`)."""

    host: str = DEFAULT_HOST
    port: int = DEFAULT_PORT  # 0: any free port (the chosen one is in LiveView.port)
    read_only: bool = False  # refuse what viewers publish (no steering)


class ClientMessage(NamedTuple):
    """What a viewer published: on `topic`, its channel's schema name and encoding, the payload."""

    topic: str
    schema_name: str
    encoding: str
    data: bytes


class Playback(Protocol):
    """A played-back recording as the viewer's playback bar drives it (bag_view.PlaybackClock)."""

    playing: bool
    speed: float

    def now_ns(self) -> int: ...

    def control(self, play: bool, speed: float, seek_ns: int | None) -> None: ...

    @property
    def ended(self) -> bool: ...


@functools.cache
def ros2msg_schema(msgtype: str, text: str | None = None) -> Schema:
    """The `ros2msg` schema of a type (pkg/msg/Name): `text`, or its .msg text with each type it uses."""
    from foxglove import Schema

    from maarco_bringup_scripts.bag_schemas import schema

    if text is None:
        text = schema(msgtype).msgdef
    return Schema(name=msgtype, encoding="ros2msg", data=text.encode())


class LiveView:
    """A running server and its channels, one per topic."""

    def __init__(
        self,
        options: ViewOptions,
        steering: Mapping[str, str] | None = None,
        playback: tuple[Playback, tuple[int, int]] | None = None,
    ) -> None:
        """`steering`: topic -> ROS type of what viewers may publish (none if read-only);
        `playback`: a recording's clock and its time range [ns], for the viewer's playback bar."""
        import foxglove

        capabilities = [foxglove.Capability.Time]
        self._subscribed = threading.Event()
        self.steering = dict(steering or {}) if not options.read_only else {}
        self.inbox: queue.SimpleQueue[ClientMessage] = queue.SimpleQueue()
        if self.steering:
            capabilities.append(foxglove.Capability.ClientPublish)
        if playback is not None:
            capabilities.append(foxglove.Capability.PlaybackControl)
        self.server = foxglove.start_server(
            name="maarco",
            host=options.host,
            port=options.port,
            capabilities=capabilities,
            supported_encodings=["cdr"],
            server_listener=_listener(self.inbox, playback[0] if playback is not None else None, self._subscribed),
            playback_time_range=playback[1] if playback is not None else None,
        )
        self._state_sent: tuple[bool, float, bool] | None = None  # the playback state last broadcast
        self.subscribed = self._subscribed  # set once a viewer has subscribed to a channel
        self.channels: dict[str, Channel] = {}

    @property
    def port(self) -> int:
        """The port it listens on."""
        port: int = self.server.port
        return port

    def advertise(self, topic: str, msgtype: str, schema_text: str | None = None) -> None:
        """A channel for the topic (its messages are then logged with `log`), with the schema text
        given (a bag's own) or the type's from the type store."""
        from foxglove import Channel

        if topic not in self.channels:
            schema = ros2msg_schema(msgtype, schema_text)
            self.channels[topic] = Channel(topic, schema=schema, message_encoding="cdr")

    def log(self, topic: str, stamp_ns: int, data: bytes) -> None:
        """One serialized (CDR) message of an advertised topic, at sim time stamp_ns."""
        self.channels[topic].log(bytes(data), log_time=stamp_ns)

    def set_time(self, stamp_ns: int) -> None:
        """The server's time, sim time [ns] (the viewer's clock)."""
        self.server.broadcast_time(stamp_ns)

    def take_steering(self) -> tuple[list[ClientMessage], list[str]]:
        """What viewers published since the last call: (the messages on steering topics with their
        type in CDR, the reasons the others were refused)."""
        accepted: list[ClientMessage] = []
        refused: list[str] = []
        while True:
            try:
                message = self.inbox.get_nowait()
            except queue.Empty:
                return accepted, refused
            wanted = self.steering.get(message.topic)
            if wanted is None:
                refused.append(f"{message.topic}: not a steering topic ({', '.join(self.steering)})")
            elif (message.schema_name, message.encoding) != (wanted, "cdr"):
                refused.append(
                    f"{message.topic}: expected {wanted} in cdr, got {message.schema_name} in {message.encoding}"
                )
            else:
                accepted.append(message)

    def playback_state(self, playback: Playback) -> None:
        """Broadcast the playback's state when it changed (playing or not, speed, at the end)."""
        state = (playback.playing, playback.speed, playback.ended)
        if state != self._state_sent:
            self._state_sent = state
            self.server.broadcast_playback_state(_playback_state(playback, did_seek=False, request_id=None))

    def warn(self, message: str) -> None:
        """A warning the viewers show (the protocol's status message)."""
        from foxglove.websocket import StatusLevel

        self.server.publish_status(message, StatusLevel.Warning)

    def stop(self) -> None:
        for channel in self.channels.values():
            channel.close()
        self.server.stop()


def _playback_state(playback: Playback, did_seek: bool, request_id: str | None) -> Any:
    from foxglove.websocket import PlaybackState, PlaybackStatus

    status = (
        PlaybackStatus.Ended
        if playback.ended
        else PlaybackStatus.Playing
        if playback.playing
        else PlaybackStatus.Paused
    )
    return PlaybackState(status, playback.now_ns(), playback.speed, did_seek, request_id)


def _listener(inbox: queue.SimpleQueue[ClientMessage], playback: Playback | None, subscribed: threading.Event) -> Any:
    """A foxglove ServerListener, called from the server's thread: it keeps each client's channels
    and queues what they publish, and hands playback requests to `playback` (defined here so that
    foxglove is imported only with a view)."""
    from foxglove.websocket import PlaybackCommand, ServerListener

    class Listener(ServerListener):
        def __init__(self) -> None:
            self.client_channels: dict[tuple[int, int], Any] = {}

        def on_subscribe(self, client: Any, channel: Any) -> None:
            subscribed.set()

        def on_client_advertise(self, client: Any, channel: Any) -> None:
            self.client_channels[(client.id, channel.id)] = channel

        def on_client_unadvertise(self, client: Any, client_channel_id: int) -> None:
            self.client_channels.pop((client.id, client_channel_id), None)

        def on_message_data(self, client: Any, client_channel_id: int, data: bytes) -> None:
            channel = self.client_channels.get((client.id, client_channel_id))
            if channel is not None:
                inbox.put(ClientMessage(channel.topic, channel.schema_name, channel.encoding, bytes(data)))

        def on_playback_control_request(self, request: Any) -> Any:
            if playback is None:
                return None
            play = request.playback_command == PlaybackCommand.Play
            speed = request.playback_speed if request.playback_speed > 0.0 else playback.speed
            playback.control(play, speed, request.seek_time)
            return _playback_state(playback, request.seek_time is not None, request.request_id)

    return Listener()
