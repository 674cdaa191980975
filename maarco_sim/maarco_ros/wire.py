"""The twin's per-step messages in their serialized (CDR) form, as DDS carries them and rosbag2
stores them (no ROS import).

Why: rclpy converts a Python message object to C field by field, with checks in every setter; on
these machines building and publishing an Odometry object costs about 55 us more than publishing
its serialized bytes (docs/runtime.md). So the nodes publish bytes encoded here
(`Publisher.publish` accepts a serialized message), take raw messages (`raw=True`) and decode them
here, and headless writes the same bytes to its bag.

Format: the 4-byte encapsulation header (plain CDR, little endian, as rmw_fastrtps writes it), then
the fields in .msg order, each aligned to its size counted from the end of the header; a string is
a uint32 length (its NUL included), its bytes and a NUL; fixed arrays have no length. Each message's
fields are declared once, flattened, in `LAYOUTS`, and its struct is compiled from that list;
`test_wire.py` checks every list against the .msg definitions (maarco_msgs' own files and Jazzy's
standard types), and every encoder and decoder against rclpy's own serialization.
"""

from __future__ import annotations

import dataclasses
import functools
import struct
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np

from maarco_ros.ros_time import Stamp

CDR_LE = b"\x00\x01\x00\x00"  # encapsulation: plain CDR, little endian
CDR_BE = b"\x00\x00\x00\x00"


DriveFaultFields = tuple[Sequence[float], Sequence[bool], Sequence[bool], Sequence[float]]
# DriveState's ground fields: rate_commanded, ground_contact, ground_load, sinkage, slip, ground_torque
# (each [left, right]), belly_load, medium
GroundFields = tuple[
    Sequence[bool], Sequence[bool], Sequence[float], Sequence[float], Sequence[float], Sequence[float], float, int
]


class WireError(ValueError):
    """A serialized message that is not the expected type or is cut short."""


class Field(NamedTuple):
    """One primitive field of a flattened message: its dotted path, ROS type and array length."""

    path: str  # e.g. "pose.pose.position.x"
    type: str  # int32 | uint32 | float64 | bool | string
    length: int = 1  # a fixed-size array's length; 1 for a scalar


_STRUCT_CODES = {
    "int32": ("i", 4),
    "uint32": ("I", 4),
    "float64": ("d", 8),
    "float32": ("f", 4),
    "bool": ("?", 1),
    "int8": ("b", 1),
    "uint8": ("B", 1),
    "uint16": ("H", 2),
}


def _xyz(prefix: str, axes: str = "xyz") -> tuple[Field, ...]:
    return tuple(Field(f"{prefix}.{axis}", "float64") for axis in axes)


