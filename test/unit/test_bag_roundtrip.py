"""A rosbags bag with DriveCommand, Odometry and Path reads back equal in mcap and sqlite3, with
maarco_msgs registered from the package's .msg files."""

from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import Reader, StoragePlugin, Writer

from maarco_bringup_scripts.bag_writer import BagWriter
from maarco_bringup_scripts.typestore import typestore


def _messages() -> list[tuple[str, str, object]]:
    store = typestore()
    types = store.types
    Header, Time = types["std_msgs/msg/Header"], types["builtin_interfaces/msg/Time"]
    Pose, PoseStamped = types["geometry_msgs/msg/Pose"], types["geometry_msgs/msg/PoseStamped"]
    Point, Quaternion = types["geometry_msgs/msg/Point"], types["geometry_msgs/msg/Quaternion"]
    Odometry = types["nav_msgs/msg/Odometry"]
    PoseWithCov, TwistWithCov = (
        types["geometry_msgs/msg/PoseWithCovariance"],
        types["geometry_msgs/msg/TwistWithCovariance"],
    )
    Twist, Vector3 = types["geometry_msgs/msg/Twist"], types["geometry_msgs/msg/Vector3"]
    DriveCommand = types["maarco_msgs/msg/DriveCommand"]
    Path_ = types["nav_msgs/msg/Path"]

    def header(k: int, frame: str) -> object:
        return Header(stamp=Time(sec=k, nanosec=500), frame_id=frame)

    def pose(k: int) -> object:
        return Pose(position=Point(x=k * 0.1, y=-k * 0.2, z=1.5), orientation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0))

    out: list[tuple[str, str, object]] = []
    for k in range(5):
        out.append(
            (
                "/maarco/drive_cmd",
                "maarco_msgs/msg/DriveCommand",
                DriveCommand(
                    header=header(k, "base_link"),
                    thrust_left=k + 0.5,
                    thrust_right=-k * 1.0,
                    ballast_left=0.25,
                    ballast_right=-4.9,
                ),
            )
        )
        out.append(
            (
                "/maarco/odom",
                "nav_msgs/msg/Odometry",
                Odometry(
                    header=header(k, "odom"),
                    child_frame_id="base_link",
                    pose=PoseWithCov(pose=pose(k), covariance=np.arange(36, dtype=np.float64)),
                    twist=TwistWithCov(
                        twist=Twist(linear=Vector3(x=0.1, y=0.0, z=-0.2), angular=Vector3(x=0.0, y=0.0, z=0.3)),
                        covariance=np.zeros(36),
                    ),
                ),
            )
        )
    out.append(
        (
            "/maarco/reference",
            "nav_msgs/msg/Path",
            Path_(
                header=header(0, "odom"),
                poses=[PoseStamped(header=header(k, "odom"), pose=pose(k)) for k in range(20)],
            ),
        )
    )
    return out


@pytest.mark.parametrize("storage", [StoragePlugin.MCAP, StoragePlugin.SQLITE3])
def test_bag_reads_back_equal(tmp_path: Path, storage: StoragePlugin) -> None:
    store = typestore()
    written = _messages()
    bag = tmp_path / "bag"
    writer = Writer(bag, version=9, storage_plugin=storage)
    writer.open()
    try:
        connections = {}
        for topic, msgtype, _ in written:
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, msgtype, typestore=store)
        for i, (topic, msgtype, msg) in enumerate(written):
            writer.write(connections[topic], 1_000 + i, store.serialize_cdr(msg, msgtype))
    finally:
        writer.close()

    with Reader(bag) as reader:
        read = [
            (conn.topic, conn.msgtype, store.deserialize_cdr(raw, conn.msgtype)) for conn, _, raw in reader.messages()
        ]
    assert len(read) == len(written)
    for (topic, msgtype, msg), (topic_r, msgtype_r, msg_r) in zip(written, read, strict=True):
        assert (topic, msgtype) == (topic_r, msgtype_r)
        assert store.serialize_cdr(msg_r, msgtype) == store.serialize_cdr(msg, msgtype)
        assert repr(msg_r) == repr(msg)


