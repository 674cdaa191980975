"""maarco_ros.wire against rclpy's own serialization (no DDS): every encoder's bytes deserialize to
the intended message, in rclpy and in rosbags, and every decoder reads rclpy's bytes back."""

import math

import pytest
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock

from maarco_bringup_scripts.typestore import typestore
from maarco_msgs.msg import DriveCommand, DriveRateCommand, DriveState, TrackingStatus
from maarco_ros import wire

FRAMES = ["odom", "base_link", "", "a", "abc", "abcd", "world/ünïcode"]  # every alignment of what follows


@pytest.mark.parametrize("frame_id", FRAMES)
@pytest.mark.parametrize("child_frame_id", ["base_link", "", "xyz"])
def test_odometry_encodes_as_rclpy_reads_it(frame_id: str, child_frame_id: str) -> None:
    data = wire.encode_odometry((12, 345), frame_id, child_frame_id, [1.0, -2.0, 3.5], [0.1, 0.2, 0.3, 0.9], range(6))
    msg = deserialize_message(data, Odometry)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec, msg.header.frame_id) == (12, 345, frame_id)
    assert msg.child_frame_id == child_frame_id
    p, q = msg.pose.pose.position, msg.pose.pose.orientation
    assert [p.x, p.y, p.z, q.x, q.y, q.z, q.w] == [1.0, -2.0, 3.5, 0.1, 0.2, 0.3, 0.9]
    t = msg.twist.twist
    assert [t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z] == list(range(6))
    assert not msg.pose.covariance.any() and not msg.twist.covariance.any()
    assert len(serialize_message(msg)) == len(data)
    assert typestore().deserialize_cdr(data, "nav_msgs/msg/Odometry").child_frame_id == child_frame_id


@pytest.mark.parametrize("frame_id", FRAMES)
def test_odometry_decodes_what_rclpy_writes(frame_id: str) -> None:
    msg = Odometry()
    msg.header.stamp.sec, msg.header.stamp.nanosec, msg.header.frame_id = -3, 999_999_999, frame_id
    msg.child_frame_id = "base_link"
    msg.pose.pose.position.x, msg.pose.pose.orientation.w = 4.25, 1.0
    msg.pose.covariance[0] = 7.0  # skipped, not mistaken for the twist
    msg.twist.twist.linear.y, msg.twist.twist.angular.z = -0.5, 0.125
    decoded = wire.decode_odometry(serialize_message(msg))
    assert decoded.stamp == (-3, 999_999_999) and decoded.frame_id == frame_id
    assert decoded.child_frame_id == "base_link"
    assert decoded.position == (4.25, 0.0, 0.0) and decoded.orientation_xyzw == (0.0, 0.0, 0.0, 1.0)
    assert decoded.twist == (0.0, -0.5, 0.0, 0.0, 0.0, 0.125)


@pytest.mark.parametrize("frame_id", FRAMES)
def test_drive_command_both_ways(frame_id: str) -> None:
    u = [1.5, -0.25, math.inf, -1e-300]
    msg = deserialize_message(wire.encode_drive_command((7, 8), frame_id, u), DriveCommand)
    assert [msg.thrust_left, msg.thrust_right, msg.ballast_left, msg.ballast_right] == u
    assert msg.header.frame_id == frame_id
    assert wire.decode_drive_command(serialize_message(msg)) == ((7, 8), frame_id, tuple(u))


def test_nan_survives_the_round_trip_for_the_node_to_reject() -> None:
    decoded = wire.decode_drive_command(wire.encode_drive_command((0, 0), "base_link", [math.nan, 0.0, 0.0, 0.0]))
    assert math.isnan(decoded.u[0])


@pytest.mark.parametrize("frame_id", FRAMES)
def test_drive_state_and_clock(frame_id: str) -> None:
    faults = ((0.5, 1.0), (False, True), (True, False), (0.0, 2e-6))
    data = wire.encode_drive_state(
        (1, 2),
        frame_id,
        [0.1, 0.2, 0.3, 0.4],
        [True, False, False, True],
        True,
        2**32 - 1,
        faults,
        (0.25, 1.0),
        (3.5, -1.0),
    )
    msg = deserialize_message(data, DriveState)
    assert msg.thrust_efficiency.tolist() == [0.5, 1.0] and msg.ballast_leak.tolist() == [0.0, 2e-6]
    assert (msg.drive_stopped, msg.ballast_stuck) == ([False, True], [True, False])
    assert msg.ballast_fill.tolist() == [0.25, 1.0] and msg.rotation_rate.tolist() == [3.5, -1.0]
    assert [msg.thrust_left, msg.thrust_right, msg.ballast_left, msg.ballast_right] == [0.1, 0.2, 0.3, 0.4]
    flags = [msg.thrust_left_saturated, msg.thrust_right_saturated, msg.ballast_left_saturated]
    assert [*flags, msg.ballast_right_saturated, msg.command_timed_out] == [True, False, False, True, True]
    assert msg.rejected_commands == 2**32 - 1 and msg.header.frame_id == frame_id
    assert msg.medium == DriveState.MEDIUM_WATER and msg.ground_contact == [False, False]
    clock = deserialize_message(wire.encode_clock((5, 6)), Clock)
    assert (clock.clock.sec, clock.clock.nanosec) == (5, 6)


