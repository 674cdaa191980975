"""`maarco run` end to end: real processes in lockstep, scored from the bag read back with rosbags."""

import json
from pathlib import Path

import numpy as np
import pytest
from support import maarco

from maarco_bringup_scripts.bag_reader import read_run
from maarco_bringup_scripts.orchestrator import START_TIME
from maarco_twin.scenarios import get_scenario
from maarco_twin.scoring import score


def _run(name: str, tmp_path: Path, env: dict[str, str], *extra: str) -> tuple[dict, Path]:  # type: ignore[type-arg]
    summary, bag, _ = _run_with_output(name, tmp_path, env, *extra)
    return summary, bag


def _run_with_output(name: str, tmp_path: Path, env: dict[str, str], *extra: str) -> tuple[dict, Path, str]:  # type: ignore[type-arg]
    bag, summary = tmp_path / f"{name}-bag", tmp_path / f"{name}.json"
    result = maarco("run", name, "--bag", str(bag), "--summary", str(summary), *extra, env=env)
    assert result.returncode == 0, result.stderr + result.stdout
    return json.loads(summary.read_text()), bag, result.stderr


@pytest.mark.parametrize("name", ["sink-yaw-surge", "sink-surge-heave"])
def test_a_whole_scenario_tracks_through_dds_and_the_recorder_loses_nothing(
    name: str, tmp_path: Path, ros_env: dict[str, str]
) -> None:
    """Two of the paper's five tests whole, with the figures (test_every_scenario.py runs the first
    seconds of every scenario through the nodes and headless; lockstep is headless, bit for bit, and
    test/system/test_closed_loop.py holds every paper scenario's tracking)."""
    summary, _ = _run(name, tmp_path, ros_env)
    assert summary["pos_rms_m"] <= 1e-3 and summary["pos_max_m"] <= 3e-3 and summary["heading_max_rad"] <= 2e-3
    assert not summary["saturated"]
    assert summary["sim_time_s"] == pytest.approx(get_scenario(name).duration)
    counts = summary["message_counts"]
    steps = round(get_scenario(name).duration * 50) + 1
    for topic in ("/maarco/odom", "/maarco/drive_cmd", "/maarco/drive_state", "/maarco/tracking", "/clock", "/tf"):
        assert counts[topic] == steps, (topic, counts)  # the recorder lost nothing
    assert counts["/maarco/reference"] == 1 and counts["/tf_static"] == 1
    duration = get_scenario(name).duration
    for topic, rate in zip(SENSOR_TOPICS_RECORDED, (100, 20, 20, 8, 1, 10, 10), strict=True):
        assert counts[topic] == round(duration * rate), (topic, counts)
    for key in ("scenario", "mode", "storage", "sim_time_s", "loop_s", "startup_s", "total_s", "real_time_factor"):
        assert key in summary


def test_sqlite3_storage_and_the_nodes_logs(tmp_path: Path, ros_env: dict[str, str]) -> None:
    """Also: --verbose shows the nodes' INFO lines, prefixed with their names, and the full logs
    are kept beside the bag."""
    summary, bag, console = _run_with_output("yaw", tmp_path, ros_env, "--storage", "sqlite3", "--verbose")
    assert summary["storage"] == "sqlite3" and summary["heading_max_rad"] <= 2e-3
    assert any(bag.glob("*.db3"))
    assert "[sim_node] [INFO]" in console and "[controller_node] [INFO]" in console
    logs = bag.parent / f"{bag.name}-logs"
    assert summary["logs"] == str(logs)
    assert "lockstep mode" in (logs / "sim_node.log").read_text()
    assert "new reference" in (logs / "controller_node.log").read_text()
    assert "recorded" in (logs / "recorder.log").read_text()