def test_bag_writer_writes_the_mcap_file_rosbags_writes(tmp_path: Path) -> None:
    """BagWriter writes mcap's Message records itself (a third of rosbags' cost per message): the
    file is byte for byte the one rosbags' Writer.write gives, over more than one chunk, and its
    metadata counts the same."""
    store = typestore()
    messages = [(topic, msgtype, bytes(store.serialize_cdr(msg, msgtype))) for topic, msgtype, msg in _messages()]
    messages = [messages[k % len(messages)] for k in range(4000)]  # about 2.5 MiB: three chunks
    ours = BagWriter(tmp_path / "ours" / "bag")
    theirs = BagWriter(tmp_path / "theirs" / "bag")
    for writer in (ours, theirs):
        for topic, msgtype, _ in messages:
            if topic not in writer.connections:
                writer.add_topic(topic, msgtype)
    for k, (topic, _, data) in enumerate(messages):
        ours.write(topic, 1_000 + k, data)
        theirs.writer.write(theirs.connections[topic], 1_000 + k, data)  # rosbags' own path
        theirs.counts[topic] += 1
    chunks = ours.writer.storage.chunks  # type: ignore[union-attr]
    ours.close()
    theirs.close()
    assert len(chunks) >= 2  # closed ones, and the last one closes with the file
    for name in ("bag.mcap", "metadata.yaml"):
        assert (tmp_path / "ours" / "bag" / name).read_bytes() == (tmp_path / "theirs" / "bag" / name).read_bytes()


def _odometry_bag(path: Path, frames: list[str], cut_last: bool = False) -> None:
    """A bag of one odometry message per frame id, at k seconds, at x = 0.1 k, yawed 0.2 k rad (the
    last cut in its pose with `cut_last`)."""
    import math

    from maarco_ros import wire

    writer = BagWriter(path)
    writer.add_topic("/maarco/odom", "nav_msgs/msg/Odometry")
    for k, frame in enumerate(frames):
        half = 0.1 * k
        data = wire.encode_odometry(
            (k, 0), frame, "base_link", (0.1 * k, 0.0, -1.0), (0.0, 0.0, math.sin(half), math.cos(half)), [0.0] * 6
        )
        writer.write("/maarco/odom", k * 1_000_000_000, data[:60] if cut_last and k == len(frames) - 1 else data)
    writer.close()


@pytest.mark.parametrize("frames", [["odom"] * 4, ["odom", "world", "odom", "o"]], ids=["one-layout", "mixed"])
def test_a_runs_series_reads_the_same_decoded_a_topic_at_once_or_message_by_message(
    tmp_path: Path, frames: list[str]
) -> None:
    """read_run decodes each topic's messages together (wire.decode_columns); frame ids of other
    lengths take the message-by-message path, with the same series."""
    from maarco_bringup_scripts.bag_reader import read_run

    _odometry_bag(tmp_path / "bag", frames)
    run = read_run(tmp_path / "bag")
    k = np.arange(4)
    np.testing.assert_array_equal(run.odom_t, k * 1.0)
    np.testing.assert_allclose(run.eta[:, 0], 0.1 * k, rtol=0, atol=1e-15)
    np.testing.assert_allclose(run.eta[:, 5], 0.2 * k, rtol=0, atol=1e-12)


def test_a_message_cut_short_in_a_bag_is_a_clear_error(tmp_path: Path) -> None:
    from maarco_bringup_scripts.bag_reader import BagError, read_run

    _odometry_bag(tmp_path / "bag", ["odom"] * 3, cut_last=True)
    with pytest.raises(BagError, match=r"truncated or corrupt.*Odometry without pose\.pose\.orientation"):
        read_run(tmp_path / "bag")
