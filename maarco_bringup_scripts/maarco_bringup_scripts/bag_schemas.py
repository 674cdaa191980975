"""What a bag needs to know of each message type, as rosbags' type store gives it, cached on disk.

Building the type store (`typestore.typestore`: Jazzy's types, then maarco_msgs parsed from its
.msg files) costs about 0.2 s, which every recorder and every headless run paid at its start only
to write each topic's schema into the bag. The cache, ~/.cache/maarco/bag-schemas-<digest>.json,
is named by a digest of the rosbags version and the .msg files, so that a changed message or
rosbags makes a new one; a missing, unreadable or partial cache is filled from the type store.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import tempfile
from importlib.metadata import version
from pathlib import Path
from typing import NamedTuple

from maarco_bringup_scripts.typestore import maarco_msg_dir, typestore


class Schema(NamedTuple):
    """A type's message definition (ros2msg, with the types it uses), its RIHS01 hash and the type
    of its first field (a Header or a Time: the message carries its own stamp)."""

    msgdef: str
    rihs01: str
    first_field: str


def _cache_path() -> Path:
    digest = hashlib.sha256(version("rosbags").encode())
    msg_dir = maarco_msg_dir()
    for path in sorted(msg_dir.glob("*.msg")):
        digest.update(path.name.encode() + b"\0" + path.read_bytes())
    user = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "maarco"
    return user / f"bag-schemas-{digest.hexdigest()[:16]}.json"


_SCHEMAS: dict[str, Schema] = {}  # this process's, once read or made


def schema(msgtype: str) -> Schema:
    """The Schema of `pkg/msg/Type` (KeyError naming it if the type store does not know it)."""
    if msgtype in _SCHEMAS:
        return _SCHEMAS[msgtype]
    path = _cache_path()
    with contextlib.suppress(OSError, ValueError, TypeError):  # none yet, or unreadable: made below
        _SCHEMAS.update({name: Schema(*fields) for name, fields in json.loads(path.read_text()).items()})
    if msgtype not in _SCHEMAS:
        store = typestore()
        msgdef, _ = store.generate_msgdef(msgtype, ros_version=2)
        fields = store.fielddefs[msgtype][1]
        first_field = str(fields[0][1][1]) if fields else ""  # a type's name; a base type's (name, size)
        _SCHEMAS[msgtype] = Schema(msgdef, store.hash_rihs01(msgtype), first_field)
        _write(path, {name: list(s) for name, s in _SCHEMAS.items()})
    return _SCHEMAS[msgtype]


def _write(path: Path, schemas: dict[str, list[str]]) -> None:
    """Replace the cache atomically (processes starting at once may both write it: the same text);
    a folder that cannot be written leaves it uncached."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile("w", dir=path.parent, suffix=".tmp", delete=False) as file:
            json.dump(schemas, file)
        os.replace(file.name, path)
    except OSError:
        pass