HEADER = (
    Field("header.stamp.sec", "int32"),
    Field("header.stamp.nanosec", "uint32"),
    Field("header.frame_id", "string"),
)
ODOMETRY = (
    *HEADER,
    Field("child_frame_id", "string"),
    *_xyz("pose.pose.position"),
    *_xyz("pose.pose.orientation", "xyzw"),
    Field("pose.covariance", "float64", 36),
    *_xyz("twist.twist.linear"),
    *_xyz("twist.twist.angular"),
    Field("twist.covariance", "float64", 36),
)
_DRIVES = ("thrust_left", "thrust_right", "ballast_left", "ballast_right")
DRIVE_COMMAND = (*HEADER, *(Field(name, "float64") for name in _DRIVES))
_RATES = ("rate_left", "rate_right", "ballast_left", "ballast_right")
DRIVE_RATE_COMMAND = (*HEADER, *(Field(name, "float64") for name in _RATES))
DRIVE_STATE = (
    *DRIVE_COMMAND,
    *(Field(f"{name}_saturated", "bool") for name in _DRIVES),
    Field("command_timed_out", "bool"),
    Field("rejected_commands", "uint32"),
    Field("thrust_efficiency", "float64", 2),
    Field("drive_stopped", "bool", 2),
    Field("ballast_stuck", "bool", 2),
    Field("ballast_leak", "float64", 2),
    Field("ballast_fill", "float64", 2),
    Field("rotation_rate", "float64", 2),
    Field("rate_commanded", "bool", 2),
    Field("ground_contact", "bool", 2),
    Field("ground_load", "float64", 2),
    Field("sinkage", "float64", 2),
    Field("slip", "float64", 2),
    Field("ground_torque", "float64", 2),
    Field("belly_load", "float64"),
    Field("medium", "uint8"),
)
SLIDING_MASS_STATE = (
    *HEADER,
    Field("position", "float64"),
    Field("velocity", "float64"),
    Field("command", "float64"),
    Field("saturated", "bool"),
    Field("rejected_commands", "uint32"),
)
CLOCK = (Field("clock.sec", "int32"), Field("clock.nanosec", "uint32"))
TRACKING_STATUS = (
    *HEADER,
    Field("desired_pose", "float64", 6),
    Field("desired_velocity", "float64", 6),
    Field("pose_error", "float64", 6),
    Field("position_error_norm", "float64"),
    Field("heading_error", "float64"),
    Field("composite_error", "float64", 6),
    Field("commanded_wrench", "float64", 6),
    Field("realised_wrench", "float64", 6),
    Field("unrealised_wrench", "float64", 6),
    Field("drive_command", "float64", 4),
    Field("saturated", "bool", 4),
    Field("allocation_singular", "bool"),
    Field("has_reference", "bool"),
    Field("reference_time", "float64"),
    Field("mode", "uint8"),
    Field("sliding_mass_command", "float64"),
    Field("sliding_mass_saturated", "bool"),
    Field("land_mode", "uint8"),
    Field("medium", "uint8"),
    Field("rate_command", "float64", 2),
    Field("slip_estimate", "float64"),
    Field("difference_response", "float64", 2),
)
TRANSFORM_STAMPED = (
    *HEADER,
    Field("child_frame_id", "string"),
    *_xyz("transform.translation"),
    *_xyz("transform.rotation", "xyzw"),
)
IMU = (
    *HEADER,
    *_xyz("orientation", "xyzw"),
    Field("orientation_covariance", "float64", 9),
    *_xyz("angular_velocity"),
    Field("angular_velocity_covariance", "float64", 9),
    *_xyz("linear_acceleration"),
    Field("linear_acceleration_covariance", "float64", 9),
)
FLUID_PRESSURE = (*HEADER, Field("fluid_pressure", "float64"), Field("variance", "float64"))
POSE_WITH_COVARIANCE_STAMPED = (
    *HEADER,
    *_xyz("pose.pose.position"),
    *_xyz("pose.pose.orientation", "xyzw"),
    Field("pose.covariance", "float64", 36),
)
TWIST_WITH_COVARIANCE_STAMPED = (
    *HEADER,
    *_xyz("twist.twist.linear"),
    *_xyz("twist.twist.angular"),
    Field("twist.covariance", "float64", 36),
)
NAV_SAT_FIX = (
    *HEADER,
    Field("status.status", "int8"),
    Field("status.service", "uint16"),
    Field("latitude", "float64"),
    Field("longitude", "float64"),
    Field("altitude", "float64"),
    Field("position_covariance", "float64", 9),
    Field("position_covariance_type", "uint8"),
)
VECTOR3_STAMPED = (*HEADER, *_xyz("vector"))
RANGE = (
    *HEADER,
    Field("radiation_type", "uint8"),
    Field("field_of_view", "float32"),
    Field("min_range", "float32"),
    Field("max_range", "float32"),
    Field("range", "float32"),
    Field("variance", "float32"),
)
SLIDING_MASS_COMMAND = (*HEADER, Field("position", "float64"))
LAYOUTS: dict[str, tuple[Field, ...]] = {
    "geometry_msgs/msg/Vector3Stamped": VECTOR3_STAMPED,
    "sensor_msgs/msg/Imu": IMU,
    "sensor_msgs/msg/FluidPressure": FLUID_PRESSURE,
    "geometry_msgs/msg/PoseWithCovarianceStamped": POSE_WITH_COVARIANCE_STAMPED,
    "geometry_msgs/msg/TwistWithCovarianceStamped": TWIST_WITH_COVARIANCE_STAMPED,
    "sensor_msgs/msg/NavSatFix": NAV_SAT_FIX,
    "sensor_msgs/msg/Range": RANGE,
    "nav_msgs/msg/Odometry": ODOMETRY,
    "geometry_msgs/msg/TransformStamped": TRANSFORM_STAMPED,
    "maarco_msgs/msg/DriveCommand": DRIVE_COMMAND,
    "maarco_msgs/msg/DriveState": DRIVE_STATE,
    "maarco_msgs/msg/DriveRateCommand": DRIVE_RATE_COMMAND,
    "maarco_msgs/msg/SlidingMassState": SLIDING_MASS_STATE,
    "maarco_msgs/msg/SlidingMassCommand": SLIDING_MASS_COMMAND,
    "rosgraph_msgs/msg/Clock": CLOCK,
    "maarco_msgs/msg/TrackingStatus": TRACKING_STATUS,
}
"""The flattened fields of every message the codec writes, in .msg order."""