def test_drive_state_on_the_ground() -> None:
    ground = ((True, True), (True, False), (30.5, 0.0), (6.5e-4, 0.0), (0.12, 0.0), (-0.8, 0.0), 2.5, 3)
    data = wire.encode_drive_state((1, 2), "base_link", [0.0] * 4, [False] * 4, False, 0, ground=ground)
    msg = deserialize_message(data, DriveState)
    assert msg.rate_commanded == [True, True] and msg.ground_contact == [True, False]
    assert msg.ground_load.tolist() == [30.5, 0.0] and msg.sinkage.tolist() == [6.5e-4, 0.0]
    assert msg.slip.tolist() == [0.12, 0.0] and msg.ground_torque.tolist() == [-0.8, 0.0]
    assert msg.belly_load == 2.5 and msg.medium == DriveState.MEDIUM_ICE


@pytest.mark.parametrize("frame_id", FRAMES)
def test_drive_rate_command_both_ways(frame_id: str) -> None:
    command = [2.0, -1.5, 0.25, math.nan]
    msg = deserialize_message(wire.encode_drive_rate_command((7, 8), frame_id, command), DriveRateCommand)
    assert (msg.rate_left, msg.rate_right, msg.ballast_left) == (2.0, -1.5, 0.25) and math.isnan(msg.ballast_right)
    msg.ballast_right = 0.5
    assert wire.decode_drive_rate_command(serialize_message(msg)) == ((7, 8), frame_id, (2.0, -1.5, 0.25, 0.5))
    with pytest.raises(wire.WireError):
        wire.decode_drive_rate_command(serialize_message(msg)[:-8])


@pytest.mark.parametrize("frame_id", FRAMES)
def test_tracking_status(frame_id: str) -> None:
    six = [[float(10 * k + i) for i in range(6)] for k in range(7)]
    fields = wire.TrackingFields(
        *six[:3],
        0.5,
        -0.25,
        *six[3:],
        [1.0, 2.0, 3.0, 4.0],
        [False, True, True, False],
        True,
        False,
        9.75,
        TrackingStatus.MODE_WRENCH,
    )
    msg = deserialize_message(wire.encode_tracking_status((3, 4), frame_id, fields), TrackingStatus)
    arrays = [msg.desired_pose, msg.desired_velocity, msg.pose_error, msg.composite_error, msg.commanded_wrench]
    assert [a.tolist() for a in [*arrays, msg.realised_wrench, msg.unrealised_wrench]] == six
    assert (msg.position_error_norm, msg.heading_error, msg.reference_time) == (0.5, -0.25, 9.75)
    assert msg.drive_command.tolist() == [1.0, 2.0, 3.0, 4.0] and msg.saturated == [False, True, True, False]
    assert (msg.allocation_singular, msg.has_reference, msg.header.frame_id) == (True, False, frame_id)
    assert msg.mode == TrackingStatus.MODE_WRENCH == 4


def test_malformed_bytes_are_a_clear_error() -> None:
    good = wire.encode_odometry((1, 2), "odom", "base_link", [0.0] * 3, [0.0, 0.0, 0.0, 1.0], [0.0] * 6)
    for bad, reason in [
        (good[:-1], "cut short"),
        (good[:20], "bad string length 5 at byte 12"),
        (b"", "not a plain-CDR"),
        (b"\x00\x07\x00\x00" + good[4:], "not a plain-CDR"),
        (good[:12] + b"\xff\xff\xff\x7f" + good[16:], "bad string length"),
    ]:
        with pytest.raises(wire.WireError, match=reason):
            wire.decode_odometry(bad)
    with pytest.raises(wire.WireError, match="DriveCommand cut short"):
        wire.decode_drive_command(wire.encode_drive_command((0, 0), "base_link", [0.0] * 4)[:-8])


