"""Start-up and clean shutdown of a MAARCO rclpy node (shared by sim_node and controller_node).

As measured in ROS_NOTES.md: rclpy's own signal handlers sometimes fail the shutdown, so the node
runs with them off, a Python handler sets a flag on SIGINT/SIGTERM, and a single-threaded
`spin_once` loop polls it.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import sys
from collections.abc import Callable, Iterator
from types import FrameType

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions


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


EXIT_WITH_PARENT = "MAARCO_EXIT_WITH_PARENT"  # set to 1 by the orchestrator for its children
PR_SET_PDEATHSIG = 1  # linux/prctl.h


def exit_with_parent() -> None:
    """With MAARCO_EXIT_WITH_PARENT=1, ask Linux for SIGTERM when the parent process dies, so an
    orchestrator that is itself killed leaves no orphan nodes behind (they stop cleanly)."""
    if os.environ.get(EXIT_WITH_PARENT) != "1" or not sys.platform.startswith("linux"):
        return
    ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
    if os.getppid() == 1:  # the parent died before the request
        os.kill(os.getpid(), signal.SIGTERM)


def run_node(make_node: Callable[[], Node], argv: list[str] | None = None) -> int:
    """Init rclpy with `argv` (ROS arguments included), spin the node until SIGINT/SIGTERM."""
    with StopRequest().catching() as stop:
        exit_with_parent()
        return _spin(make_node, argv, stop)


def _spin(make_node: Callable[[], Node], argv: list[str] | None, stop: StopRequest) -> int:
    rclpy.init(args=sys.argv if argv is None else argv, signal_handler_options=SignalHandlerOptions.NO)
    exit_code = 0
    node: Node | None = None
    try:
        node = make_node()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        while not stop.requested and rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
    except Exception as error:  # a node that fails at start-up or in a callback says why and exits 1
        message = f"{type(error).__name__}: {error}"
        if node is not None:
            node.get_logger().fatal(message)
        else:
            print(f"[FATAL] {message}", file=sys.stderr, flush=True)
        exit_code = 1
    finally:
        if node is not None:
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return exit_code
