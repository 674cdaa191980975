"""`maarco bag repair`: make a bag left by a killed recorder readable again.

A recorder killed with SIGKILL leaves an mcap file without its summary and footer, or an sqlite3
database without its metadata row, and no metadata.yaml in either case; rosbags cannot open either.
What was flushed (BagWriter flushes every second) is still on disk: this reads every complete
record there is and writes it into a new, complete bag (the damaged one is left as it is).
"""

from __future__ import annotations

import sqlite3
import struct
from collections.abc import Iterator
from pathlib import Path

from maarco_bringup_scripts.bag_reader import BagError
from maarco_bringup_scripts.bag_writer import BagWriter

MCAP_MAGIC = b"\x89MCAP0\r\n"
OP_SCHEMA, OP_CHANNEL, OP_MESSAGE, OP_CHUNK = 0x03, 0x04, 0x05, 0x06
_U16, _U32, _U64 = struct.Struct("<H"), struct.Struct("<I"), struct.Struct("<Q")

Topic = tuple[str, str, bool]  # name, type, latched
Message = tuple[int, int, bytes]  # topic id, timestamp [ns], CDR data


def repair(bag: Path, out: Path) -> dict[str, int]:
    """Write what `bag` holds into the new bag `out` (same storage); returns messages per topic."""
    if out.exists():
        raise BagError(f"{out} exists already; not overwriting it")
    if list(bag.glob("*.mcap")):
        storage, (topics, messages) = "mcap", _read_mcap(next(bag.glob("*.mcap")))
    elif list(bag.glob("*.db3")):
        storage, (topics, messages) = "sqlite3", _read_sqlite3(next(bag.glob("*.db3")))
    else:
        raise BagError(f"{bag}: no .mcap or .db3 file to repair")
    writer = BagWriter(out, storage)
    try:
        for name, msgtype, latched in topics.values():
            writer.add_topic(name, msgtype, latched)
        for topic_id, timestamp, data in sorted(messages, key=lambda m: m[1]):
            if topic_id in topics:
                writer.write(topics[topic_id][0], timestamp, data)
    finally:
        writer.close()
    return dict(writer.counts)


def _read_sqlite3(path: Path) -> tuple[dict[int, Topic], list[Message]]:
    try:
        db = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
        topics = {
            row[0]: (row[1], row[2], "durability: transient_local" in row[3])
            for row in db.execute("SELECT id, name, type, offered_qos_profiles FROM topics")
        }
        messages = [(r[0], r[1], bytes(r[2])) for r in db.execute("SELECT topic_id, timestamp, data FROM messages")]
        db.close()
    except sqlite3.DatabaseError as error:
        raise BagError(f"{path}: not a readable rosbag2 sqlite3 database ({error})") from None
    return topics, messages


def _read_mcap(path: Path) -> tuple[dict[int, Topic], list[Message]]:
    data = path.read_bytes()
    if not data.startswith(MCAP_MAGIC):
        raise BagError(f"{path}: not an mcap file")
    schemas: dict[int, str] = {}
    topics: dict[int, Topic] = {}
    messages: list[Message] = []

    def take(records: bytes) -> None:
        for opcode, body in _records(records, 0):
            if opcode == OP_CHUNK:
                take(_chunk_records(body, path))
            elif opcode == OP_SCHEMA:
                (schema_id,) = _U16.unpack_from(body, 0)
                schemas[schema_id], _ = _string(body, 2)
            elif opcode == OP_CHANNEL:
                channel_id, schema_id = struct.unpack_from("<HH", body, 0)
                topic, offset = _string(body, 4)
                _, offset = _string(body, offset)  # message encoding (cdr)
                latched = b"durability: transient_local" in body[offset:]
                topics[channel_id] = (topic, schemas.get(schema_id, ""), latched)
            elif opcode == OP_MESSAGE:
                (channel_id,) = _U16.unpack_from(body, 0)
                (log_time,) = _U64.unpack_from(body, 6)
                messages.append((channel_id, log_time, body[22:]))

    take(data[len(MCAP_MAGIC) :])
    return {k: v for k, v in topics.items() if v[1]}, messages


def _records(data: bytes, offset: int) -> Iterator[tuple[int, bytes]]:
    """(opcode, body) of every complete record; a truncated last one ends the iteration."""
    while offset + 9 <= len(data):
        opcode = data[offset]
        (length,) = _U64.unpack_from(data, offset + 1)
        start, end = offset + 9, offset + 9 + length
        if end > len(data):
            return
        yield opcode, data[start:end]
        offset = end


def _chunk_records(body: bytes, path: Path) -> bytes:
    compression, offset = _string(body, 28)
    if compression:
        raise BagError(f"{path}: compressed ({compression}) chunks cannot be repaired here")
    (length,) = _U64.unpack_from(body, offset)
    return body[offset + 8 : offset + 8 + length]


def _string(body: bytes, offset: int) -> tuple[str, int]:
    (length,) = _U32.unpack_from(body, offset)
    return body[offset + 4 : offset + 4 + length].decode(), offset + 4 + length
