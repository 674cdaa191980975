"""Reading a run's bag back with rosbags: clear errors for a missing or unreadable bag, and the
recorded series as numpy arrays."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from rosbags.rosbag2 import Reader
from rosbags.rosbag2.errors import ReaderError

from maarco_bringup_scripts.typestore import typestore
from maarco_sim.model.kinematics import euler_from_quaternion


class BagError(RuntimeError):
    """The bag is missing, truncated or not a rosbag2 bag."""


def open_bag(path: Path) -> Reader:
    """A rosbags Reader, opened; BagError when it cannot be."""
    if not path.exists():
        raise BagError(f"{path}: no such bag")
    if not (path / "metadata.yaml").exists() and any(path.glob("*.mcap")) | any(path.glob("*.db3")):
        raise BagError(f"{path}: no metadata.yaml (the recording was interrupted); run: maarco bag repair {path}")
    try:
        reader = Reader(path)
        reader.open()
    except (ReaderError, OSError, ValueError, KeyError) as error:
        raise BagError(f"{path}: not a readable rosbag2 bag ({error})") from None
    return reader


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


@dataclasses.dataclass
class RunSeries:
    """The recorded series of one run (sim time [s] from the header stamps)."""

    odom_t: np.ndarray
    eta: np.ndarray  # N x 6 [x, y, z, roll, pitch, yaw]
    nu: np.ndarray  # N x 6 body velocities
    drive_t: np.ndarray
    applied: np.ndarray  # N x 4 [T_L, T_R, b_L, b_R] applied by the simulator
    saturated: np.ndarray  # N x 4 bool
    counts: dict[str, int]


def read_run(path: Path, namespace: str = "/maarco") -> RunSeries:
    odom_t, eta, nu, drive_t, applied, saturated = [], [], [], [], [], []
    counts: dict[str, int] = {}
    for topic, _, msg in messages(path):
        counts[topic] = counts.get(topic, 0) + 1
        if topic == f"{namespace}/odom":
            pose, twist = msg.pose.pose, msg.twist.twist
            q = [pose.orientation.w, pose.orientation.x, pose.orientation.y, pose.orientation.z]
            odom_t.append(stamp_s(msg.header))
            eta.append([pose.position.x, pose.position.y, pose.position.z, *euler_from_quaternion(q)])
            nu.append(
                [twist.linear.x, twist.linear.y, twist.linear.z, twist.angular.x, twist.angular.y, twist.angular.z]
            )
        elif topic == f"{namespace}/drive_state":
            drive_t.append(stamp_s(msg.header))
            applied.append([msg.thrust_left, msg.thrust_right, msg.ballast_left, msg.ballast_right])
            saturated.append(
                [
                    msg.thrust_left_saturated,
                    msg.thrust_right_saturated,
                    msg.ballast_left_saturated,
                    msg.ballast_right_saturated,
                ]
            )
    return RunSeries(
        np.array(odom_t),
        np.array(eta).reshape(-1, 6),
        np.array(nu).reshape(-1, 6),
        np.array(drive_t),
        np.array(applied).reshape(-1, 4),
        np.array(saturated, dtype=bool).reshape(-1, 4),
        counts,
    )
