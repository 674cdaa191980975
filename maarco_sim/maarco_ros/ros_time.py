"""builtin_interfaces/Time as (sec, nanosec) and as integer nanoseconds (no ROS import): sim time
is kept in integer nanoseconds so that repeated runs stamp identically."""

from __future__ import annotations

Stamp = tuple[int, int]  # builtin_interfaces/Time: (sec, nanosec)


def to_ros_time(time_ns: int) -> Stamp:
    """(sec, nanosec) of a time in integer nanoseconds."""
    return time_ns // 1_000_000_000, time_ns % 1_000_000_000


def from_ros_time(sec: int, nanosec: int) -> int:
    """Integer nanoseconds of a builtin_interfaces/Time."""
    return sec * 1_000_000_000 + nanosec


def seconds_to_ns(seconds: float) -> int:
    """Integer nanoseconds of a time in seconds, rounded."""
    return round(seconds * 1e9)