def compile_layout(
    fields: Sequence[Field], strings: dict[str, str], zeros: frozenset[str] = frozenset()
) -> struct.Struct:
    """The little-endian struct of a message whose string fields hold the constant texts of
    `strings` (each packed as its length and its bytes, both passed to `pack`) and whose fields in
    `zeros` are zero-filled padding (not passed to `pack`)."""
    codes = ["<"]
    offset = 0  # from the end of the encapsulation header

    def align(size: int) -> None:
        nonlocal offset
        if padding := -offset % size:
            codes.append(f"{padding}x")
            offset += padding

    for field in fields:
        if field.type == "string":
            align(4)
            data_length = len(strings[field.path].encode()) + 1
            codes.append(f"I{data_length}s")
            offset += 4 + data_length
            continue
        code, size = _STRUCT_CODES[field.type]
        align(size)
        codes.append(f"{size * field.length}x" if field.path in zeros else f"{field.length}{code}")
        offset += size * field.length
    return struct.Struct("".join(codes))


def _text(text: str) -> bytes:
    return text.encode() + b"\0"


# --- encoders -------------------------------------------------------------------------------------

_NO_COVARIANCE = frozenset({"pose.covariance", "twist.covariance"})


@functools.lru_cache(maxsize=32)
def _odometry_layout(frame_id: str, child_frame_id: str) -> tuple[struct.Struct, bytes, bytes]:
    strings = {"header.frame_id": frame_id, "child_frame_id": child_frame_id}
    return compile_layout(ODOMETRY, strings, _NO_COVARIANCE), _text(frame_id), _text(child_frame_id)


def encode_odometry(
    stamp: Stamp,
    frame_id: str,
    child_frame_id: str,
    position: Sequence[float],
    orientation_xyzw: Sequence[float],
    twist: Sequence[float],
) -> bytes:
    """nav_msgs/Odometry: pose (position [m], orientation) in frame_id, twist [m/s, rad/s] in
    child_frame_id; covariances zero (not estimated)."""
    packer, frame, child = _odometry_layout(frame_id, child_frame_id)
    return CDR_LE + packer.pack(
        stamp[0], stamp[1], len(frame), frame, len(child), child, *position, *orientation_xyzw, *twist
    )


@functools.lru_cache(maxsize=32)
def _header_layout(msgtype: str, frame_id: str) -> tuple[struct.Struct, bytes]:
    """(keyed on the type's name: hashing its field list on every call would cost microseconds)"""
    return compile_layout(LAYOUTS[msgtype], {"header.frame_id": frame_id}), _text(frame_id)


def encode_drive_command(stamp: Stamp, frame_id: str, u: Sequence[float]) -> bytes:
    """maarco_msgs/DriveCommand: u = [thrust_left, thrust_right, ballast_left, ballast_right] [N]."""
    packer, frame = _header_layout("maarco_msgs/msg/DriveCommand", frame_id)
    return CDR_LE + packer.pack(stamp[0], stamp[1], len(frame), frame, *u)


def encode_drive_state(
    stamp: Stamp,
    frame_id: str,
    applied: Sequence[float],
    saturated: Sequence[bool],
    command_timed_out: bool,
    rejected_commands: int,
    faults: DriveFaultFields = ((1.0, 1.0), (False, False), (False, False), (0.0, 0.0)),
    fills: Sequence[float] = (0.5, 0.5),
    rotation_rates: Sequence[float] = (0.0, 0.0),
    ground: GroundFields = ((False, False), (False, False), (0.0, 0.0), (0.0, 0.0), (0.0, 0.0), (0.0, 0.0), 0.0, 0),
) -> bytes:
    """maarco_msgs/DriveState: applied [N] and saturation flags in [T_L, T_R, b_L, b_R] order, and
    the injected faults [left, right]: thrust efficiency, stopped, ballast stuck, leak [m^3/s], and
    the drums' fills [-] and the screws' rotation rates [rev/s]; on the ground (`ground`), per drive
    rate-commanded, in contact, load [N], sinkage [m], slip [-], torque [N m], then the belly's
    load [N] and the medium."""
    packer, frame = _header_layout("maarco_msgs/msg/DriveState", frame_id)
    efficiency, stopped, stuck, leak = faults
    return CDR_LE + packer.pack(
        stamp[0],
        stamp[1],
        len(frame),
        frame,
        *applied,
        *saturated,
        command_timed_out,
        rejected_commands,
        *efficiency,
        *stopped,
        *stuck,
        *leak,
        *fills,
        *rotation_rates,
        *ground[0],
        *ground[1],
        *ground[2],
        *ground[3],
        *ground[4],
        *ground[5],
        ground[6],
        ground[7],
    )


