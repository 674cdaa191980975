"""The rest of the `maarco` command through real processes: headless and realtime runs, bag play,
the recorder killed and its bag repaired, faults of a run, and `maarco up`."""

import contextlib
import json
import os
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
import rclpy
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from nav_msgs.msg import Path as PathMsg
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosbags.rosbag2 import Reader
from rosgraph_msgs.msg import Clock
from support import MAARCO, RosPeer, maarco

from maarco_bringup_scripts.bag_reader import read_run
from maarco_bringup_scripts.typestore import typestore
from maarco_msgs.msg import DriveCommand
from maarco_ros.wire import PathPoses, encode_path

RELIABLE = QoSProfile(depth=1000, history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(
    depth=1,
    history=HistoryPolicy.KEEP_LAST,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)


def _summary(*args: str, tmp_path: Path, env: dict[str, str]) -> dict:  # type: ignore[type-arg]
    out = tmp_path / f"summary-{len(list(tmp_path.iterdir()))}.json"
    result = maarco("run", *args, "--summary", str(out), "--no-plots", env=env)
    assert result.returncode == 0, result.stderr + result.stdout
    return json.loads(out.read_text())  # type: ignore[no-any-return]


def test_headless_run_records_the_same_odometry_as_lockstep_through_dds(tmp_path: Path, ros_env) -> None:  # type: ignore[no-untyped-def]
    """Every recorded stream, sensors' noise included, over the sink and the start of the surge."""
    headless = _summary(
        "sink-surge-heave", "--until", "20", "--headless", "--bag", str(tmp_path / "h"), tmp_path=tmp_path, env=ros_env
    )
    assert headless["mode"] == "headless" and headless["pos_max_m"] <= 3e-3 and headless["heading_max_rad"] <= 2e-3
    _summary("sink-surge-heave", "--until", "20", "--bag", str(tmp_path / "d"), tmp_path=tmp_path, env=ros_env)
    a, b = read_run(tmp_path / "h"), read_run(tmp_path / "d")
    np.testing.assert_array_equal(a.odom_t, b.odom_t)
    np.testing.assert_array_equal(a.eta, b.eta)  # bit for bit: the same Simulator, the same law
    assert a.counts == b.counts
    for topic in ("/maarco/imu/data", "/maarco/dvl/twist", "/tf", "/tf_static"):  # the same streams, noise included
        assert _raw(tmp_path / "h", topic) == _raw(tmp_path / "d", topic), topic


def _raw(bag: Path, topic: str) -> list[tuple[int, bytes]]:
    with Reader(bag) as reader:
        connections = [c for c in reader.connections if c.topic == topic]
        return [(t, bytes(data)) for _, t, data in reader.messages(connections=connections)]


def test_headless_takes_the_nodes_parameters(tmp_path: Path, ros_env) -> None:  # type: ignore[no-untyped-def]
    params = tmp_path / "p.yaml"
    params.write_text("/**:\n  ros__parameters:\n    integrator_dt: 0.0025\n    thrust_time_constant: 0.2\n"
                      "    k_gain: [20.0, 20.0, 20.0, 2.0, 2.0, 2.0]\n")  # fmt: skip
    base = _summary("surge", "--headless", "--bag", str(tmp_path / "a"), tmp_path=tmp_path, env=ros_env)
    lagged = _summary(
        "surge", "--headless", "--params", str(params), "--bag", str(tmp_path / "b"), tmp_path=tmp_path, env=ros_env
    )
    assert lagged["pos_max_m"] != base["pos_max_m"]  # the actuator lag and gains took effect
    assert lagged["pos_max_m"] < 0.05


def test_short_realtime_run(tmp_path: Path, ros_env) -> None:  # type: ignore[no-untyped-def]
    params = tmp_path / "fast.yaml"
    params.write_text("/**/sim_node:\n  ros__parameters:\n    real_time_factor: 5.0\n")
    summary = _summary(
        "yaw",
        "--mode",
        "realtime",
        "--params",
        str(params),
        "--bag",
        str(tmp_path / "rt"),
        tmp_path=tmp_path,
        env=ros_env,
    )
    assert summary["mode"] == "realtime"
    assert summary["pos_max_m"] <= 1e-2 and summary["heading_max_rad"] <= 2e-2
    assert summary["real_time_factor"] < 6.0  # paced by the wall clock at 5x, not as fast as possible


def test_play_keeps_order_and_timing(tmp_path: Path, ros_env, ros_peer: RosPeer) -> None:  # type: ignore[no-untyped-def]
    bag = tmp_path / "bag"
    assert maarco("run", "surge", "--headless", "--bag", str(bag), "--no-plots", env=ros_env).returncode == 0
    received: list[tuple[float, float]] = []  # (arrival wall time, header stamp)
    paths: list[PathMsg] = []
    ros_peer.node.create_subscription(
        Odometry,
        "/maarco/odom",
        lambda m: received.append((time.monotonic(), m.header.stamp.sec + m.header.stamp.nanosec * 1e-9)),
        RELIABLE,
    )
    ros_peer.node.create_subscription(PathMsg, "/maarco/reference", paths.append, LATCHED)
    player = subprocess.Popen(
        [
            *MAARCO,
            "bag",
            "play",
            str(bag),
            "--rate",
            "5",
            "--topics",
            "/maarco/odom",
            "/maarco/reference",
            "--wait-for-subscribers",
        ],
        env=ros_env,
    )
    assert ros_peer.spin_until(lambda: player.poll() is not None and len(received) >= 1251, 60)
    assert player.returncode == 0
    stamps = [stamp for _, stamp in received]
    assert len(stamps) == 1251 and stamps == sorted(stamps)
    with Reader(bag) as reader:
        recorded = [t * 1e-9 for c, t, _ in reader.messages() if c.topic == "/maarco/odom"]
    assert stamps == pytest.approx(recorded)
    arrival = np.array([t for t, _ in received])
    # Paced by the recorded timing at 5x (5 s for the 25 s bag): wide bounds, for a loaded 2-core
    # machine; this checks the pacing, not the speed of the machine.
    lateness = (arrival - arrival[0]) - (np.array(recorded) - recorded[0]) / 5
    assert 0.8 * 25.0 / 5 < arrival[-1] - arrival[0] < 2 * 25.0 / 5
    assert np.percentile(lateness, 95) - np.percentile(lateness, 5) < 0.5
    assert len(paths) == 1 and len(paths[0].poses) == 501


def test_record_discovers_the_type_and_stops_cleanly_on_ctrl_c(tmp_path: Path, ros_env, ros_peer: RosPeer) -> None:  # type: ignore[no-untyped-def]
    bag = tmp_path / "bag"
    recorder = subprocess.Popen([*MAARCO, "record", "/test/cmd", "--bag", str(bag)], env=ros_env)  # no type given
    pub = ros_peer.node.create_publisher(DriveCommand, "/test/cmd", RELIABLE)
    assert ros_peer.spin_until(lambda: pub.get_subscription_count() > 0, 30)
    policies = _scheduling_policies(recorder.pid)  # matched: its DDS threads run
    assert len(policies) > 1 and set(policies) == {os.SCHED_BATCH}, policies  # it yields on wake-up, all threads
    for k in range(500):  # a burst: KEEP_ALL loses nothing
        msg = DriveCommand()
        msg.thrust_left = float(k)
        pub.publish(msg)
    assert pub.wait_for_all_acked(rclpy.duration.Duration(seconds=10))
    recorder.send_signal(signal.SIGINT)
    assert recorder.wait(30) == 0
    with Reader(bag) as reader:
        (connection,) = reader.connections
        assert connection.msgtype == "maarco_msgs/msg/DriveCommand" and connection.msgcount == 500
        store = typestore()
        sent = [store.deserialize_cdr(raw, connection.msgtype).thrust_left for _, _, raw in reader.messages()]
    assert sent == [float(k) for k in range(500)]  # in order, though the recorder takes them in batches


def _scheduling_policies(pid: int) -> list[int]:
    """The scheduling policy of each thread of process `pid`."""
    policies = []
    for thread in os.listdir(f"/proc/{pid}/task"):
        with contextlib.suppress(ProcessLookupError):  # (a thread that ended meanwhile)
            policies.append(os.sched_getscheduler(int(thread)))
    return policies


def test_recorder_publishes_a_latched_message_from_its_bytes(tmp_path: Path, ros_env, ros_peer: RosPeer) -> None:  # type: ignore[no-untyped-def]
    """How a run's reference goes out (the orchestrator imports no rclpy): the recorder publishes a
    file's serialized Path latched, a late reader gets it, and the bag records it too; a missing
    file is a one-line error."""
    reference = tmp_path / "reference.cdr"
    reference.write_bytes(encode_path(PathPoses("odom", [1_000_000_000], [(1.0, 2.0, 3.0)], [(1.0, 0.0, 0.0, 0.0)])))
    bag = tmp_path / "bag"
    topic = "/maarco/reference:nav_msgs/msg/Path"
    publish = ["--latched", "/maarco/reference", "--publish-latched", f"{topic}={reference}"]
    recorder = subprocess.Popen(
        [*MAARCO, "record", topic, "--bag", str(bag), *publish],
        env=ros_env,
        stderr=subprocess.PIPE,
        text=True,
    )
    got: list[PathMsg] = []
    try:
        ros_peer.node.create_subscription(PathMsg, "/maarco/reference", got.append, LATCHED)
        assert ros_peer.spin_until(lambda: bool(got), 60)
    finally:
        recorder.send_signal(signal.SIGINT)
        _, err = recorder.communicate(timeout=30)
    assert recorder.returncode == 0, err
    position = got[0].poses[0].pose.position
    assert (got[0].header.frame_id, position.x, position.y, position.z) == ("odom", 1.0, 2.0, 3.0)
    with Reader(bag) as reader:
        assert [c.msgcount for c in reader.connections] == [1]
    missing = maarco(
        "record", "/x", "--bag", str(tmp_path / "b2"), "--publish-latched", f"{topic}=/nowhere.cdr", env=ros_env
    )
    assert missing.returncode == 2 and "no file /nowhere.cdr" in missing.stderr, missing.stderr


def test_record_warns_about_a_topic_nobody_publishes(tmp_path: Path, ros_env, ros_peer: RosPeer) -> None:  # type: ignore[no-untyped-def]
    """A misspelt topic records nothing; after a few seconds the recorder says so, and what it
    might have meant."""
    pub = ros_peer.node.create_publisher(DriveCommand, "/maarco/drive_cmd", RELIABLE)
    log = tmp_path / "recorder.log"
    with log.open("w") as stderr:
        recorder = subprocess.Popen(
            [*MAARCO, "record", "/maarco/drive_cmdd", "--bag", str(tmp_path / "bag")],
            env=ros_env,
            stderr=stderr,
            text=True,
        )
        warned = ros_peer.spin_until(lambda: "no publisher of /maarco/drive_cmdd yet" in log.read_text(), 60)
        assert pub.get_subscription_count() == 0
        recorder.send_signal(signal.SIGINT)
        assert recorder.wait(30) == 0
    assert warned and "did you mean /maarco/drive_cmd?" in log.read_text(), log.read_text()


def test_recorder_notes_when_it_reached_the_last_stamp(tmp_path: Path, ros_env, ros_peer: RosPeer) -> None:  # type: ignore[no-untyped-def]
    """--until-stamp ends the recording by itself; --reached-file gets the monotonic time it got
    there (a run's wall time ends then, not after the recorder's drain and close)."""
    bag, reached = tmp_path / "bag", tmp_path / "reached"
    recorder = subprocess.Popen(
        [
            *MAARCO,
            "record",
            "/clock:rosgraph_msgs/msg/Clock",
            "--bag",
            str(bag),
            "--stamp-from-header",
            "--until-stamp",
            "2.0",
            "--reached-file",
            str(reached),
        ],
        env=ros_env,
    )
    pub = ros_peer.node.create_publisher(Clock, "/clock", RELIABLE)
    assert ros_peer.spin_until(lambda: pub.get_subscription_count() > 0, 30)
    for sec in (1, 2):
        msg = Clock()
        msg.clock.sec = sec
        before_last = time.monotonic()  # (the recorder may note it before publish() returns here)
        pub.publish(msg)
    assert recorder.wait(30) == 0
    assert before_last < float(reached.read_text()) < time.monotonic()
    with Reader(bag) as reader:
        assert reader.message_count == 2


def test_recorder_ends_a_stalled_run_with_an_error_keeping_its_bag(tmp_path: Path, ros_env, ros_peer: RosPeer) -> None:  # type: ignore[no-untyped-def]
    """--stall-timeout: once a topic waited for has stopped advancing short of --until-stamp, the
    recorder ends (code 1) with an error naming each topic's last stamp, and the bag keeps what came."""
    bag = tmp_path / "bag"
    recorder = subprocess.Popen(
        [
            *MAARCO,
            "record",
            "/clock:rosgraph_msgs/msg/Clock",
            "/maarco/drive_cmd:maarco_msgs/msg/DriveCommand",
            "--bag",
            str(bag),
            "--stamp-from-header",
            "--until-stamp",
            "5.0",
            "--stall-timeout",
            "2.0",
        ],
        env=ros_env,
        stderr=subprocess.PIPE,
        text=True,
    )
    pub = ros_peer.node.create_publisher(Clock, "/clock", RELIABLE)
    assert ros_peer.spin_until(lambda: pub.get_subscription_count() > 0, 30)
    msg = Clock()
    msg.clock.sec = 1
    pub.publish(msg)
    _, err = recorder.communicate(timeout=30)
    assert recorder.returncode == 1, err
    assert "[ERROR] the run stalled: no topic advanced for 2 s (wall)" in err, err
    assert "/maarco/drive_cmd never, /clock at 1.000 s" in err, err
    with Reader(bag) as reader:
        assert reader.message_count == 1
    for flag, value in (("--stall-timeout", "0"), ("--stall-timeout", "nan"), ("--until-stamp", "-1")):
        refused = maarco("record", "/clock", "--bag", str(tmp_path / "b2"), flag, value, env=ros_env)
        assert refused.returncode == 2 and f"{flag}: expected" in refused.stderr, refused.stderr


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_killed_recorder_leaves_a_repairable_bag(storage: str, tmp_path: Path, ros_env, ros_peer: RosPeer) -> None:  # type: ignore[no-untyped-def]
    bag = tmp_path / "bag"
    recorder = subprocess.Popen(
        [
            *MAARCO,
            "record",
            "/test/drive_cmd:maarco_msgs/msg/DriveCommand",
            "--bag",
            str(bag),
            "--storage",
            storage,
            "--stamp-from-header",
        ],
        env=ros_env,
    )
    pub = ros_peer.node.create_publisher(DriveCommand, "/test/drive_cmd", RELIABLE)
    assert ros_peer.spin_until(lambda: pub.get_subscription_count() > 0, 30)
    start = time.time()
    sent = 0
    while time.time() - start < 4.0:  # 4 s at 200 Hz, stamped with the wall clock
        msg = DriveCommand()
        now = time.time()
        msg.header.stamp.sec, msg.header.stamp.nanosec = int(now), int((now % 1) * 1e9)
        msg.thrust_left = float(sent)
        pub.publish(msg)
        sent += 1
        ros_peer.spin_until(lambda: False, 0.005)
    killed_at = time.time()
    recorder.send_signal(signal.SIGKILL)
    recorder.wait(10)
    info = maarco("bag", "info", str(bag), env=ros_env)
    assert info.returncode == 2 and "maarco bag repair" in info.stderr
    repaired = tmp_path / "fixed"
    result = maarco("bag", "repair", str(bag), "--out", str(repaired), env=ros_env)
    assert result.returncode == 0, result.stderr
    with Reader(repaired) as reader:
        stamps = [t * 1e-9 for _, t, _ in reader.messages()]
    assert len(stamps) > 0.5 * sent
    assert killed_at - stamps[-1] < 3.0  # flushed every second: about that is lost (wide, for a loaded machine)
    assert maarco("bag", "info", str(repaired), env=ros_env).returncode == 0
    assert maarco("plot", str(bag), env=ros_env).returncode == 2  # the damaged one: clear error


def _children(pid: int) -> dict[int, str]:
    found = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = Path(f"/proc/{entry}/stat").read_text().rsplit(")", 1)[1].split()
                if int(stat[1]) == pid:
                    found[int(entry)] = Path(f"/proc/{entry}/cmdline").read_text().replace("\0", " ")
            except (OSError, IndexError):
                continue
    return found


def _alive(pid: int) -> bool:
    """Running (not gone, not a zombie waiting to be reaped)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def _start_run_and_wait(tmp_path: Path, env: dict[str, str]) -> tuple[subprocess.Popen[str], Path]:
    bag = tmp_path / "bag"
    run = subprocess.Popen(
        [*MAARCO, "run", "sink-yaw-surge", "--bag", str(bag), "--no-plots"],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 60
    while sum(f.stat().st_size for f in bag.glob("*.mcap")) < 16384:  # stepping: a flushed chunk is in
        assert time.monotonic() < deadline and run.poll() is None, run.communicate()
        time.sleep(0.05)
    time.sleep(0.5)  # mid-run
    return run, bag


def test_killed_controller_ends_the_run_with_a_finalised_bag(tmp_path: Path, ros_env) -> None:  # type: ignore[no-untyped-def]
    run, bag = _start_run_and_wait(tmp_path, ros_env)
    controller = next(pid for pid, cmd in _children(run.pid).items() if "controller_node" in cmd)
    os.kill(controller, signal.SIGKILL)
    _, err = run.communicate(timeout=60)
    assert run.returncode == 1
    assert "controller_node exited early" in err
    with Reader(bag) as reader:  # finalised: rosbags opens it without repair
        assert reader.message_count > 0


def test_ctrl_c_ends_the_run_with_a_finalised_bag(tmp_path: Path, ros_env) -> None:  # type: ignore[no-untyped-def]
    run, bag = _start_run_and_wait(tmp_path, ros_env)
    run.send_signal(signal.SIGINT)
    _, err = run.communicate(timeout=60)
    assert run.returncode == 1
    assert err.strip().endswith(f"interrupted (Ctrl-C): the nodes were stopped; the bag {bag} keeps what was recorded")
    assert not _children(run.pid)
    with Reader(bag) as reader:
        assert reader.message_count > 0


def test_killed_orchestrator_leaves_no_orphans_and_a_finalised_bag(tmp_path: Path, ros_env) -> None:  # type: ignore[no-untyped-def]
    run, bag = _start_run_and_wait(tmp_path, ros_env)
    children = list(_children(run.pid))
    run.kill()
    run.communicate(timeout=30)
    deadline = time.monotonic() + 30
    while any(_alive(pid) for pid in children):
        assert time.monotonic() < deadline, "children outlived the orchestrator"
        time.sleep(0.1)
    with Reader(bag) as reader:  # the recorder got SIGTERM and closed the bag
        assert reader.message_count > 0


@pytest.mark.parametrize("command", ["play", "plot"])
def test_missing_or_truncated_bag(command: str, tmp_path: Path, ros_env) -> None:  # type: ignore[no-untyped-def]
    args = ["bag", "play"] if command == "play" else ["plot"]
    missing = maarco(*args, str(tmp_path / "nothing"), env=ros_env)
    assert missing.returncode == 2 and "no such bag" in missing.stderr
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "metadata.yaml").write_text("rosbag2_bagfile_information: {version: 9}\n")
    result = maarco(*args, str(broken), env=ros_env)
    assert result.returncode == 2 and len(result.stderr.strip().splitlines()) == 1


def test_scenarios_are_listed(ros_env) -> None:  # type: ignore[no-untyped-def]
    lines = maarco("scenarios", env=ros_env).stdout.splitlines()
    assert [line.split()[0] for line in lines] == [
        "surge",
        "heave",
        "yaw",
        "sink-surge-heave",
        "sink-yaw-surge",
        "dive-and-surface",
        "current-hold",
        "drive-fault",
        "excite",
        "pitch-track",
        "snow-traverse",
        "ice-roll",
        "shore-exit",
        "under-ice",
    ]
    assert lines[5].endswith("[realistic]")


def test_up_tracks_a_path_from_another_program(tmp_path: Path, ros_env, ros_peer: RosPeer) -> None:  # type: ignore[no-untyped-def]
    service = subprocess.Popen(
        [*MAARCO, "up", "--bag", str(tmp_path / "bag")],
        env=ros_env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    odom: list[Odometry] = []
    clock: list[Clock] = []
    ros_peer.node.create_subscription(Odometry, "/maarco/odom", odom.append, RELIABLE)
    ros_peer.node.create_subscription(Clock, "/clock", clock.append, 10)
    path_pub = ros_peer.node.create_publisher(PathMsg, "/maarco/reference", LATCHED)
    try:
        # Like another stack would: follow /clock, send a Path that starts 1 s from now, in sim time.
        assert ros_peer.spin_until(lambda: bool(clock) and path_pub.get_subscription_count() >= 2, 60)
        now = clock[-1].clock.sec + clock[-1].clock.nanosec * 1e-9
        bad = PathMsg()
        bad.header.frame_id = "map"  # rejected, and the console of `maarco up` says so
        path_pub.publish(bad)
        ros_peer.spin_until(lambda: False, 1.0)  # (the controller keeps one Path: let it take this one first)
        path = PathMsg()
        path.header.frame_id = "odom"
        for k in range(41):  # 2 s down to z = -0.05 m
            pose = PoseStamped()
            pose.header.frame_id = "odom"
            pose.header.stamp.sec, pose.header.stamp.nanosec = divmod(round((now + 1 + 0.05 * k) * 1e9), 10**9)
            s = k / 40
            pose.pose.position.z = -0.05 * (10 * s**3 - 15 * s**4 + 6 * s**5)
            pose.pose.orientation.w = 1.0
            path.poses.append(pose)
        path_pub.publish(path)
        assert ros_peer.spin_until(lambda: odom[-1].header.stamp.sec > now + 4, 60)
    finally:
        service.send_signal(signal.SIGINT)
        out, err = service.communicate(timeout=60)
    assert service.returncode == 0, err
    assert "[controller_node] [WARN]" in err and "rejected reference Path: frame_id is 'map'" in err, err
    last = out.strip().splitlines()[-1]  # what it did, when it stops
    assert last.startswith("maarco up: stopped after") and f"Bag {tmp_path / 'bag'}:" in last, out
    assert odom[-1].pose.pose.position.z == pytest.approx(-0.05, abs=1e-3)
    with Reader(tmp_path / "bag") as reader:
        assert {c.topic for c in reader.connections} >= {"/maarco/odom", "/maarco/reference", "/clock"}


def test_up_without_a_recorder_runs_unpaused(ros_env, ros_peer: RosPeer) -> None:  # type: ignore[no-untyped-def]
    """Without a bag or a view nobody would resume the simulator: it starts unpaused."""
    service = subprocess.Popen([*MAARCO, "up"], env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    clock: list[Clock] = []
    ros_peer.node.create_subscription(Clock, "/clock", clock.append, 10)
    try:
        assert ros_peer.spin_until(lambda: len(clock) >= 2 and clock[-1].clock.sec >= 3, 60)
    finally:
        service.send_signal(signal.SIGINT)
        out, err = service.communicate(timeout=60)
    assert service.returncode == 0, err
    assert out.strip().splitlines()[-1].startswith("maarco up: stopped after"), out


def test_isolated_environment_announces_fast_unless_the_user_has_a_profile(monkeypatch: pytest.MonkeyPatch) -> None:
    from maarco_bringup_scripts.ros_env import FASTDDS_PROFILE_KEYS, ros_environment

    for key in FASTDDS_PROFILE_KEYS:
        monkeypatch.delenv(key, raising=False)
    profile = Path(ros_environment(150)["FASTRTPS_DEFAULT_PROFILES_FILE"])
    assert "<leaseAnnouncement>" in profile.read_text()
    assert not any(key in ros_environment(None) for key in FASTDDS_PROFILE_KEYS)  # `maarco up`: as the user has it
    monkeypatch.setenv("FASTDDS_DEFAULT_PROFILES_FILE", "/their/profile.xml")
    env = ros_environment(150)
    assert env["FASTDDS_DEFAULT_PROFILES_FILE"] == "/their/profile.xml" and "FASTRTPS_DEFAULT_PROFILES_FILE" not in env
