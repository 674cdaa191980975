"""Replay (maarco_twin.replay and `maarco replay`): recorded inputs through the model, open loop."""

import json
from pathlib import Path

import pytest
from support import maarco

from maarco_bringup_scripts.bag_writer import BagWriter
from maarco_ros.wire import encode_odometry
from maarco_sim.model import VehicleModel

MODEL = VehicleModel()


@pytest.mark.parametrize("mode", ["--headless", "--mode=lockstep"])
def test_maarco_replay_follows_a_bag_to_a_micrometre(mode: str, tmp_path: Path, ros_env: dict[str, str]) -> None:
    bag = tmp_path / "run"
    assert (
        maarco("run", "sink-yaw-surge", "--until", "25", mode, "--no-plots", "--bag", str(bag), env=ros_env).returncode
        == 0
    )
    out, summary = tmp_path / "replayed", tmp_path / "replay.json"
    result = maarco("replay", str(bag), "--bag", str(out), "--summary", str(summary), env=ros_env)
    assert result.returncode == 0, result.stderr
    report = json.loads(summary.read_text())
    assert report["position_max_m"] < 1e-6 and report["diverged_at_s"] is None
    assert report["duration_s"] == pytest.approx(25.0) and report["inputs"] == "/maarco/drive_state"
    assert (tmp_path / "run-replay.png").is_file() and "position RMS" in result.stdout
    from rosbags.rosbag2 import Reader

    with Reader(out) as reader:
        assert {c.topic for c in reader.connections} == {"/maarco/odom", "/maarco/replay/odom"}


def test_a_bag_without_inputs_is_a_clear_error(tmp_path: Path, ros_env: dict[str, str]) -> None:
    bag = tmp_path / "odom-only"
    writer = BagWriter(bag)
    writer.add_topic("/maarco/odom", "nav_msgs/msg/Odometry")
    for k in range(3):
        writer.write(
            "/maarco/odom", k, encode_odometry((k, 0), "odom", "base_link", [0.0] * 3, [0, 0, 0, 1.0], [0.0] * 6)
        )
    writer.close()
    result = maarco("replay", str(bag), env=ros_env)
    assert result.returncode == 2 and "no /maarco/drive_state or /maarco/drive_cmd messages" in result.stderr
    missing = maarco("replay", str(tmp_path / "none"), env=ros_env)
    assert missing.returncode == 2 and "no such bag" in missing.stderr


def test_a_bag_with_other_topic_names_replays_with_the_topics_given(tmp_path: Path, ros_env: dict[str, str]) -> None:
    """A vehicle's bag with its own names: the odometry on /robot/odometry, the commands (a
    DriveCommand, so taken as commanded) on /robot/commands."""
    from rosbags.rosbag2 import Reader

    bag = tmp_path / "run"
    assert maarco("run", "surge", "--headless", "--no-plots", "--bag", str(bag), env=ros_env).returncode == 0
    renamed = tmp_path / "robot"
    writer = BagWriter(renamed)
    names = {"/maarco/odom": "/robot/odometry", "/maarco/drive_cmd": "/robot/commands"}
    with Reader(bag) as reader:
        connections = [c for c in reader.connections if c.topic in names]
        for c in connections:
            writer.add_topic(names[c.topic], c.msgtype)
        for connection, stamp, raw in reader.messages(connections=connections):
            writer.write(names[connection.topic], stamp, raw)
    writer.close()
    summary = tmp_path / "replay.json"
    result = maarco(
        "replay",
        str(renamed),
        "--odom-topic",
        "/robot/odometry",
        "--inputs-topic",
        "/robot/commands",
        "--no-plots",
        "--summary",
        str(summary),
        env=ros_env,
    )
    assert result.returncode == 0, result.stderr
    assert json.loads(summary.read_text())["inputs"] == "/robot/commands"
    wrong = maarco(
        "replay", str(renamed), "--odom-topic", "/robot/odometry", "--inputs-topic", "/robot/odometry", env=ros_env
    )
    assert wrong.returncode == 2 and "/robot/odometry is a nav_msgs/msg/Odometry, not a maarco_msgs" in wrong.stderr
    absent = maarco("replay", str(renamed), "--odom-topic", "/robot/odom", env=ros_env)
    assert absent.returncode == 2
    assert "no topic /robot/odom; its topics: /robot/commands, /robot/odometry" in absent.stderr
