"""The twin's per-step messages in their serialized (CDR) form, as DDS carries them and rosbag2
stores them.

Why: rclpy converts a Python message object to C field by field, with checks in every setter. On
these machines building and publishing an Odometry object costs about 55 us more than publishing
its serialized bytes, and taking one as an object about 25 us more than taking the bytes: at five
messages a step, a large share of a lockstep step. So the nodes publish bytes encoded here
(`Publisher.publish` accepts a serialized message), take raw messages (`raw=True`) and decode them
here, and headless writes the same bytes to its bag.

Format: the 4-byte encapsulation header (plain CDR, little endian, as rmw_fastrtps writes it), then
the fields in .msg order, each aligned to its size counted from the end of the header; a string is
a uint32 length (its NUL included), its bytes and a NUL; fixed arrays have no length. The tests check
every encoder and decoder against rclpy's own serialization.
"""

from __future__ import annotations

import functools
import struct
from collections.abc import Sequence
from typing import Any, NamedTuple

CDR_LE = b"\x00\x01\x00\x00"  # encapsulation: plain CDR, little endian
CDR_BE = b"\x00\x00\x00\x00"
Stamp = tuple[int, int]  # builtin_interfaces/Time: (sec, nanosec)


class WireError(ValueError):
    """A serialized message that is not the expected type or is cut short."""


class _Layout:
    """Builds a struct format for a message with CDR alignment (constant strings are fields)."""

    def __init__(self, byte_order: str = "<") -> None:
        self.format = [byte_order]
        self.offset = 0  # from the end of the encapsulation header

    def add(self, code: str, size: int, count: int = 1) -> None:
        padding = -self.offset % size
        if padding:
            self.format.append(f"{padding}x")
        self.format.append(f"{count}{code}")
        self.offset += padding + size * count

    def string(self, text: str) -> bytes:
        """A string field of constant text: returns the bytes to pack after its length."""
        data = text.encode() + b"\0"
        self.add("I", 4)
        self.format.append(f"{len(data)}s")
        self.offset += len(data)
        return data

    def header(self, frame_id: str) -> bytes:
        """std_msgs/Header: stamp (int32 sec, uint32 nanosec) and frame_id."""
        self.add("i", 4)
        self.add("I", 4)
        return self.string(frame_id)

    def skip(self, size: int, count: int) -> None:
        """Zero-filled fields (e.g. an unknown covariance)."""
        padding = -self.offset % size
        self.format.append(f"{padding + size * count}x")
        self.offset += padding + size * count

    def compile(self) -> struct.Struct:
        return struct.Struct("".join(self.format))


# --- encoders -------------------------------------------------------------------------------------


@functools.lru_cache(maxsize=32)
def _odometry_layout(frame_id: str, child_frame_id: str) -> tuple[struct.Struct, bytes, bytes]:
    layout = _Layout()
    frame = layout.header(frame_id)
    child = layout.string(child_frame_id)
    layout.add("d", 8, 7)  # pose: position x y z, orientation x y z w
    layout.skip(8, 36)  # pose covariance: zeros (not estimated)
    layout.add("d", 8, 6)  # twist: linear x y z, angular x y z
    layout.skip(8, 36)  # twist covariance
    return layout.compile(), frame, child


def encode_odometry(
    stamp: Stamp,
    frame_id: str,
    child_frame_id: str,
    position: Sequence[float],
    orientation_xyzw: Sequence[float],
    twist: Sequence[float],
) -> bytes:
    """nav_msgs/Odometry: pose (position [m], orientation) in frame_id, twist [m/s, rad/s] in
    child_frame_id; covariances zero."""
    packer, frame, child = _odometry_layout(frame_id, child_frame_id)
    return CDR_LE + packer.pack(
        stamp[0], stamp[1], len(frame), frame, len(child), child, *position, *orientation_xyzw, *twist
    )


@functools.lru_cache(maxsize=32)
def _drive_command_layout(frame_id: str) -> tuple[struct.Struct, bytes]:
    layout = _Layout()
    frame = layout.header(frame_id)
    layout.add("d", 8, 4)
    return layout.compile(), frame


def encode_drive_command(stamp: Stamp, frame_id: str, u: Sequence[float]) -> bytes:
    """maarco_msgs/DriveCommand: u = [thrust_left, thrust_right, ballast_left, ballast_right] [N]."""
    packer, frame = _drive_command_layout(frame_id)
    return CDR_LE + packer.pack(stamp[0], stamp[1], len(frame), frame, *u)


@functools.lru_cache(maxsize=32)
def _drive_state_layout(frame_id: str) -> tuple[struct.Struct, bytes]:
    layout = _Layout()
    frame = layout.header(frame_id)
    layout.add("d", 8, 4)
    layout.add("?", 1, 5)  # four saturation flags, command_timed_out
    layout.add("I", 4)  # rejected_commands
    return layout.compile(), frame


def encode_drive_state(
    stamp: Stamp,
    frame_id: str,
    applied: Sequence[float],
    saturated: Sequence[bool],
    command_timed_out: bool,
    rejected_commands: int,
) -> bytes:
    """maarco_msgs/DriveState: applied [N] and saturation flags in [T_L, T_R, b_L, b_R] order."""
    packer, frame = _drive_state_layout(frame_id)
    return CDR_LE + packer.pack(
        stamp[0], stamp[1], len(frame), frame, *applied, *saturated, command_timed_out, rejected_commands
    )


_CLOCK = struct.Struct("<iI")


def encode_clock(stamp: Stamp) -> bytes:
    """rosgraph_msgs/Clock."""
    return CDR_LE + _CLOCK.pack(*stamp)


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


@functools.lru_cache(maxsize=32)
def _tracking_layout(frame_id: str) -> tuple[struct.Struct, bytes]:
    layout = _Layout()
    frame = layout.header(frame_id)
    layout.add("d", 8, 6 * 3 + 2 + 6 * 4 + 4)
    layout.add("?", 1, 4 + 2)
    layout.add("d", 8)
    return layout.compile(), frame


def encode_tracking_status(stamp: Stamp, frame_id: str, fields: TrackingFields) -> bytes:
    """maarco_msgs/TrackingStatus."""
    packer, frame = _tracking_layout(frame_id)
    f = fields
    return CDR_LE + packer.pack(
        stamp[0], stamp[1], len(frame), frame,
        *f.desired_pose, *f.desired_velocity, *f.pose_error, f.position_error_norm, f.heading_error,
        *f.composite_error, *f.commanded_wrench, *f.realised_wrench, *f.unrealised_wrench, *f.drive_command,
        *f.saturated, f.allocation_singular, f.has_reference, f.reference_time,
    )  # fmt: skip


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


def decode_drive_command(data: bytes) -> DriveCommand:
    """maarco_msgs/DriveCommand; WireError if malformed."""
    reader = _Reader(data, "maarco_msgs/msg/DriveCommand")
    stamp, frame_id = reader.header()
    return DriveCommand(stamp, frame_id, reader.read("d", 8, 4))