def _flattened(msgtype: str, prefix: str = "") -> list[wire.Field]:
    """A message's primitive fields in .msg order, from its definition as rosbags parsed it (Jazzy's
    own .msg files, and maarco_msgs' from the package)."""
    from rosbags.typesys.base import Nodetype

    fields = []
    for name, (nodetype, detail) in typestore().fielddefs[msgtype][1]:
        path = f"{prefix}{name}"
        if nodetype == Nodetype.NAME:
            fields += _flattened(detail, f"{path}.")
        elif nodetype == Nodetype.BASE:
            fields.append(wire.Field(path, detail[0]))
        elif nodetype == Nodetype.ARRAY and detail[0][0] == Nodetype.BASE:
            fields.append(wire.Field(path, detail[0][1][0], detail[1]))
        else:
            raise AssertionError(f"{msgtype}.{path}: a field kind the codec does not write ({nodetype})")
    return fields


@pytest.mark.parametrize("msgtype", sorted(wire.LAYOUTS))
def test_codec_layouts_are_the_msg_definitions_field_by_field(msgtype: str) -> None:
    """A changed .msg (a field added, removed, retyped or moved) fails here, naming the field."""
    assert list(wire.LAYOUTS[msgtype]) == _flattened(msgtype)


def _sample(msgtype: str, padding: int, shift: int = 0) -> tuple[bytes, dict[str, object]]:
    """A message of msgtype serialized by rosbags, every field a value of its own (its strings
    `padding` characters longer, its numbers `shift` on), and the values by path."""
    import numpy as np
    from rosbags.typesys.base import Nodetype

    store = typestore()
    values: dict[str, object] = {}

    def build(name: str, prefix: str = "") -> object:
        kwargs = {}
        for k, (field, (nodetype, detail)) in enumerate(store.fielddefs[name][1]):
            path = f"{prefix}{field}"
            if nodetype == Nodetype.NAME:
                kwargs[field] = build(detail, f"{path}.")
                continue
            kind = detail[0] if nodetype == Nodetype.BASE else detail[0][1][0]
            n = k + shift
            integers = {"int32": -n, "uint32": n, "int8": -n, "uint8": n, "uint16": n}
            sample = {"string": f"frame{k}" + "x" * padding, "bool": n % 2 == 0, **integers}.get(kind, n + 0.25)
            value = sample if nodetype == Nodetype.BASE else np.array([sample] * detail[1], dtype=type(sample))
            kwargs[field] = value
            values[path] = value
        return store.types[name](**kwargs)

    return bytes(store.serialize_cdr(build(msgtype), msgtype)), values


@pytest.mark.parametrize("padding", range(8))
@pytest.mark.parametrize("msgtype", sorted(wire.LAYOUTS))
def test_decode_fields_reads_every_field_as_rosbags_does(msgtype: str, padding: int) -> None:
    """The bag reader's fast path: each field by its path, equal to rosbags' deserialization and to
    the field-by-field path, with strings of every length modulo 8 (every alignment of what follows)."""
    import numpy as np

    data, values = _sample(msgtype, padding)
    decoded = wire.decode_fields(msgtype, data)
    assert decoded == wire._decode_field_by_field(msgtype, data, older=False)
    assert set(decoded) == set(values)
    for path, value in values.items():
        expected = tuple(value.tolist()) if isinstance(value, np.ndarray) else value
        assert decoded[path] == expected, path


@pytest.mark.parametrize("padding", range(8))
@pytest.mark.parametrize("msgtype", sorted(wire.LAYOUTS))
def test_decode_columns_gives_each_numeric_field_of_many_messages_as_decode_fields_does(
    msgtype: str, padding: int
) -> None:
    """A run's series are decoded a topic at a time: every numeric field a column, row k equal to
    decode_fields of message k, its type kept (a bool a bool, an integer an integer)."""
    import numpy as np

    messages = [_sample(msgtype, padding, shift)[0] for shift in (0, 3, 10)]
    columns = wire.decode_columns(msgtype, messages)
    assert columns is not None
    one_by_one = [wire.decode_fields(msgtype, data) for data in messages]
    numeric = [f.path for f in wire.LAYOUTS[msgtype] if f.type != "string"]
    assert sorted(columns) == sorted(numeric)
    for path in numeric:
        for k, fields in enumerate(one_by_one):
            expected = fields[path]
            got = columns[path][k]
            assert (tuple(got.tolist()) if isinstance(got, np.ndarray) else got.item()) == expected, (path, k)
            assert type(got.item() if not isinstance(got, np.ndarray) else got.tolist()[0]) is type(
                expected if not isinstance(expected, tuple) else expected[0]
            ), path


