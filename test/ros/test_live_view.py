"""The live view (maarco_bringup_scripts.live_view) as a viewer meets it: a real WebSocket client
speaking the protocol over a real socket (tornado's, as Foxglove's app speaks it) against `maarco
run --view` and `maarco up --view` through the nodes."""

import asyncio
import contextlib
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


async def _watch(port: int, topic: str, seconds: float, enough: int = 0) -> dict[str, object]:
    """Connect (retrying until the server is up), subscribe to `topic` once it is advertised, poke
    the server with a malformed message, and collect what comes for `seconds`, or until more than
    `enough` messages and time updates have come (a loaded machine starts the nodes late)."""
    import tornado.websocket

    deadline = time.monotonic() + 90.0  # a loaded machine starts the run late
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
        if enough and len(messages) > enough and int(seen["times"]) > enough:  # type: ignore[call-overload]
            break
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
    # 12 s of real time: a viewer that connects late on a loaded machine still sees a stretch of it
    command = [*MAARCO, "run", "sink-yaw-surge", "--mode", "realtime", "--until", "12", "--no-plots", "--bag", str(bag)]
    run = subprocess.Popen(
        [*command, "--view", "--view-port", str(port)], env=ros_env, stdout=subprocess.PIPE, text=True
    )
    try:
        # until 60 messages came or the run ended (its view closes): a loaded machine starts it late
        seen = asyncio.run(_watch(port, "/maarco/odom", 120.0, enough=60))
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


async def _steer(port: int, payloads: list[bytes], seconds: float) -> None:
    """Connect, wait for the twin's odometry (the controller plans a goal from it), advertise a
    goal_pose channel as the viewer's goal tool does, and send each payload."""
    import tornado.websocket

    deadline = time.monotonic() + 90.0  # a loaded machine starts the run late
    while True:
        try:
            connection = await tornado.websocket.websocket_connect(f"ws://127.0.0.1:{port}", subprotocols=[SUBPROTOCOL])
            break
        except (ConnectionError, OSError):
            assert time.monotonic() < deadline, "the live view did not come up"
            await asyncio.sleep(0.1)
    info = json.loads(await asyncio.wait_for(connection.read_message(), timeout=60.0))  # type: ignore[arg-type]
    assert "clientPublish" in info["capabilities"]
    deadline = time.monotonic() + 90.0
    while True:  # subscribe to the odometry once advertised, then wait for its first message
        assert time.monotonic() < deadline, "no odometry reached the viewer within 90 s"
        message = await asyncio.wait_for(connection.read_message(), timeout=60.0)
        if isinstance(message, str) and json.loads(message)["op"] == "advertise":
            odom = next((c for c in json.loads(message)["channels"] if c["topic"] == "/maarco/odom"), None)
            if odom is not None:
                subscription = {"id": 1, "channelId": odom["id"]}
                await connection.write_message(json.dumps({"op": "subscribe", "subscriptions": [subscription]}))
        elif isinstance(message, bytes) and message[0] == MESSAGE_DATA:
            break
    channel = {"id": 3, "topic": "/maarco/goal_pose", "encoding": "cdr", "schemaName": "geometry_msgs/msg/PoseStamped"}
    await connection.write_message(json.dumps({"op": "advertise", "channels": [channel]}))
    await asyncio.sleep(0.5)
    for payload in payloads:
        await connection.write_message(struct.pack("<BI", 1, 3) + payload, binary=True)  # client message data
        await asyncio.sleep(0.3)
    end = time.monotonic() + seconds
    while time.monotonic() < end:  # keep reading (statuses, advertisements) while the goal is followed
        with contextlib.suppress(TimeoutError):
            await asyncio.wait_for(connection.read_message(), timeout=0.5)
    connection.close()


def test_a_goal_from_the_viewer_reaches_the_controller_and_a_malformed_one_is_refused(
    tmp_path: Path, ros_env: dict[str, str]
) -> None:
    import signal

    from geometry_msgs.msg import PoseStamped
    from rclpy.serialization import serialize_message

    from maarco_bringup_scripts.bag_reader import read_run

    goal = PoseStamped()
    goal.header.frame_id = "odom"
    goal.pose.position.x, goal.pose.orientation.w = 0.3, 1.0
    port, bag = _free_port(), tmp_path / "bag"
    with (tmp_path / "up.err").open("w") as errors:  # (a file: a pipe nobody reads could fill and stall it)
        up = subprocess.Popen(
            [*MAARCO, "up", "--bag", str(bag), "--view", "--view-port", str(port)],
            env=ros_env,
            stdout=subprocess.PIPE,
            stderr=errors,
            text=True,
            start_new_session=True,
        )
        try:
            # Steer once `maarco up` says it serves (its nodes up, the simulator resumed), as below.
            assert up.stdout is not None
            serving = next((line for line in up.stdout if line.startswith("maarco up:")), None)
            assert serving is not None, (tmp_path / "up.err").read_text()
            asyncio.run(_steer(port, [b"\x00\x01\x00\x00junk", bytes(serialize_message(goal))], 6.0))
        finally:
            import os

            os.killpg(up.pid, signal.SIGINT)
            up.communicate(timeout=60)
    run = read_run(bag)
    assert run.counts["/maarco/goal_pose"] == 1  # the valid goal only, put on DDS by the recorder
    assert run.tracking_mode is not None and run.tracking_mode[-1] == 2  # MODE_GOAL: the controller follows it
    assert run.eta[-1, 0] > 0.05  # on its way to x = 0.3 m
    log = (tmp_path / "bag-logs" / "recorder.log").read_text()
    assert "refused a viewer's message on /maarco/goal_pose: not a valid geometry_msgs/msg/PoseStamped" in log


def test_maarco_up_serves_the_view_without_a_bag(tmp_path: Path, ros_env: dict[str, str]) -> None:
    import os
    import signal

    port = _free_port()
    up = subprocess.Popen(
        [*MAARCO, "up", "--view", "--view-port", str(port)],
        env=ros_env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    started = time.monotonic()
    try:
        # Watch once `maarco up` says it serves (its nodes up, the simulator resumed): under the
        # full suite's load its start-up alone has taken most of a minute.
        assert up.stdout is not None
        serving = next((line for line in up.stdout if line.startswith("maarco up:")), None)
        start_up = time.monotonic() - started
        seen = asyncio.run(_watch(port, "/maarco/odom", 60.0, enough=25)) if serving is not None else {}
    finally:
        os.killpg(up.pid, signal.SIGINT)
        out, err = up.communicate(timeout=60)
    assert serving is not None, (out, err)
    messages: list[tuple[int, bytes]] = seen["messages"]  # type: ignore[assignment]
    assert len(messages) > 20 and "Traceback" not in err, (sorted(seen["channels"]), start_up, err)  # type: ignore[call-overload]
    assert [t for t, _ in messages] == sorted(t for t, _ in messages)
