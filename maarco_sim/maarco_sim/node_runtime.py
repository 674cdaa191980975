"""Start-up, spinning and clean shutdown of a MAARCO rclpy node (shared by sim_node and
controller_node).

As measured in ROS_NOTES.md: rclpy's own signal handlers sometimes fail the shutdown, so the node
runs with them off, a Python handler sets a flag on SIGINT/SIGTERM, and a single-threaded spin
loop polls it. The loop is `NodeSpinner`, a lean stand-in for SingleThreadedExecutor.spin_once on
the lockstep's critical path.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import sys
import time
from collections.abc import Callable, Iterator
from types import FrameType
from typing import Any

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rclpy.subscription import Subscription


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


# The per-step topics are reliable. A publisher keeps up to 5000 messages (100 s of 50 Hz steps,
# longer than any scenario) for a reader that falls behind, such as a recorder given little CPU on a
# loaded machine, so a run's recording loses nothing; a reader's own queue can stay short.
PUBLISH_QOS = QoSProfile(depth=5000, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE)
SUBSCRIBE_QOS = QoSProfile(depth=50, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE)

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


class NodeSpinner:
    """Spin one node in the calling thread: what SingleThreadedExecutor.spin_once does, at a
    fraction of the cost per callback.

    rclpy's executor rebuilds its wait set from every entity and wraps each callback in a Task on
    every call, about 85 us per callback on these machines, several times per lockstep step. This
    loop waits on the node's subscriptions and timers with one reused wait set and calls their
    callbacks directly. Everything else (parameter and type-description services, QoS event
    handlers, guard conditions) is served by a SingleThreadedExecutor of the node every
    SERVICE_POLL seconds, so `ros2 param` and the rest behave as usual.
    """

    SERVICE_POLL = 0.05  # wall [s]

    def __init__(self, node: Node) -> None:
        self.node = node
        self.fallback = SingleThreadedExecutor(context=node.context)
        self.fallback.add_node(node)
        self._wait_set: Any = None
        self._wait_set_size = (-1, -1)
        self._next_poll = time.monotonic()

    def spin_once(self, timeout_sec: float) -> None:
        """Wait up to timeout_sec [s] (wall) for a message or a timer, then do all that is ready."""
        now = time.monotonic()
        if now >= self._next_poll:
            self._next_poll = now + self.SERVICE_POLL
            self.fallback.spin_once(timeout_sec=0)
        node = self.node
        subscriptions, timers = list(node.subscriptions), list(node.timers)
        if self._wait_set_size != (len(subscriptions), len(timers)):
            self._wait_set_size = (len(subscriptions), len(timers))
            self._wait_set = _rclpy.WaitSet(len(subscriptions), 0, len(timers), 0, 0, 0, node.context.handle)
        wait_set = self._wait_set
        wait_set.clear_entities()
        for subscription in subscriptions:
            wait_set.add_subscription(subscription.handle)
        for timer in timers:
            wait_set.add_timer(timer.handle)
        wait_set.wait(round(min(timeout_sec, self._next_poll - now) * 1e9))
        if not node.context.ok():
            return
        ready_timers = wait_set.get_ready_entities("timer")
        ready_subscriptions = wait_set.get_ready_entities("subscription")
        for timer in timers:
            if timer.handle.pointer in ready_timers and timer.handle.is_timer_ready():
                timer.handle.call_timer()
                timer.callback()
        for subscription in subscriptions:
            if subscription.handle.pointer in ready_subscriptions:
                _take_and_call(subscription)


def _take_and_call(subscription: Subscription) -> None:
    taken = subscription.handle.take_message(subscription.msg_type, subscription.raw)
    if taken is None:
        return
    if subscription._callback_type is Subscription.CallbackType.MessageOnly:
        subscription.callback(taken[0])
    else:
        subscription.callback(*taken)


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
        spinner = NodeSpinner(node)
        while not stop.requested and rclpy.ok():
            spinner.spin_once(timeout_sec=0.1)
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
