"""The live view (maarco_bringup_scripts.live_view) as a viewer meets it: a real WebSocket client
speaking the protocol over a real socket (tornado's, as Foxglove's app speaks it) against `maarco
run --view` through the nodes."""

import asyncio
import json
import socket
import struct
import subprocess
import time
from pathlib import Path

from support import MAARCO

from maarco_bringup_scripts.bag_reader import open_bag
from maarco_bringup_scripts.live_view import SUBPROTOCOL
from maarco_bringup_scripts.orchestrator import RECORDED_TOPICS

MESSAGE_DATA, TIME = 1, 2  # the server's binary opcodes


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port: int = s.getsockname()[1]
        return port


async def _watch(port: int, topic: str, seconds: float) -> dict[str, object]:
    """Connect (retrying until the server is up), subscribe to `topic` once it is advertised, poke
    the server with a malformed message, and collect what comes for `seconds`."""
    import tornado.websocket

    deadline = time.monotonic() + 30.0
    while True:
        try:
            connection = await tornado.websocket.websocket_connect(f"ws://127.0.0.1:{port}", subprotocols=[SUBPROTOCOL])
            break
        except (ConnectionError, OSError):
            assert time.monotonic() < deadline, "the live view did not come up"
            await asyncio.sleep(0.1)
    seen: dict[str, object] = {
        "subprotocol": connection.selected_subprotocol,
        "channels": {},
        "messages": [],
        "times": 0,
    }
    channels: dict[str, dict[str, object]] = seen["channels"]  # type: ignore[assignment]
    messages: list[tuple[int, bytes]] = seen["messages"]  # type: ignore[assignment]
    subscribed = False
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        try:
            message = await asyncio.wait_for(connection.read_message(), timeout=0.5)
        except TimeoutError:
            continue
        if message is None:
            break
        if isinstance(message, str):
            data = json.loads(message)
            if data["op"] == "serverInfo":
                seen["server"] = data
            elif data["op"] == "advertise":
                channels.update({c["topic"]: c for c in data["channels"]})
                if topic in channels and not subscribed:
                    await connection.write_message(json.dumps({"op": "nonsense"}))  # refused, the server goes on
                    await connection.write_message(b"\xff\x00junk", binary=True)
                    subscription = {"id": 7, "channelId": channels[topic]["id"]}
                    await connection.write_message(json.dumps({"op": "subscribe", "subscriptions": [subscription]}))
                    subscribed = True
        elif message[0] == MESSAGE_DATA:
            subscription_id, log_time = struct.unpack_from("<IQ", message, 1)
            assert subscription_id == 7
            messages.append((log_time, bytes(message[13:])))
        elif message[0] == TIME:
            seen["times"] = int(seen["times"]) + 1  # type: ignore[call-overload]
    connection.close()
    return seen


def test_a_run_is_served_live_with_its_schemas_and_the_bags_own_bytes(tmp_path: Path, ros_env: dict[str, str]) -> None:
    port, bag = _free_port(), tmp_path / "bag"
    command = [*MAARCO, "run", "sink-yaw-surge", "--mode", "realtime", "--until", "4", "--no-plots", "--bag", str(bag)]
    run = subprocess.Popen(
        [*command, "--view", "--view-port", str(port)], env=ros_env, stdout=subprocess.PIPE, text=True
    )
    try:
        seen = asyncio.run(_watch(port, "/maarco/odom", 7.0))
    finally:
        out, _ = run.communicate(timeout=60)
    assert run.returncode == 0, out
    assert seen["subprotocol"] == SUBPROTOCOL
    server = seen["server"]
    assert server["name"] == "maarco" and "time" in server["capabilities"] and server["supportedEncodings"] == ["cdr"]  # type: ignore[index]
    channels: dict[str, dict[str, object]] = seen["channels"]  # type: ignore[assignment]
    assert set(channels) == set(RECORDED_TOPICS)
    for topic, channel in channels.items():
        assert (channel["encoding"], channel["schemaEncoding"], channel["schemaName"]) == (
            "cdr",
            "ros2msg",
            RECORDED_TOPICS[topic],
        )
    assert "MSG: std_msgs/Header" in str(channels["/maarco/odom"]["schema"])  # with the types it uses
    messages: list[tuple[int, bytes]] = seen["messages"]  # type: ignore[assignment]
    assert len(messages) > 50 and int(seen["times"]) > 50  # type: ignore[call-overload]
    reader = open_bag(bag)
    try:
        odometry = {stamp: bytes(raw) for c, stamp, raw in reader.messages() if c.topic == "/maarco/odom"}
    finally:
        reader.close()
    for stamp, payload in messages:  # the viewer gets the bag's bytes at the bag's stamps
        assert odometry[stamp] == payload
