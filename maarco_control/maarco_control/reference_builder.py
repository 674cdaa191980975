"""Building a reference from a serialized nav_msgs/Path off the control loop (ROS-free): a worker
thread decodes and interpolates the newest Path submitted, and the controller takes the result at
its next look, so that a 100,000-pose Path delays no control cycle.

Python threads share the interpreter, but it switches threads every few milliseconds, so the
control loop keeps its 20 ms period while the worker runs.
"""

from __future__ import annotations

import threading
from typing import NamedTuple

from maarco_control.conversions import reference_from_path_bytes
from maarco_control.reference import InvalidReferenceError, Reference
from maarco_ros.wire import PathPoses, WireError


class Built(NamedTuple):
    """A Path's outcome: its reference and poses, or why it was rejected."""

    reference: Reference | None
    poses: PathPoses | None
    error: str | None


class ReferenceBuilder:
    """One worker: `submit` hands it a Path (a newer one replaces one not yet started), `take`
    returns what it finished since the last take, if anything."""

    def __init__(self, world_frame: str) -> None:
        self.world_frame = world_frame
        self._pending: bytes | None = None
        self._done: list[Built] = []
        self._wake = threading.Condition()
        self._stopped = False
        self._building = False
        self._thread = threading.Thread(target=self._work, name="reference-builder", daemon=True)
        self._thread.start()

    def submit(self, data: bytes) -> None:
        with self._wake:
            self._pending = data
            self._wake.notify()

    def take(self) -> list[Built]:
        with self._wake:
            done, self._done = self._done, []
        return done

    def busy(self) -> bool:
        """A Path is waiting or being built."""
        with self._wake:
            return self._pending is not None or self._building

    def close(self) -> None:
        with self._wake:
            self._stopped = True
            self._wake.notify()
        self._thread.join(timeout=5.0)

    def _work(self) -> None:
        while True:
            with self._wake:
                while self._pending is None and not self._stopped:
                    self._wake.wait()
                if self._stopped:
                    return
                data, self._pending = self._pending, None
                self._building = True
            assert data is not None
            try:
                reference, poses = reference_from_path_bytes(bytes(data), self.world_frame)
                built = Built(reference, poses, None)
            except (InvalidReferenceError, WireError) as error:
                built = Built(None, None, str(error))
            with self._wake:
                self._done.append(built)
                self._building = False