def encode_stamped(msgtype: str, stamp: Stamp, frame_id: str, values: Sequence[Any]) -> bytes:
    """Any message of LAYOUTS that starts with a Header and has no other string: `values` are its
    other fields in .msg order, fixed arrays flattened (e.g. a sensor_msgs/Imu's 37 numbers)."""
    packer, frame = _header_layout(msgtype, frame_id)
    return CDR_LE + packer.pack(stamp[0], stamp[1], len(frame), frame, *values)


_CLOCK = compile_layout(CLOCK, {})


def encode_clock(stamp: Stamp) -> bytes:
    """rosgraph_msgs/Clock."""
    return CDR_LE + _CLOCK.pack(*stamp)


class Transform(NamedTuple):
    """One geometry_msgs/TransformStamped: child's pose in frame_id at stamp."""

    stamp: Stamp
    frame_id: str
    child_frame_id: str
    translation: Sequence[float]  # [m]
    rotation_xyzw: Sequence[float]


def _tf_fields(count: int) -> tuple[Field, ...]:
    """tf2_msgs/TFMessage with `count` transforms: the sequence length, then each element."""
    fields = [Field("transforms.length", "uint32")]
    for k in range(count):
        fields += [field._replace(path=f"transforms[{k}].{field.path}") for field in TRANSFORM_STAMPED]
    return tuple(fields)


@functools.lru_cache(maxsize=32)
def _tf_layout(frame_ids: tuple[tuple[str, str], ...]) -> tuple[struct.Struct, tuple[bytes, ...]]:
    strings: dict[str, str] = {}
    texts = []
    for k, (frame_id, child_frame_id) in enumerate(frame_ids):
        strings[f"transforms[{k}].header.frame_id"] = frame_id
        strings[f"transforms[{k}].child_frame_id"] = child_frame_id
        texts += [_text(frame_id), _text(child_frame_id)]
    return compile_layout(_tf_fields(len(frame_ids)), strings), tuple(texts)


def encode_tf_message(transforms: Sequence[Transform]) -> bytes:
    """tf2_msgs/msg/TFMessage (what /tf and /tf_static carry)."""
    packer, texts = _tf_layout(tuple((t.frame_id, t.child_frame_id) for t in transforms))
    values: list[Any] = [len(transforms)]
    for k, t in enumerate(transforms):
        frame, child = texts[2 * k], texts[2 * k + 1]
        values += [t.stamp[0], t.stamp[1], len(frame), frame, len(child), child, *t.translation, *t.rotation_xyzw]
    return CDR_LE + packer.pack(*values)


# visualization_msgs/Marker, flattened up to its first sequence; the rest follows in _marker_fields
MARKER_HEAD = (
    *HEADER,
    Field("ns", "string"),
    Field("id", "int32"),
    Field("type", "int32"),
    Field("action", "int32"),
    *_xyz("pose.position"),
    *_xyz("pose.orientation", "xyzw"),
    *_xyz("scale"),
    *(Field(f"color.{c}", "float32") for c in "rgba"),
    Field("lifetime.sec", "int32"),
    Field("lifetime.nanosec", "uint32"),
    Field("frame_locked", "bool"),
)


@dataclasses.dataclass
class MarkerFields:
    """The fields of one visualization_msgs/Marker that the twin sets; the others (lifetime,
    colors, texture, uv_coordinates, mesh) are zero or empty."""

    frame_id: str
    ns: str
    id: int
    type: int
    rgba: tuple[float, float, float, float]
    action: int = 0  # ADD
    position: list[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])  # [m]
    orientation_xyzw: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
    scale: list[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])  # [m]
    frame_locked: bool = True
    points: list[list[float]] = dataclasses.field(default_factory=list)  # [m]
    text: str = ""


def _marker_fields(k: int, points: int) -> list[Field]:
    """markers[k] of a MarkerArray with `points` points: sequences as their uint32 length, then
    their elements (as _tf_fields does)."""
    prefix = f"markers[{k}]."
    fields = [*MARKER_HEAD, Field("points.length", "uint32")]
    fields += [Field(f"points[{i}].{axis}", "float64") for i in range(points) for axis in "xyz"]
    fields += [
        Field("colors.length", "uint32"),
        Field("texture_resource", "string"),
        *(f._replace(path=f"texture.{f.path}") for f in HEADER),
        Field("texture.format", "string"),
        Field("texture.data.length", "uint32"),
        Field("uv_coordinates.length", "uint32"),
        Field("text", "string"),
        Field("mesh_resource", "string"),
        Field("mesh_file.filename", "string"),
        Field("mesh_file.data.length", "uint32"),
        Field("mesh_use_embedded_materials", "bool"),
    ]
    return [f._replace(path=prefix + f.path) for f in fields]


