"""A rosbag2 writer (rosbags) that keeps what it has: closed in `finally`, never overwriting, and
flushed to disk at a bounded interval so that a killed process loses at most that interval.

rosbags aborts a bag when an exception escapes its context manager (docs/runtime.md), so this wrapper
opens and closes explicitly and `close()` always finalises what was written. rosbags has no flush
of its own: its mcap writer keeps the pending chunk in memory (1 MiB) and its sqlite3 writer one
open transaction until close, so `flush()` closes the pending mcap chunk / commits the sqlite3
transaction through the storage object (rosbags internals, checked by the tests). A bag left
without its footer or metadata.yaml by a crash is made whole again by `maarco bag repair`.
"""

from __future__ import annotations

import struct
import time
from pathlib import Path
from typing import Literal

from rosbags.interfaces import (
    Connection,
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.rosbag2 import CompressionMode, StoragePlugin, Writer
from rosbags.rosbag2.storage_mcap import McapWriter

from maarco_bringup_scripts.bag_schemas import schema
from maarco_bringup_scripts.typestore import typestore

STORAGES = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}
_ZERO = QosTime(sec=0, nsec=0)
FLUSH_INTERVAL = 1.0  # wall seconds of messages a killed recorder can lose at most [s]
BAG_VERSION: Literal[9] = 9  # rosbag2's metadata.yaml version that Jazzy's `ros2 bag` writes and reads


_MESSAGE_RECORD = struct.Struct("<BQHIQQ")  # mcap's Message: opcode, length, channel, sequence, log and publish time
_MESSAGE_FIELDS = _MESSAGE_RECORD.size - 9  # the record's length counts what follows its opcode and length


def _write_mcap_message(storage: McapWriter, channel: int, timestamp_ns: int, data: bytes) -> None:
    """McapWriter.write of rosbags 0.11.9, the same bytes and bookkeeping in one struct and plain
    comparisons (min and max cost more than the record): two thirds of its cost, which is most of a
    headless run's writes (test_bag_roundtrip.py holds the file to rosbags' byte for byte)."""
    chunk = storage.chunk
    if timestamp_ns < storage.message_start_time:  # noqa: PLR1730
        storage.message_start_time = timestamp_ns
    if timestamp_ns > storage.message_end_time:  # noqa: PLR1730
        storage.message_end_time = timestamp_ns
    if timestamp_ns < chunk.message_start_time:  # noqa: PLR1730
        chunk.message_start_time = timestamp_ns
    if timestamp_ns > chunk.message_end_time:  # noqa: PLR1730
        chunk.message_end_time = timestamp_ns
    storage.channel_stats[channel] += 1
    bio = chunk.bio
    chunk.msgs[channel].append((timestamp_ns, bio.tell()))
    bio.write(_MESSAGE_RECORD.pack(0x05, _MESSAGE_FIELDS + len(data), channel, 0, timestamp_ns, timestamp_ns))
    bio.write(data)
    if bio.tell() > 2**20:
        storage.close_chunk()


class BagExistsError(FileExistsError):
    """The bag folder exists already; a bag is never overwritten."""


def qos(latched: bool = False) -> Qos:
    """The offered QoS recorded for a topic: reliable, and transient-local when latched."""
    return Qos(
        history=QosHistory.KEEP_LAST,
        depth=1 if latched else 50,
        reliability=QosReliability.RELIABLE,
        durability=QosDurability.TRANSIENT_LOCAL if latched else QosDurability.VOLATILE,
        deadline=_ZERO,
        lifespan=_ZERO,
        liveliness=QosLiveliness.AUTOMATIC,
        liveliness_lease_duration=_ZERO,
        avoid_ros_namespace_conventions=False,
    )


class BagWriter:
    """Writes serialized (CDR) messages of known topics to a new bag folder."""

    def __init__(self, path: Path, storage: str = "mcap", flush_interval: float = FLUSH_INTERVAL) -> None:
        if storage not in STORAGES:
            raise ValueError(f"unknown storage {storage!r}; choose one of: {', '.join(STORAGES)}")
        if path.exists():
            raise BagExistsError(f"{path} exists already; not overwriting it")
        path.parent.mkdir(parents=True, exist_ok=True)
        self.path = path
        self.writer = Writer(path, version=BAG_VERSION, storage_plugin=STORAGES[storage])
        self.writer.open()
        # mcap without per-message compression: write() puts the Message records in itself
        self.own_mcap_records = (
            isinstance(self.writer.storage, McapWriter) and self.writer.compression_mode != CompressionMode.MESSAGE
        )
        self.connections: dict[str, Connection] = {}
        self.counts: dict[str, int] = {}
        self.closed = False
        self.flush_interval = flush_interval
        self.last_flush = time.monotonic()

    def add_topic(self, topic: str, msgtype: str, latched: bool = False) -> None:
        known = schema(msgtype)
        self.connections[topic] = self.writer.add_connection(
            topic, msgtype, msgdef=known.msgdef, rihs01=known.rihs01, offered_qos_profiles=[qos(latched)]
        )
        self.counts[topic] = 0

    def write(self, topic: str, timestamp_ns: int, data: bytes) -> None:
        connection = self.connections[topic]
        if self.own_mcap_records:
            _write_mcap_message(self.writer.storage, connection.id, timestamp_ns, data)  # type: ignore[arg-type]
            writer = self.writer  # what Writer.write counts for metadata.yaml
            writer.counts[connection.id] += 1
            if timestamp_ns < writer.min_timestamp:  # noqa: PLR1730
                writer.min_timestamp = timestamp_ns
            if timestamp_ns > writer.max_timestamp:  # noqa: PLR1730
                writer.max_timestamp = timestamp_ns
        else:
            self.writer.write(connection, timestamp_ns, data)
        self.counts[topic] += 1

    def write_message(self, topic: str, timestamp_ns: int, message: object) -> None:
        """Serialize a rosbags message object and write it."""
        msgtype = self.connections[topic].msgtype
        self.write(topic, timestamp_ns, bytes(typestore().serialize_cdr(message, msgtype)))

    def flush(self) -> None:
        """Put everything written so far on disk (mcap: close the chunk; sqlite3: commit)."""
        storage = self.writer.storage
        chunk = getattr(storage, "chunk", None)
        if chunk is not None:  # McapWriter
            if chunk.msgs:
                storage.close_chunk()  # type: ignore[union-attr]
            storage.bio.flush()  # type: ignore[union-attr]
        else:  # Sqlite3Writer
            storage.conn.commit()  # type: ignore[union-attr]
        self.last_flush = time.monotonic()

    def flush_if_due(self) -> None:
        if time.monotonic() - self.last_flush >= self.flush_interval:
            self.flush()

    def close(self) -> None:
        """Finalise the bag (metadata, index); safe to call twice."""
        if not self.closed:
            self.closed = True
            self.writer.close()
