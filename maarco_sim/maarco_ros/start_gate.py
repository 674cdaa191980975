"""The nodes' start gate for a recorder: a node's first per-step messages wait until the
recorder's readers have matched the node's own writers.

Matching is one-sided in DDS: a recorder's reader can have matched a node's writer (its
`get_publisher_count()`) while that writer has not yet matched the reader, and a reliable volatile
writer sends nothing to a reader it has not matched. So a node counts on its writers' side
(`get_subscription_count()`), with `wait_for_recorder`: each of its per-step outputs has one
subscriber more than the nodes that read it (docs/runtime.md, Discovery). The wait is bounded:
`RecorderGate` gives up after `recorder_wait_max` wall seconds with the topics still unmatched, so
that a node never hangs silently on a recorder that does not come.
"""

from __future__ import annotations

import time
from collections.abc import Iterable

from rclpy.publisher import Publisher


def unmatched(outputs: Iterable[tuple[Publisher, int]]) -> list[str]:
    """The topics of the publishers that have matched fewer than their number of subscribers."""
    return [publisher.topic_name for publisher, wanted in outputs if publisher.get_subscription_count() < wanted]


class RecorderGate:
    """Open once every output has matched its subscribers, or `wait_max` [s] (wall) after the first
    ask; `given_up` then names the topics still unmatched (for the node's WARN)."""

    def __init__(self, wait_max: float) -> None:
        self.wait_max = wait_max
        self.since: float | None = None
        self.open = False
        self.given_up: list[str] = []

    def check(self, outputs: Iterable[tuple[Publisher, int]]) -> bool:
        if self.open:
            return True
        now = time.monotonic()
        self.since = now if self.since is None else self.since
        missing = unmatched(outputs)
        if not missing:
            self.open = True
        elif now - self.since >= self.wait_max:
            self.open, self.given_up = True, missing
        return self.open

    def warning(self, doing: str) -> str:
        """The node's WARN once the gate has given up: what it does anyway, and what went unmatched."""
        return (
            f"no recorder matched {', '.join(self.given_up)} within {self.wait_max:g} s: {doing} anyway "
            "(a bag may miss their first messages)"
        )