_EMPTY_STRINGS = (
    "texture_resource",
    "texture.header.frame_id",
    "texture.format",
    "mesh_resource",
    "mesh_file.filename",
)
_EMPTY = _text("")


@functools.lru_cache(maxsize=64)
def _marker_array_layout(shapes: tuple[tuple[int, int, int, int], ...]) -> struct.Struct:
    """The struct of a MarkerArray whose markers have these (frame_id, ns, text byte lengths without
    their NULs, points)."""
    fields = [Field("markers.length", "uint32")]
    strings: dict[str, str] = {}
    for k, (frame_length, ns_length, text_length, points) in enumerate(shapes):
        fields += _marker_fields(k, points)
        prefix = f"markers[{k}]."
        strings |= {prefix + "header.frame_id": "x" * frame_length, prefix + "ns": "x" * ns_length}
        strings |= {prefix + "text": "x" * text_length, **{prefix + path: "" for path in _EMPTY_STRINGS}}
    return compile_layout(fields, strings)


def encode_marker_array(stamp: Stamp, markers: Sequence[MarkerFields]) -> bytes:
    """visualization_msgs/MarkerArray of the markers, all stamped `stamp`."""
    texts = [(_text(m.frame_id), _text(m.ns), _text(m.text)) for m in markers]
    layout = _marker_array_layout(
        tuple((len(f) - 1, len(n) - 1, len(t) - 1, len(m.points)) for (f, n, t), m in zip(texts, markers, strict=True))
    )
    values: list[Any] = [len(markers)]
    empty = (len(_EMPTY), _EMPTY)
    for (frame, ns, text), m in zip(texts, markers, strict=True):
        values += [stamp[0], stamp[1], len(frame), frame, len(ns), ns, m.id, m.type, m.action]
        values += [*m.position, *m.orientation_xyzw, *m.scale, *m.rgba, 0, 0, m.frame_locked, len(m.points)]
        for point in m.points:
            values += point
        values += [0, *empty, 0, 0, *empty, *empty, 0, 0, len(text), text, *empty, *empty, 0, False]
    return CDR_LE + layout.pack(*values)


class TrackingFields(NamedTuple):
    """The fields of maarco_msgs/TrackingStatus after its header, in .msg order."""

    desired_pose: Sequence[float]  # eta_d [m, rad], odom
    desired_velocity: Sequence[float]  # eta_d_dot [m/s, rad/s]
    pose_error: Sequence[float]  # eta - eta_d
    position_error_norm: float  # [m]
    heading_error: float  # [rad]
    composite_error: Sequence[float]  # s
    commanded_wrench: Sequence[float]  # tau [N, N m], base_link
    realised_wrench: Sequence[float]
    unrealised_wrench: Sequence[float]
    drive_command: Sequence[float]  # [T_L, T_R, b_L, b_R] [N]
    saturated: Sequence[bool]
    allocation_singular: bool
    has_reference: bool
    reference_time: float  # [s] since the reference's start
    mode: int  # TrackingStatus.MODE_*
    sliding_mass_command: float = 0.0  # [m]
    sliding_mass_saturated: bool = False
    land_mode: int = 0  # TrackingStatus.LAND_MODE_*
    medium: int = 0  # DriveState.MEDIUM_*
    rate_command: Sequence[float] = (0.0, 0.0)  # [rev/s]
    slip_estimate: float = 0.0  # [-]
    difference_response: Sequence[float] = (0.0, 0.0)  # g_v [m/rev], g_r [rad/rev]


def encode_tracking_status(stamp: Stamp, frame_id: str, fields: TrackingFields) -> bytes:
    """maarco_msgs/TrackingStatus."""
    packer, frame = _header_layout("maarco_msgs/msg/TrackingStatus", frame_id)
    f = fields
    return CDR_LE + packer.pack(
        stamp[0],
        stamp[1],
        len(frame),
        frame,
        *f.desired_pose,
        *f.desired_velocity,
        *f.pose_error,
        f.position_error_norm,
        f.heading_error,
        *f.composite_error,
        *f.commanded_wrench,
        *f.realised_wrench,
        *f.unrealised_wrench,
        *f.drive_command,
        *f.saturated,
        f.allocation_singular,
        f.has_reference,
        f.reference_time,
        f.mode,
        f.sliding_mass_command,
        f.sliding_mass_saturated,
        f.land_mode,
        f.medium,
        *f.rate_command,
        f.slip_estimate,
        *f.difference_response,
    )


