"""The nodes' start gate for a recorder: a node's first per-step messages wait until the
recorder's readers have matched the node's own writers.

Matching is one-sided in DDS: a recorder's reader can have matched a node's writer (its
`get_publisher_count()`) while that writer has not yet matched the reader, and a reliable volatile
writer sends nothing to a reader it has not matched. So a node counts on its writers' side
(`get_subscription_count()`), with `wait_for_recorder`: each of its per-step outputs has one
subscriber more than the nodes that read it (docs/runtime.md, Discovery).
"""

from __future__ import annotations

from collections.abc import Iterable

from rclpy.publisher import Publisher


def all_matched(outputs: Iterable[tuple[Publisher, int]]) -> bool:
    """Whether every publisher has matched at least its number of subscribers."""
    return all(publisher.get_subscription_count() >= wanted for publisher, wanted in outputs)
