"""A MAARCO process's signals, without ROS: a stop request on SIGINT/SIGTERM, a deadline on the
teardown (SIGALRM), and SIGTERM when the parent dies. The nodes, the recorder and the orchestrator
(which imports no rclpy) share them."""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import sys
from collections.abc import Iterator
from types import FrameType


class StopRequest:
    """Set by SIGINT/SIGTERM while `catching()` is active (the previous handlers come back after)."""

    def __init__(self) -> None:
        self.requested = False

    @contextlib.contextmanager
    def catching(self) -> Iterator[StopRequest]:
        def on_signal(_signum: int, _frame: FrameType | None) -> None:
            self.requested = True

        previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
        try:
            yield self
        finally:
            for s, handler in previous.items():
                signal.signal(s, handler)


TEARDOWN_DEADLINE = 10  # wall [s] a process's ROS teardown may take before SIGALRM ends it


@contextlib.contextmanager
def teardown_deadline(seconds: int = TEARDOWN_DEADLINE) -> Iterator[None]:
    """Around destroying a node and shutting rclpy down: if that takes longer than `seconds`, the
    process ends (SIGALRM's default action, which needs no Python and so works while the stuck
    call holds the GIL). Fast DDS 2.14 can spin at 100 % of a core in DomainParticipant::set_listener
    while a discovery callback is in flight (eProsima/Fast-DDS#6513); an orphaned controller_node
    was found spinning there ten minutes after its orchestrator was killed (docs/runtime.md)."""
    previous = signal.signal(signal.SIGALRM, signal.SIG_DFL)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


EXIT_WITH_PARENT = "MAARCO_EXIT_WITH_PARENT"  # set to 1 by the orchestrator for its children
PR_SET_PDEATHSIG = 1  # linux/prctl.h


def exit_with_parent() -> None:
    """With MAARCO_EXIT_WITH_PARENT=1, die_with_parent: an orchestrator that is itself killed
    leaves no orphan nodes behind (they stop cleanly)."""
    if os.environ.get(EXIT_WITH_PARENT) == "1":
        die_with_parent()


def die_with_parent() -> None:
    """Ask Linux for SIGTERM when the parent process dies (elsewhere, nothing)."""
    if not sys.platform.startswith("linux"):
        return
    ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
    if os.getppid() == 1:  # the parent died before the request
        os.kill(os.getpid(), signal.SIGTERM)
