"""`maarco view BAG` as a viewer meets it: a real WebSocket client over a real socket (tornado's)
gets the bag's messages in order, with the bag's own schemas, once it subscribes."""

import asyncio
import json
import os
import signal
import socket
import struct
import subprocess
import time
from pathlib import Path

from support import MAARCO, maarco

from maarco_bringup_scripts.bag_reader import open_bag
from maarco_bringup_scripts.live_view import SUBPROTOCOL


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port: int = s.getsockname()[1]
        return port


async def _collect(port: int, topic: str, count: int) -> tuple[dict[str, dict[str, object]], list[tuple[int, bytes]]]:
    import tornado.websocket

    deadline = time.monotonic() + 30.0
    while True:
        try:
            connection = await tornado.websocket.websocket_connect(f"ws://127.0.0.1:{port}", subprotocols=[SUBPROTOCOL])
            break
        except (ConnectionError, OSError):
            assert time.monotonic() < deadline, "maarco view did not come up"
            await asyncio.sleep(0.1)
    channels: dict[str, dict[str, object]] = {}
    got: list[tuple[int, bytes]] = []
    while len(got) < count and time.monotonic() < deadline:
        message = await asyncio.wait_for(connection.read_message(), timeout=20.0)
        if isinstance(message, str):
            data = json.loads(message)
            if data["op"] == "serverInfo":
                assert "playbackControl" in data["capabilities"] and "time" in data["capabilities"]
            if data["op"] == "advertise":
                channels.update({c["topic"]: c for c in data["channels"]})
                if topic in channels:
                    subscription = {"id": 5, "channelId": channels[topic]["id"]}
                    await connection.write_message(json.dumps({"op": "subscribe", "subscriptions": [subscription]}))
        elif message is not None and message[0] == 1:
            _, log_time = struct.unpack_from("<IQ", message, 1)
            got.append((log_time, bytes(message[13:])))
    connection.close()
    return channels, got


def test_a_bag_is_played_to_the_viewer_in_order_with_its_own_schemas(tmp_path: Path, ros_env: dict[str, str]) -> None:
    bag = tmp_path / "bag"
    assert (
        maarco("run", "surge", "--headless", "--no-plots", "--until", "2", "--bag", str(bag), env=ros_env).returncode
        == 0
    )
    reader = open_bag(bag)
    try:
        odometry = [(stamp, bytes(raw)) for c, stamp, raw in reader.messages() if c.topic == "/maarco/odom"]
        schema = next(c.msgdef.data for c in reader.connections if c.topic == "/maarco/odom")
    finally:
        reader.close()
    port = _free_port()
    view = subprocess.Popen(
        [*MAARCO, "view", str(bag), "--view-port", str(port), "--speed", "4"],
        env=ros_env,
        stdout=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        channels, got = asyncio.run(_collect(port, "/maarco/odom", len(odometry)))
    finally:
        os.killpg(view.pid, signal.SIGINT)
        out, _ = view.communicate(timeout=30)
    assert view.returncode == 0 and f"ws://127.0.0.1:{port}" in out
    odom = channels["/maarco/odom"]
    assert (odom["encoding"], odom["schemaEncoding"], odom["schema"]) == ("cdr", "ros2msg", schema)
    assert got == odometry  # every message, in order, at the bag's stamps
