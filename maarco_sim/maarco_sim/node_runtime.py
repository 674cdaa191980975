"""Start-up and clean shutdown of a MAARCO rclpy node (shared by sim_node and controller_node).

As measured in ROS_NOTES.md: rclpy's own signal handlers sometimes fail the shutdown, so the node
runs with them off, a Python handler sets a flag on SIGINT/SIGTERM, and a single-threaded
`spin_once` loop polls it.
"""

from __future__ import annotations

import signal
import sys
from collections.abc import Callable
from types import FrameType

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions


def run_node(make_node: Callable[[], Node], argv: list[str] | None = None) -> int:
    """Init rclpy with `argv` (ROS arguments included), spin the node until SIGINT/SIGTERM."""
    stop_requested = False

    def request_stop(_signum: int, _frame: FrameType | None) -> None:
        nonlocal stop_requested
        stop_requested = True

    signal.signal(signal.SIGINT, request_stop)
    signal.signal(signal.SIGTERM, request_stop)
    rclpy.init(args=sys.argv if argv is None else argv, signal_handler_options=SignalHandlerOptions.NO)
    exit_code = 0
    node: Node | None = None
    try:
        node = make_node()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        while not stop_requested and rclpy.ok():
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
