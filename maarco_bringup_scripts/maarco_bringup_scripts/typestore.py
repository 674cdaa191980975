"""The rosbags type store of the twin: ROS 2 Jazzy's types plus maarco_msgs, registered from the
package's own `.msg` files (the single source of truth of the message types)."""

from __future__ import annotations

import functools
import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # rosbags' type system is imported where a store is built (bag_schemas caches it)
    from rosbags.typesys.store import Typestore


def maarco_msg_dir() -> Path:
    """The folder of maarco_msgs' `.msg` files: installed (ament prefixes), else the source tree."""
    prefixes = [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    candidates = [Path(p) / "share" / "maarco_msgs" / "msg" for p in [*prefixes, sys.prefix]]
    candidates.append(Path(__file__).resolve().parents[2] / "maarco_msgs" / "msg")
    for candidate in candidates:
        if (candidate / "DriveCommand.msg").is_file():
            return candidate
    raise FileNotFoundError("maarco_msgs .msg files not found (run tools/setup.sh)")


@functools.cache
def typestore() -> Typestore:
    """Jazzy's types with maarco_msgs/msg/* added."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    msg_dir = maarco_msg_dir()
    for path in sorted(msg_dir.glob("*.msg")):
        store.register(get_types_from_msg(path.read_text(), f"maarco_msgs/msg/{path.stem}"))
    return store
