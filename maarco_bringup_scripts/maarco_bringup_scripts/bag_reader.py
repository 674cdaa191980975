"""Reading a run's bag back with rosbags: clear errors for a missing or unreadable bag, and the
recorded series as numpy arrays."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import yaml
from rosbags.rosbag2 import Reader
from rosbags.rosbag2.errors import ReaderError

from maarco_ros import names
from maarco_ros.names import NAMESPACE, absolute
from maarco_ros.wire import LAYOUTS, WireError, decode_columns, decode_fields
from maarco_sim.model.kinematics import euler_from_quaternion
from maarco_sim.model.terrain import Medium
from maarco_twin.scoring import RunSeries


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
        hint = f"; if its recording was cut short, run: maarco bag repair {path}" if has_storage else ""
        raise BagError(f"{path}: not a readable rosbag2 bag ({error}){hint}") from None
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


INPUT_TYPES = {"maarco_msgs/msg/DriveState": names.DRIVE_STATE, "maarco_msgs/msg/DriveCommand": names.DRIVE_CMD}


def topic_remap(path: Path, odom: str | None = None, inputs: str | None = None) -> dict[str, str]:
    """read_run's `topics` for a bag whose odometry or drive inputs are on other topics: the input
    topic is taken as applied (DriveState) or commanded (DriveCommand) by its type in the bag.
    BagError naming a topic the bag lacks or one of the wrong type."""
    reader = open_bag(path)
    try:
        types = {c.topic: c.msgtype for c in reader.connections}
    finally:
        reader.close()
    remap = {}
    for topic, allowed in ((odom, {"nav_msgs/msg/Odometry": names.ODOM}), (inputs, INPUT_TYPES)):
        if topic is None:
            continue
        if topic not in types:
            raise BagError(f"{path}: no topic {topic}; its topics: {', '.join(sorted(types))}")
        if types[topic] not in allowed:
            raise BagError(f"{path}: {topic} is a {types[topic]}, not a {' or '.join(allowed)}")
        remap[allowed[types[topic]]] = topic
    return remap


class RunCollector:
    """A run's series from its messages, as a bag gives them back or as a headless run writes them:
    the per-step topics decoded with the twin's codec (`maarco_ros.wire`), the rest not at all.
    The topics are `namespace`'s, except those `topics` maps elsewhere (names.ODOM -> /x/odom)."""

    def __init__(self, namespace: str = NAMESPACE, topics: dict[str, str] | None = None) -> None:
        wanted = {
            absolute(name, namespace): name
            for name in (
                names.ODOM,
                names.DRIVE_STATE,
                names.DRIVE_CMD,
                names.TRACKING,
                names.WATER_CURRENT,
                names.SLIDING_MASS_STATE,
            )
        }
        for name, topic in (topics or {}).items():
            wanted = {t: n for t, n in wanted.items() if n != name} | {topic: name}
        self.wanted = wanted
        self.odom_topic = (topics or {}).get(names.ODOM, absolute(names.ODOM, namespace))
        self.raw: dict[str, list[bytes]] = {name: [] for name in wanted.values()}  # in the order added
        self.types: dict[str, str] = {}

    def wants(self, topic: str, msgtype: str) -> bool:
        return topic in self.wanted and msgtype in LAYOUTS

    def add(self, topic: str, msgtype: str, raw: bytes) -> None:
        """One serialized message of a wanted topic, kept to be decoded with the rest by `series`."""
        name = self.wanted[topic]
        self.types[name] = msgtype
        self.raw[name].append(raw)

    def series(self, counts: dict[str, int], source: Path) -> RunSeries:
        """The collected series with `counts` (messages per topic); BagError if there was no
        odometry, WireError (a ValueError) if a message does not decode."""
        if not self.raw[names.ODOM]:
            raise BagError(f"{source}: no {self.odom_topic} messages")

        def series(name: str, width: int) -> tuple[np.ndarray, np.ndarray]:
            if not self.raw[name]:
                return np.zeros(0), np.zeros((0, width))
            columns = _Columns(self.types[name], self.raw[name])
            return columns.stamps(), _ROWS[name](columns).reshape(-1, width)

        odom_t, odom = series(names.ODOM, 12)
        command_t, commands = series(names.DRIVE_CMD, 4)
        drive_t, drive = series(names.DRIVE_STATE, 30)
        tracking_t, tracking = series(names.TRACKING, 30)
        medium = drive[:, 29]
        on_ground = bool(np.any(drive[:, 20:22]) or np.any((medium == Medium.GROUND) | (medium == Medium.ICE)))
        current_t, current = series(names.WATER_CURRENT, 3)
        mass_t, mass = series(names.SLIDING_MASS_STATE, 2)
        return RunSeries(
            odom_t,
            odom[:, :6],
            odom[:, 6:],
            drive_t,
            drive[:, :4],
            drive[:, 4:8].astype(bool),
            command_t,
            commands,
            tracking_t,
            tracking[:, :6],
            tracking[:, 6:12],
            tracking[:, 12:18],
            tracking[:, 18:22].astype(bool),
            counts,
            drive[:, 8:10],
            drive[:, 10:12],
            current_t if len(current_t) else None,
            current if len(current_t) else None,
            tracking[:, 22].astype(int),
            drive[:, 12:20],
            tracking[:, 23],
            tracking[:, 24].astype(bool),
            mass_t if len(mass_t) else None,
            mass if len(mass_t) else None,
            drive[:, 20:30] if on_ground else None,
            tracking[:, 25:30] if on_ground else None,
        )