def test_repeated_lockstep_runs_record_identical_odometry(tmp_path: Path, ros_env: dict[str, str]) -> None:
    _, first = _run("heave", tmp_path / "a", ros_env, "--until", "6", "--no-plots")
    _, second = _run("heave", tmp_path / "b", ros_env, "--until", "6", "--no-plots")
    a, b = read_run(first), read_run(second)
    np.testing.assert_array_equal(a.odom_t, b.odom_t)
    np.testing.assert_array_equal(a.eta, b.eta)
    np.testing.assert_array_equal(a.nu, b.nu)
    for topic in SENSOR_TOPICS_RECORDED:  # the sensors' noise too, byte for byte (seeded)
        assert _raw(first, topic) == _raw(second, topic), topic


SENSOR_TOPICS_RECORDED = (
    "/maarco/imu/data",
    "/maarco/pressure",
    "/maarco/depth",
    "/maarco/dvl/twist",
    "/maarco/gps/fix",
    "/maarco/altimeter",
    "/maarco/ice_range",
)


def _raw(bag: Path, topic: str) -> list[tuple[int, bytes]]:
    from rosbags.rosbag2 import Reader

    with Reader(bag) as reader:
        connections = [c for c in reader.connections if c.topic == topic]
        return [(t, bytes(data)) for _, t, data in reader.messages(connections=connections)]


def test_paper_preset_shows_the_pitch_divergence(tmp_path: Path, ros_env: dict[str, str]) -> None:
    summary, _ = _run("sink-surge-heave", tmp_path, ros_env, "--preset", "paper", "--until", "31", "--no-plots")
    assert summary["pitch_max_rad"] > 0.5  # from 28.9 s


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["run", "loop-the-loop"], "unknown scenario"),
        (["run", "surge", "--preset", "sideways"], "invalid choice: 'sideways'"),
        (["run", "surge", "--params", "/nonexistent/params.yaml"], "cannot read parameter file"),
        (["bag", "info", "/nonexistent/bag"], "no such bag"),
    ],
)
def test_bad_input_is_a_one_line_error(args: list[str], message: str, ros_env: dict[str, str]) -> None:
    result = maarco(*args, env=ros_env)
    assert result.returncode == 2
    assert message in result.stderr and len(result.stderr.strip().splitlines()) == 1


def test_existing_bag_is_never_overwritten(tmp_path: Path, ros_env: dict[str, str]) -> None:
    bag = tmp_path / "bag"
    bag.mkdir()
    (bag / "keep.txt").write_text("mine")
    result = maarco("run", "surge", "--bag", str(bag), env=ros_env)
    assert result.returncode == 2 and "exists already" in result.stderr
    assert (bag / "keep.txt").read_text() == "mine"


def test_bad_parameter_file_value_is_a_one_line_error(tmp_path: Path, ros_env: dict[str, str]) -> None:
    params = tmp_path / "p.yaml"
    params.write_text("/**:\n  ros__parameters:\n    a_cc: 0.01\n")
    result = maarco("run", "surge", "--bag", str(tmp_path / "bag"), "--params", str(params), env=ros_env)
    assert result.returncode == 2 and "a_cc" in result.stderr
    assert not (tmp_path / "bag").exists()


def test_truncated_bag_is_a_clear_error(tmp_path: Path, ros_env: dict[str, str]) -> None:
    bag = tmp_path / "broken"
    bag.mkdir()
    (bag / "metadata.yaml").write_text("rosbag2_bagfile_information: [")
    result = maarco("bag", "info", str(bag), env=ros_env)
    assert result.returncode == 2 and "not a readable rosbag2 bag" in result.stderr