# --- decoders -------------------------------------------------------------------------------------


class Odometry(NamedTuple):
    stamp: Stamp
    frame_id: str
    child_frame_id: str
    position: tuple[float, float, float]  # [m] in frame_id
    orientation_xyzw: tuple[float, float, float, float]
    twist: tuple[float, float, float, float, float, float]  # [m/s, rad/s] in child_frame_id


class DriveCommand(NamedTuple):
    stamp: Stamp
    frame_id: str
    u: tuple[float, float, float, float]  # [T_L, T_R, b_L, b_R] [N]


class DriveRateCommand(NamedTuple):
    stamp: Stamp
    frame_id: str
    command: tuple[float, float, float, float]  # [n_L, n_R] [rev/s], [b_L, b_R] [N]


class _Reader:
    """Reads CDR fields in order, with alignment, from a serialized message."""

    def __init__(self, data: bytes, type_name: str) -> None:
        self.type_name = type_name
        if len(data) < 4 or data[:4] not in (CDR_LE, CDR_BE):
            raise WireError(f"not a plain-CDR {type_name} (encapsulation {bytes(data[:4])!r})")
        self.data = memoryview(data)[4:]
        self.order = "<" if data[:4] == CDR_LE else ">"
        self.offset = 0

    def read(self, code: str, size: int, count: int = 1) -> tuple[Any, ...]:
        self.offset += -self.offset % size
        try:
            values = struct.unpack_from(f"{self.order}{count}{code}", self.data, self.offset)
        except struct.error:
            raise WireError(f"{self.type_name} cut short at byte {self.offset + 4}") from None
        self.offset += size * count
        return values

    def skip(self, size: int, count: int) -> None:
        self.offset += -self.offset % size + size * count
        if self.offset > len(self.data):
            raise WireError(f"{self.type_name} cut short at byte {self.offset + 4}")

    def string(self) -> str:
        (length,) = self.read("I", 4)
        end = self.offset + length
        if length == 0 or end > len(self.data):
            raise WireError(f"{self.type_name}: bad string length {length} at byte {self.offset} (cut short?)")
        text = bytes(self.data[self.offset : end - 1]).decode(errors="replace")
        self.offset = end
        return text

    def header(self) -> tuple[Stamp, str]:
        sec, nanosec = self.read("i", 4)[0], self.read("I", 4)[0]
        return (sec, nanosec), self.string()


def decode_odometry(data: bytes) -> Odometry:
    """nav_msgs/Odometry without its covariances; WireError if malformed."""
    reader = _Reader(data, "nav_msgs/msg/Odometry")
    stamp, frame_id = reader.header()
    child_frame_id = reader.string()
    pose = reader.read("d", 8, 7)
    reader.skip(8, 36)
    twist = reader.read("d", 8, 6)
    reader.skip(8, 36)  # a message cut short in its last field is still rejected
    return Odometry(stamp, frame_id, child_frame_id, pose[:3], pose[3:], twist)


class PathPoses(NamedTuple):
    """A nav_msgs/Path: its frame, and per pose its stamp, position [m] and orientation."""

    frame_id: str
    stamps_ns: list[int]
    positions: list[tuple[float, float, float]]
    quaternions_wxyz: list[tuple[float, float, float, float]]


_POSE = struct.Struct("<7d")
_TIME = struct.Struct("<iI")
_LENGTH = struct.Struct("<I")
_MIN_POSE_BYTES = 8 + 4 + 1 + 56  # stamp, frame_id length, its NUL, 7 doubles


def encode_path(poses: PathPoses) -> bytes:
    """nav_msgs/Path stamped with its first pose (every pose in the Path's frame)."""
    frame = poses.frame_id.encode()
    stamp = poses.stamps_ns[0] if poses.stamps_ns else 0
    header = _header_bytes(stamp, frame)
    chunks = [CDR_LE, header, bytes(-len(header) % 4), _LENGTH.pack(len(poses.stamps_ns))]
    offset = sum(len(c) for c in chunks) - len(CDR_LE)
    for stamp_ns, position, (qw, qx, qy, qz) in zip(
        poses.stamps_ns, poses.positions, poses.quaternions_wxyz, strict=True
    ):
        chunks.append(bytes(-offset % 4))
        offset += -offset % 4
        header = _header_bytes(stamp_ns, frame)
        chunks.append(header)
        offset += len(header)
        chunks.append(bytes(-offset % 8))
        offset += -offset % 8
        chunks.append(_POSE.pack(*position, qx, qy, qz, qw))
        offset += 56
    return b"".join(chunks)