def read_run(path: Path, namespace: str = NAMESPACE, topics: dict[str, str] | None = None) -> RunSeries:
    """The series of a run's bag (BagError when missing, truncated or without odometry); see
    RunCollector for the topics."""
    collector = RunCollector(namespace, topics)
    reader = open_bag(path)
    try:
        counts = {connection.topic: connection.msgcount for connection in reader.connections}
        connections = [c for c in reader.connections if collector.wants(c.topic, c.msgtype)]
        for connection, _, raw in reader.messages(connections=connections) if connections else ():
            collector.add(connection.topic, connection.msgtype, raw)
        return collector.series(counts, path)
    except (ReaderError, OSError, ValueError) as error:
        raise BagError(f"{path}: truncated or corrupt ({error}); run: maarco bag repair {path}") from None
    finally:
        reader.close()


class _Columns:
    """One topic's messages decoded together: each numeric field a column (wire.decode_columns, or
    message by message for an older or a mixed recording); `get` gives a field an older message
    type lacks as its default."""

    def __init__(self, msgtype: str, messages: list[bytes]) -> None:
        self.msgtype, self.count = msgtype, len(messages)
        columns = decode_columns(msgtype, messages)
        if columns is None:
            decoded = [decode_fields(msgtype, raw, older=True) for raw in messages]
            common = set(decoded[0]).intersection(*decoded[1:])
            columns = {path: np.array([fields[path] for fields in decoded]) for path in common}
        self.columns = columns

    def __getitem__(self, path: str) -> np.ndarray:
        column = self.columns.get(path)
        if column is None:
            raise WireError(f"a {self.msgtype} without {path} (cut short?)")
        return column

    def get(self, path: str, default: float | tuple[float, ...]) -> np.ndarray:
        column = self.columns.get(path)
        if column is not None:
            return column
        return np.broadcast_to(np.asarray(default, dtype=float), (self.count, *np.shape(default)))

    def stamps(self) -> np.ndarray:
        """header.stamp [s]."""
        return self["header.stamp.sec"] + self["header.stamp.nanosec"] * 1e-9

    def rows(self, *parts: np.ndarray) -> np.ndarray:
        """The columns side by side, as floats: (count, width)."""
        return np.column_stack([np.asarray(part, dtype=float).reshape(self.count, -1) for part in parts])


def _odometry_rows(c: _Columns) -> np.ndarray:
    quaternions = c.rows(*(c[f"pose.pose.orientation.{a}"] for a in "wxyz"))
    attitude = np.array([euler_from_quaternion(q) for q in quaternions.tolist()]).reshape(-1, 3)
    twist = [c[f"twist.twist.{part}.{a}"] for part in ("linear", "angular") for a in "xyz"]
    return c.rows(*(c[f"pose.pose.position.{a}"] for a in "xyz"), attitude, *twist)


_DRIVES = ("thrust_left", "thrust_right", "ballast_left", "ballast_right")
_ROWS: dict[str, Callable[[_Columns], np.ndarray]] = {
    names.ODOM: _odometry_rows,
    names.DRIVE_STATE: lambda c: c.rows(
        *(c[d] for d in _DRIVES),
        *(c[f"{d}_saturated"] for d in _DRIVES),
        c.get("ballast_fill", (0.5, 0.5)),
        c.get("rotation_rate", (0.0, 0.0)),
        c.get("thrust_efficiency", (1.0, 1.0)),
        c.get("drive_stopped", (0.0, 0.0)),
        c.get("ballast_stuck", (0.0, 0.0)),
        c.get("ballast_leak", (0.0, 0.0)),
        c.get("ground_contact", (0.0, 0.0)),
        c.get("ground_load", (0.0, 0.0)),
        c.get("sinkage", (0.0, 0.0)),
        c.get("slip", (0.0, 0.0)),
        c.get("belly_load", 0.0),
        c.get("medium", 0.0),
    ),
    names.WATER_CURRENT: lambda c: c.rows(c["vector.x"], c["vector.y"], c["vector.z"]),
    names.SLIDING_MASS_STATE: lambda c: c.rows(c["position"], c["velocity"]),
    names.DRIVE_CMD: lambda c: c.rows(*(c[d] for d in _DRIVES)),
    names.TRACKING: lambda c: c.rows(
        c["desired_pose"],
        c["desired_velocity"],
        c["pose_error"],
        c["saturated"],
        c.get("mode", 0.0),
        c.get("sliding_mass_command", 0.0),
        c.get("sliding_mass_saturated", 0.0),
        c.get("land_mode", 0.0),
        c.get("medium", 0.0),
        c.get("rate_command", (0.0, 0.0)),
        c.get("slip_estimate", 0.0),
    ),
}


def drive_inputs(
    run: RunSeries, path: Path, namespace: str = NAMESPACE, topics: dict[str, str] | None = None
) -> tuple[np.ndarray, np.ndarray, str]:
    """(stamps [s], inputs N x 4 [N], topic) of a run: the drives' applied inputs (DriveState),
    else the commands (DriveCommand); BagError naming both topics when the bag has neither."""
    topics = topics or {}
    state = topics.get(names.DRIVE_STATE, absolute(names.DRIVE_STATE, namespace))
    command = topics.get(names.DRIVE_CMD, absolute(names.DRIVE_CMD, namespace))
    if len(run.drive_t):
        return run.drive_t, run.applied, state
    if len(run.command_t):
        return run.command_t, run.commands, command
    raise BagError(f"{path}: no {state} or {command} messages: the drives' inputs are needed")