def test_dive_and_surface_runs_through_the_nodes_and_headless_with_identical_odometry(
    tmp_path: Path, ros_env: dict[str, str]
) -> None:
    """The real vehicle's scenario (water ballast, the surface, screw drives) through the nodes:
    afloat, flooding and down through the surface to 1 m (its first 40 s; the whole dive and the
    way back up are held in test/system/test_batch_loop.py)."""
    summary, lockstep = _run("dive-and-surface", tmp_path / "dds", ros_env, "--until", "40", "--no-plots")
    headless_run = ("--until", "40", "--headless", "--no-plots")
    scored, headless = _run("dive-and-surface", tmp_path / "headless", ros_env, *headless_run)
    a, b = read_run(lockstep), read_run(headless)
    # headless scores the messages it wrote, not the bag read back: the same figures
    from_bag = score(b, get_scenario("dive-and-surface").cut(40.0), START_TIME)
    assert {key: scored[key] for key in from_bag} == json.loads(json.dumps(from_bag))
    assert len(a.odom_t) == 40 * 50 + 1
    np.testing.assert_array_equal(a.odom_t, b.odom_t)
    np.testing.assert_array_equal(a.eta, b.eta)
    np.testing.assert_array_equal(a.nu, b.nu)
    assert summary["sim_time_s"] == pytest.approx(40.0) and summary["pos_max_m"] < 0.1
    depth = 2.0 - a.eta[:, 2]
    assert depth.min() < 0.05 and depth.max() > 0.95  # it floats, then dives to 1 m


def test_a_calibrated_params_file_reaches_both_nodes_as_it_does_headless(
    tmp_path: Path, ros_env: dict[str, str]
) -> None:
    """`coefficients:` overrides and drive gains, nested in a /** section, for the plant and the
    controller's model alike: the nodes' odometry is the headless run's, and not the default's."""
    params = tmp_path / "calibrated.yaml"
    params.write_text("/**:\n  ros__parameters:\n    thrust_gain: [0.8, 1.1]\n"
                      "    coefficients:\n      X_uu: -20.0\n      N_rr: -0.2\n")  # fmt: skip
    _, nodes = _run("surge", tmp_path / "dds", ros_env, "--params", str(params), "--until", "10", "--no-plots")
    _, headless = _run(
        "surge", tmp_path / "headless", ros_env, "--params", str(params), "--headless", "--until", "10", "--no-plots"
    )
    _, default = _run("surge", tmp_path / "default", ros_env, "--headless", "--until", "10", "--no-plots")
    a, b, c = read_run(nodes), read_run(headless), read_run(default)
    np.testing.assert_array_equal(a.eta, b.eta)
    np.testing.assert_array_equal(a.commands, b.commands)
    assert np.abs(a.commands - c.commands).max() > 0.2  # the controller compensates the weaker left drive


def test_an_input_schedule_plays_open_loop_through_the_nodes_as_headless(
    tmp_path: Path, ros_env: dict[str, str]
) -> None:
    """`maarco run --inputs FILE.csv`: the schedule's commands reach the simulator as they are, in
    lockstep through the nodes and headless alike, and the summary says nothing was tracked."""
    schedule = tmp_path / "steps.csv"
    schedule.write_text("time,T_L,T_R,b_L,b_R\n0,1.0,1.0,0,0\n2,0.5,-0.5,0.2,0.2\n4,0,0,0,0\n")
    bags = {}
    for mode in ("lockstep", "headless"):
        bags[mode], summary_file = tmp_path / f"{mode}-bag", tmp_path / f"{mode}.json"
        extra = ["--headless"] if mode == "headless" else []
        result = maarco(
            "run",
            "--inputs",
            str(schedule),
            "--bag",
            str(bags[mode]),
            "--summary",
            str(summary_file),
            "--no-plots",
            *extra,
            env=ros_env,
        )
        assert result.returncode == 0, result.stderr + result.stdout
    summary = json.loads(summary_file.read_text())
    a, b = read_run(bags["lockstep"]), read_run(bags["headless"])
    np.testing.assert_array_equal(a.eta, b.eta)
    assert summary["open_loop"] and summary["sim_time_s"] == pytest.approx(4.0) and a.open_loop
    t = a.command_t - a.command_t[0]
    np.testing.assert_array_equal(a.commands[t < 1.99], [[1.0, 1.0, 0.0, 0.0]] * int((t < 1.99).sum()))
    np.testing.assert_array_equal(a.commands[(t > 2.01) & (t < 3.99)][0], [0.5, -0.5, 0.2, 0.2])
