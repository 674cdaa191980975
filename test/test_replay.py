"""Replay (maarco_sim.replay and `maarco replay`): recorded inputs through the model, open loop."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from maarco_bringup_scripts.bag_writer import BagWriter
from maarco_control.closed_loop import run_closed_loop
from maarco_control.scenarios import SCENARIOS
from maarco_control.tracker import Tracker
from maarco_ros.wire import encode_odometry
from maarco_sim.model import VehicleModel, VehicleParams
from maarco_sim.replay import ReplayError, divergence, replay

MODEL = VehicleModel()


def _recorded(model: VehicleModel) -> tuple[np.ndarray, ...]:
    """A closed-loop run's states at the control cycles and the inputs applied over each cycle."""
    log = run_closed_loop(SCENARIOS["sink-surge-heave"], model, Tracker(VehicleModel()), start_time=1.0)
    times = np.array(log.times)
    eta = np.array([s.eta() for s in log.states])
    nu = np.array([s.velocity for s in log.states])
    inputs = np.array([step.u for step in log.steps])  # the command of cycle k is applied until cycle k+1
    return times, eta, nu, times[1:], inputs[:-1]


def test_a_run_replayed_against_its_own_model_follows_it_to_rounding() -> None:
    times, eta, nu, input_t, inputs = _recorded(MODEL)
    replayed = replay(MODEL, times, eta, nu, input_t, inputs)
    report = divergence(times, eta, replayed, threshold=0.01)
    assert report.position_max < 1e-9 and report.diverged_at is None and report.duration == pytest.approx(57.0)


def test_a_run_replayed_against_another_model_departs_and_says_when() -> None:
    times, eta, nu, input_t, inputs = _recorded(VehicleModel(VehicleParams(c_dn=0.9)))
    report = divergence(times, eta, replay(MODEL, times, eta, nu, input_t, inputs), threshold=0.01)
    assert report.position_max > 0.01 and report.diverged_at is not None and 0.0 < report.diverged_at < 57.0


@pytest.mark.parametrize(
    ("cut", "message"),
    [("odometry", "at least two odometry"), ("inputs", "no recorded inputs"), ("nan", "non-finite")],
)
def test_what_cannot_be_replayed_is_a_clear_error(cut: str, message: str) -> None:
    times, eta, nu, input_t, inputs = _recorded(MODEL)
    if cut == "odometry":
        times, eta, nu = times[:1], eta[:1], nu[:1]
    elif cut == "inputs":
        input_t, inputs = input_t[:0], inputs[:0]
    else:
        inputs = inputs.copy()
        inputs[3, 0] = np.nan
    with pytest.raises(ReplayError, match=message):
        replay(MODEL, times, eta, nu, input_t, inputs)


def _maarco(*args: str, env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "maarco_bringup_scripts.cli", *args], env=env, check=False,
                          capture_output=True, text=True, timeout=300)  # fmt: skip


@pytest.mark.ros
@pytest.mark.parametrize("mode", ["--headless", "--mode=lockstep"])
def test_maarco_replay_follows_a_bag_to_a_micrometre(mode: str, tmp_path: Path, ros_env: dict[str, str]) -> None:
    bag = tmp_path / "run"
    assert _maarco("run", "sink-yaw-surge", mode, "--no-plots", "--bag", str(bag), env=ros_env).returncode == 0
    out, summary = tmp_path / "replayed", tmp_path / "replay.json"
    result = _maarco("replay", str(bag), "--bag", str(out), "--summary", str(summary), env=ros_env)
    assert result.returncode == 0, result.stderr
    report = json.loads(summary.read_text())
    assert report["position_max_m"] < 1e-6 and report["diverged_at_s"] is None
    assert report["duration_s"] == pytest.approx(57.0) and report["inputs"] == "/maarco/drive_state"
    assert (tmp_path / "run-replay.png").is_file() and "position RMS" in result.stdout
    from rosbags.rosbag2 import Reader

    with Reader(out) as reader:
        assert {c.topic for c in reader.connections} == {"/maarco/odom", "/maarco/replay/odom"}


@pytest.mark.ros
def test_a_bag_without_inputs_is_a_clear_error(tmp_path: Path, ros_env: dict[str, str]) -> None:
    bag = tmp_path / "odom-only"
    writer = BagWriter(bag)
    writer.add_topic("/maarco/odom", "nav_msgs/msg/Odometry")
    for k in range(3):
        writer.write(
            "/maarco/odom", k, encode_odometry((k, 0), "odom", "base_link", [0.0] * 3, [0, 0, 0, 1.0], [0.0] * 6)
        )
    writer.close()
    result = _maarco("replay", str(bag), env=ros_env)
    assert result.returncode == 2 and "no /maarco/drive_state or /maarco/drive_cmd messages" in result.stderr
    missing = _maarco("replay", str(tmp_path / "none"), env=ros_env)
    assert missing.returncode == 2 and "no such bag" in missing.stderr


@pytest.mark.ros
def test_a_bag_with_other_topic_names_replays_with_the_topics_given(tmp_path: Path, ros_env: dict[str, str]) -> None:
    """A vehicle's bag with its own names: the odometry on /robot/odometry, the commands (a
    DriveCommand, so taken as commanded) on /robot/commands."""
    from rosbags.rosbag2 import Reader

    bag = tmp_path / "run"
    assert _maarco("run", "surge", "--headless", "--no-plots", "--bag", str(bag), env=ros_env).returncode == 0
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
    result = _maarco("replay", str(renamed), "--odom-topic", "/robot/odometry", "--inputs-topic", "/robot/commands",
                     "--no-plots", "--summary", str(summary), env=ros_env)  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert json.loads(summary.read_text())["inputs"] == "/robot/commands"
    wrong = _maarco("replay", str(renamed), "--odom-topic", "/robot/odometry", "--inputs-topic", "/robot/odometry",
                    env=ros_env)  # fmt: skip
    assert wrong.returncode == 2 and "/robot/odometry is a nav_msgs/msg/Odometry, not a maarco_msgs" in wrong.stderr
    absent = _maarco("replay", str(renamed), "--odom-topic", "/robot/odom", env=ros_env)
    assert absent.returncode == 2
    assert "no topic /robot/odom; its topics: /robot/commands, /robot/odometry" in absent.stderr