def _header_bytes(stamp_ns: int, frame: bytes) -> bytes:
    """A std_msgs/Header at a 4-aligned offset: stamp, frame_id length (NUL included), frame_id, NUL."""
    sec, nanosec = divmod(stamp_ns, 1_000_000_000)
    return _TIME.pack(sec, nanosec) + _LENGTH.pack(len(frame) + 1) + frame + b"\x00"


def decode_path(data: bytes) -> PathPoses:
    """nav_msgs/Path (little-endian CDR); WireError if malformed. About a microsecond a pose: the
    controller decodes long Paths off its control loop with this (rclpy's conversion takes ~30)."""
    reader = _Reader(data, "nav_msgs/msg/Path")
    if reader.order != "<":
        raise WireError("nav_msgs/msg/Path: big-endian CDR is not supported")
    _, frame_id = reader.header()
    (count,) = reader.read("I", 4)
    view, offset = reader.data, reader.offset
    if count * _MIN_POSE_BYTES > len(view) - offset:
        raise WireError(f"nav_msgs/msg/Path: {count} poses cannot fit in {len(data)} bytes (cut short?)")
    stamps, positions, quaternions = [], [], []
    try:
        for _ in range(count):
            offset += -offset % 4
            sec, nanosec = _TIME.unpack_from(view, offset)
            (length,) = _LENGTH.unpack_from(view, offset + 8)
            offset += 12 + length
            offset += -offset % 8
            px, py, pz, qx, qy, qz, qw = _POSE.unpack_from(view, offset)
            offset += 56
            stamps.append(sec * 1_000_000_000 + nanosec)
            positions.append((px, py, pz))
            quaternions.append((qw, qx, qy, qz))
    except struct.error:
        raise WireError(f"nav_msgs/msg/Path cut short at byte {offset + 4}") from None
    return PathPoses(frame_id, stamps, positions, quaternions)


class _Block(NamedTuple):
    """A run of a layout's numeric fields between its strings, unpacked with one struct: per start
    offset modulo 8 (CDR aligns each field to its size, counted from the encapsulation's end)."""

    fields: tuple[Field, ...]
    structs: dict[int, tuple[struct.Struct, tuple[tuple[str, int, int], ...]]]  # by start % 8


def _blocks(msgtype: str) -> tuple[_Block | str, ...]:
    """The layout of msgtype as its blocks and string paths, in order (cached)."""
    plan = _PLANS.get(msgtype)
    if plan is None:
        segments: list[_Block | str] = []
        run: list[Field] = []
        for field in LAYOUTS[msgtype]:
            if field.type == "string":
                if run:
                    segments.append(_Block(tuple(run), {}))
                    run = []
                segments.append(field.path)
            else:
                run.append(field)
        if run:
            segments.append(_Block(tuple(run), {}))
        plan = _PLANS[msgtype] = tuple(segments)
    return plan


def _block_struct(block: _Block, start: int) -> tuple[struct.Struct, tuple[tuple[str, int, int], ...]]:
    """The little-endian struct of a block that starts at offset `start`, with its paddings, and
    each field's (path, first value, count)."""
    compiled = block.structs.get(start % 8)
    if compiled is None:
        offset, codes, slices, index = start % 8, ["<"], [], 0
        for field in block.fields:
            code, size = _STRUCT_CODES[field.type]
            pad = -offset % size
            codes.append(f"{pad}x{field.length}{code}" if pad else f"{field.length}{code}")
            offset += pad + size * field.length
            slices.append((field.path, index, field.length))
            index += field.length
        compiled = block.structs[start % 8] = (struct.Struct("".join(codes)), tuple(slices))
    return compiled


_PLANS: dict[str, tuple[_Block | str, ...]] = {}


def _decode_little_endian(msgtype: str, data: bytes) -> dict[str, Any] | None:
    """decode_fields' fast path: a whole little-endian message, a struct per block; None if the
    message is not that (the field-by-field path then says what is wrong, or reads an older one)."""
    if data[:4] != CDR_LE:
        return None
    view = memoryview(data)[4:]
    offset = 0
    values: dict[str, Any] = {}
    try:
        for segment in _blocks(msgtype):
            if isinstance(segment, str):
                offset += -offset % 4
                (length,) = _LENGTH.unpack_from(view, offset)
                end = offset + 4 + length
                if length == 0 or end > len(view):
                    return None
                values[segment] = bytes(view[offset + 4 : end - 1]).decode(errors="replace")
                offset = end
                continue
            packer, slices = _block_struct(segment, offset)
            unpacked = packer.unpack_from(view, offset)
            offset += packer.size
            for path, first, count in slices:
                values[path] = unpacked[first] if count == 1 else unpacked[first : first + count]
    except struct.error:
        return None
    return values


