"""Reading a run's bag back with rosbags: clear errors for a missing or unreadable bag, and the
recorded series as numpy arrays."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from rosbags.rosbag2 import Reader
from rosbags.rosbag2.errors import ReaderError

from maarco_bringup_scripts.typestore import typestore
from maarco_control.scoring import RunSeries
from maarco_sim.model.kinematics import euler_from_quaternion


class BagError(RuntimeError):
    """The bag is missing, truncated or not a rosbag2 bag."""


def open_bag(path: Path) -> Reader:
    """A rosbags Reader, opened; BagError when it cannot be."""
    if not path.exists():
        raise BagError(f"{path}: no such bag")
    if not path.is_dir():
        raise BagError(f"{path}: not a bag (a bag is a folder with a metadata.yaml and .mcap or .db3 files)")
    has_storage = any(path.glob("*.mcap")) or any(path.glob("*.db3"))
    if not (path / "metadata.yaml").exists():
        if has_storage:
            raise BagError(f"{path}: no metadata.yaml (the recording was interrupted); run: maarco bag repair {path}")
        raise BagError(f"{path}: not a bag (no metadata.yaml, no .mcap or .db3 file)")
    try:
        reader = Reader(path)
        reader.open()
    except (ReaderError, OSError, ValueError, KeyError) as error:
        raise BagError(f"{path}: not a readable rosbag2 bag ({error})") from None
    return reader


def select_topics(reader: Reader, wanted: list[str] | None) -> set[str] | None:
    """The bag's topics named by `wanted` (a name without its leading slash matches too); BagError
    listing the bag's topics for a name it does not have. None: all topics."""
    if wanted is None:
        return None
    present = {connection.topic for connection in reader.connections}
    missing = [name for name in wanted if name not in present and f"/{name}" not in present]
    if missing:
        raise BagError(f"the bag has no topic {', '.join(missing)}; its topics: {', '.join(sorted(present))}")
    return {name if name in present else f"/{name}" for name in wanted}


def storage_identifier(path: Path) -> str:
    """`mcap` or `sqlite3`, from the bag's metadata.yaml."""
    info = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    return str(info["storage_identifier"])


def messages(path: Path, topics: set[str] | None = None) -> Iterator[tuple[str, int, Any]]:
    """(topic, bag timestamp [ns], decoded message) in bag order."""
    store = typestore()
    reader = open_bag(path)
    try:
        connections = [c for c in reader.connections if topics is None or c.topic in topics]
        for connection, timestamp, raw in reader.messages(connections=connections):
            yield connection.topic, timestamp, store.deserialize_cdr(raw, connection.msgtype)
    except (ReaderError, OSError, ValueError) as error:
        raise BagError(f"{path}: truncated or corrupt ({error})") from None
    finally:
        reader.close()


def stamp_s(header: Any) -> float:
    return float(header.stamp.sec + header.stamp.nanosec * 1e-9)


def read_run(path: Path, namespace: str = "/maarco") -> RunSeries:
    """The series of a run's bag (BagError when missing, truncated or without odometry)."""
    rows: dict[str, list[tuple[float, list[float]]]] = {"odom": [], "drive_state": [], "drive_cmd": [], "tracking": []}
    counts: dict[str, int] = {}
    for topic, _, msg in messages(path):
        counts[topic] = counts.get(topic, 0) + 1
        name = topic.removeprefix(f"{namespace}/")
        if name in rows:
            rows[name].append((stamp_s(msg.header), _ROW[name](msg)))
    if not rows["odom"]:
        raise BagError(f"{path}: no {namespace}/odom messages")

    def series(name: str, width: int) -> tuple[np.ndarray, np.ndarray]:
        return np.array([t for t, _ in rows[name]]), np.array([r for _, r in rows[name]], dtype=float).reshape(
            -1, width
        )

    odom_t, odom = series("odom", 12)
    drive_t, drive = series("drive_state", 8)
    command_t, commands = series("drive_cmd", 4)
    tracking_t, tracking = series("tracking", 22)
    return RunSeries(odom_t, odom[:, :6], odom[:, 6:], drive_t, drive[:, :4], drive[:, 4:].astype(bool),
                     command_t, commands, tracking_t, tracking[:, :6], tracking[:, 6:12], tracking[:, 12:18],
                     tracking[:, 18:].astype(bool), counts)  # fmt: skip


def _odometry_row(msg: Any) -> list[float]:
    pose, twist = msg.pose.pose, msg.twist.twist
    q = [pose.orientation.w, pose.orientation.x, pose.orientation.y, pose.orientation.z]
    linear, angular = twist.linear, twist.angular
    return [pose.position.x, pose.position.y, pose.position.z, *euler_from_quaternion(q),
            linear.x, linear.y, linear.z, angular.x, angular.y, angular.z]  # fmt: skip


def _drive_state_row(msg: Any) -> list[float]:
    return [msg.thrust_left, msg.thrust_right, msg.ballast_left, msg.ballast_right,
            msg.thrust_left_saturated, msg.thrust_right_saturated, msg.ballast_left_saturated,
            msg.ballast_right_saturated]  # fmt: skip


_ROW: dict[str, Callable[[Any], list[float]]] = {
    "odom": _odometry_row,
    "drive_state": _drive_state_row,
    "drive_cmd": lambda msg: [msg.thrust_left, msg.thrust_right, msg.ballast_left, msg.ballast_right],
    "tracking": lambda msg: [*msg.desired_pose, *msg.desired_velocity, *msg.pose_error, *msg.saturated],
}