def test_decode_columns_leaves_what_is_not_one_layout_to_decode_fields() -> None:
    """None (each message then decoded on its own, which says what is wrong) for strings of other
    lengths, a message cut short, big-endian bytes or none at all."""
    msgtype = "nav_msgs/msg/Odometry"
    first, other_frame = _sample(msgtype, 0)[0], _sample(msgtype, 1)[0]
    assert wire.decode_columns(msgtype, [first, first]) is not None
    assert wire.decode_columns(msgtype, [first, other_frame]) is None
    assert wire.decode_columns(msgtype, [first[:-8], first[:-8]]) is None
    assert wire.decode_columns(msgtype, [wire.CDR_BE + first[4:]]) is None
    assert wire.decode_columns(msgtype, []) is None
    same_length = bytearray(first)
    same_length[12:16] = (len("frame2x") + 1).to_bytes(4, "little")  # the frame_id's length, after the stamp
    assert wire.decode_columns(msgtype, [first, bytes(same_length)]) is None


@pytest.mark.parametrize("count", [0, 1, 3])
def test_tf_message_encodes_as_rclpy_reads_it(count: int) -> None:
    from tf2_msgs.msg import TFMessage

    transforms = [
        wire.Transform((7, 8 + k), FRAMES[k], FRAMES[k + 2], (1.0 + k, -2.0, 0.5), (0.0, 0.6, 0.0, 0.8))
        for k in range(count)
    ]
    msg = deserialize_message(wire.encode_tf_message(transforms), TFMessage)
    assert len(msg.transforms) == count
    for sent, got in zip(transforms, msg.transforms, strict=True):
        assert (got.header.stamp.sec, got.header.stamp.nanosec) == sent.stamp
        assert (got.header.frame_id, got.child_frame_id) == (sent.frame_id, sent.child_frame_id)
        t, r = got.transform.translation, got.transform.rotation
        assert (t.x, t.y, t.z) == sent.translation and (r.x, r.y, r.z, r.w) == sent.rotation_xyzw


def test_path_decodes_as_rclpy_writes_it_and_a_cut_one_is_rejected() -> None:
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Path

    path = Path()
    path.header.frame_id = "odom"
    for k, frame in enumerate(FRAMES):  # pose frames of every alignment
        pose = PoseStamped()
        pose.header.frame_id = frame
        pose.header.stamp.sec, pose.header.stamp.nanosec = k, 1000 + k
        pose.pose.position.x, pose.pose.position.z = 0.5 * k, -1.0
        pose.pose.orientation.w, pose.pose.orientation.z = 0.6, 0.8
        path.poses.append(pose)
    data = serialize_message(path)
    decoded = wire.decode_path(data)
    assert decoded.frame_id == "odom"
    assert decoded.stamps_ns == [k * 1_000_000_000 + 1000 + k for k in range(len(FRAMES))]
    assert decoded.positions == [(0.5 * k, 0.0, -1.0) for k in range(len(FRAMES))]
    assert decoded.quaternions_wxyz == [(0.6, 0.0, 0.0, 0.8)] * len(FRAMES)
    with pytest.raises(wire.WireError, match="cut short"):
        wire.decode_path(data[:-9])


@pytest.mark.parametrize("frame_id", FRAMES)
def test_path_encodes_as_rclpy_reads_it(frame_id: str) -> None:
    from nav_msgs.msg import Path

    poses = wire.PathPoses(
        frame_id,
        [1_500_000_000 + k for k in range(3)],
        [(0.5 * k, -0.25, -1.0) for k in range(3)],
        [(0.6, 0.0, 0.0, 0.8)] * 3,
    )
    data = wire.encode_path(poses)
    path = deserialize_message(data, Path)
    assert (path.header.frame_id, path.header.stamp.sec, path.header.stamp.nanosec) == (frame_id, 1, 500_000_000)
    assert [p.header.stamp.nanosec for p in path.poses] == [500_000_000 + k for k in range(3)]
    assert {p.header.frame_id for p in path.poses} == {frame_id}
    assert [(p.pose.position.x, p.pose.position.y, p.pose.position.z) for p in path.poses] == poses.positions
    assert {(p.pose.orientation.w, p.pose.orientation.z) for p in path.poses} == {(0.6, 0.8)}
    assert wire.decode_path(data) == poses