def decode_fields(msgtype: str, data: bytes, older: bool = False) -> dict[str, Any]:
    """Every field of a message of LAYOUTS by its dotted path (a fixed array as a tuple), read in
    .msg order; WireError if malformed. For reading bags fast (rosbags' generic deserialization
    costs several times as much per message). With `older`, a message that ends early (recorded
    before fields were added at the end of its type) gives the fields it has."""
    fast = _decode_little_endian(msgtype, data)
    return fast if fast is not None else _decode_field_by_field(msgtype, data, older)


def decode_columns(msgtype: str, messages: Sequence[bytes]) -> dict[str, np.ndarray] | None:
    """Every numeric field of many messages of LAYOUTS at once, a column each (a fixed array as
    one column per element, shape (count, length)); strings are left out. For a run's series: one
    numpy view of the joined bytes instead of a struct per message. None unless every message is
    little endian, of the first's length and with its string lengths (so the fields sit at the
    same offsets): decode_fields then reads them one by one (an older or a malformed message)."""
    if not messages:
        return None
    first = messages[0]
    size = len(first)
    if first[:4] != CDR_LE or any(len(m) != size for m in messages):
        return None
    names: list[str] = []
    formats: list[tuple[str, tuple[int, ...]] | str] = []
    offsets: list[int] = []
    string_offsets: list[int] = []
    offset = 0  # from the end of the encapsulation header
    for field in LAYOUTS[msgtype]:
        if field.type == "string":
            offset += -offset % 4
            if offset + 4 > size - 4:
                return None
            (length,) = _LENGTH.unpack_from(first, 4 + offset)
            string_offsets.append(4 + offset)
            offset += 4 + length
            continue
        code, item = _STRUCT_CODES[field.type]
        offset += -offset % item
        names.append(field.path)
        formats.append(f"<{code}" if field.length == 1 else (f"<{code}", (field.length,)))
        offsets.append(4 + offset)
        offset += item * field.length
    if offset > size - 4:
        return None
    dtype = np.dtype(
        {"names": ["_cdr", *names], "formats": ["<u4", *formats], "offsets": [0, *offsets], "itemsize": size}
    )
    joined = b"".join(messages)
    records = np.frombuffer(joined, dtype=dtype)
    if np.any(records["_cdr"] != records["_cdr"][0]):
        return None
    raw = np.frombuffer(joined, dtype=np.uint8).reshape(len(messages), size)
    for at in string_offsets:  # every string of the first's length: the fields at the same offsets
        if np.any(raw[:, at : at + 4] != raw[0, at : at + 4]):
            return None
    return {name: records[name] for name in names}


def _decode_field_by_field(msgtype: str, data: bytes, older: bool) -> dict[str, Any]:
    """decode_fields' general path: any byte order, an older message, and the errors."""
    reader = _Reader(data, msgtype)
    values: dict[str, Any] = {}
    for field in LAYOUTS[msgtype]:
        if field.type == "string":
            values[field.path] = reader.string()
            continue
        code, size = _STRUCT_CODES[field.type]
        if older and reader.offset + -reader.offset % size + size * field.length > len(reader.data):
            break  # the message ends before this field: an older type (at most its end padding is left)
        read = reader.read(code, size, field.length)
        values[field.path] = read[0] if field.length == 1 else read
    return values


def decode_drive_command(data: bytes) -> DriveCommand:
    """maarco_msgs/DriveCommand; WireError if malformed."""
    reader = _Reader(data, "maarco_msgs/msg/DriveCommand")
    stamp, frame_id = reader.header()
    return DriveCommand(stamp, frame_id, reader.read("d", 8, 4))


def encode_drive_rate_command(stamp: Stamp, frame_id: str, command: Sequence[float]) -> bytes:
    """maarco_msgs/DriveRateCommand: [rate_left, rate_right] [rev/s], [ballast_left, ballast_right] [N]."""
    packer, frame = _header_layout("maarco_msgs/msg/DriveRateCommand", frame_id)
    return CDR_LE + packer.pack(stamp[0], stamp[1], len(frame), frame, *command)


def decode_drive_rate_command(data: bytes) -> DriveRateCommand:
    """maarco_msgs/DriveRateCommand; WireError if malformed."""
    reader = _Reader(data, "maarco_msgs/msg/DriveRateCommand")
    stamp, frame_id = reader.header()
    return DriveRateCommand(stamp, frame_id, reader.read("d", 8, 4))
