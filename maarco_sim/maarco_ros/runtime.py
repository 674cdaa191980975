"""Start-up, spinning and clean shutdown of a MAARCO rclpy process (both nodes and the recorder).

rclpy's own signal handlers sometimes fail the shutdown (docs/runtime.md, Signals and shutdown), so
a process runs with them off, a Python handler sets a flag on SIGINT/SIGTERM (`StopRequest`, in
maarco_ros.signals), and
a single-threaded loop polls it. The loop is `NodeSpinner`, a lean stand-in for rclpy's
SingleThreadedExecutor on the lockstep's critical path. It relies on rclpy internals, so it is used
only on the rclpy version it was written against (`LEAN_SPINNER_RCLPY`); on any other version, or
with MAARCO_EXECUTOR=rclpy, `make_spinner` returns `RclpySpinner`, rclpy's own executor.
"""

from __future__ import annotations

import os
import re
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, Protocol

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rclpy.subscription import Subscription

from maarco_ros.signals import StopRequest, exit_with_parent, teardown_deadline

EXECUTOR_ENV = "MAARCO_EXECUTOR"  # "rclpy" forces rclpy's executor; "lean" (default) NodeSpinner if supported
LEAN_SPINNER_RCLPY = ("7.1.5",)  # rclpy versions NodeSpinner was written and tested against (Jazzy wheels 7.1.6)


class Spinner(Protocol):
    """Spins one node in the calling thread."""

    def spin_once(self, timeout_sec: float) -> None:
        """Wait up to timeout_sec [s] (wall) for work, then do all that is ready."""


class RclpySpinner:
    """rclpy's own SingleThreadedExecutor: the fallback, and the reference NodeSpinner copies."""

    def __init__(self, node: Node) -> None:
        self.executor = SingleThreadedExecutor(context=node.context)
        self.executor.add_node(node)

    def spin_once(self, timeout_sec: float) -> None:
        self.executor.spin_once(timeout_sec=timeout_sec)


class NodeSpinner:
    """What SingleThreadedExecutor.spin_once does, at a fraction of the cost per callback.

    rclpy's executor rebuilds its wait set from every entity and wraps each callback in a Task on
    every call, about 85 us per callback on these machines, several times per lockstep step. This
    loop waits on the node's subscriptions and timers with one reused wait set and calls their
    callbacks directly. Everything else (parameter and type-description services, QoS event
    handlers, guard conditions) is served by a SingleThreadedExecutor of the node every
    SERVICE_POLL seconds, so parameter services answer as usual. Callback groups are ignored (the
    nodes are single-threaded). Uses rclpy internals: construct it through `make_spinner`.
    """

    SERVICE_POLL = 0.05  # wall [s]

    def __init__(self, node: Node, take_all: bool = False) -> None:
        """`take_all`: each ready subscription's whole queue per call, not one message (a
        recorder that takes what came in a batch)."""
        from rclpy.impl.implementation_singleton import rclpy_implementation

        self._wait_set_type = rclpy_implementation.WaitSet
        self.node = node
        self.take_all = take_all
        self.fallback = RclpySpinner(node)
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
            self._wait_set = self._wait_set_type(len(subscriptions), 0, len(timers), 0, 0, 0, node.context.handle)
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
                while _take_and_call(subscription) and self.take_all:
                    pass


def _take_and_call(subscription: Subscription) -> bool:
    """Take one message and call the subscription's callback with it; False if none was queued."""
    taken = subscription.handle.take_message(subscription.msg_type, subscription.raw)
    if taken is None:
        return False
    if subscription._callback_type is Subscription.CallbackType.MessageOnly:
        subscription.callback(taken[0])
    else:
        subscription.callback(*taken)
    return True


def rclpy_version() -> str:
    """The installed rclpy's own version, from its metadata folder's name beside it
    (rclpy-X.Y.Z.dist-info or rclpy-X.Y.Z-pyV.egg-info: importlib.metadata would bring email, csv
    and zipfile into every node, 3 MB)."""
    for info in sorted(Path(rclpy.__file__).resolve().parents[1].glob("rclpy-*-info")):
        found = re.fullmatch(r"rclpy-([^-]+?)(\.dist-info|-.*\.egg-info|\.egg-info)", info.name)
        if found:
            return found.group(1)
    return "unknown"


def spinner_choice() -> tuple[type[NodeSpinner] | type[RclpySpinner], str]:
    """Which spinner this process uses, and why (for the log)."""
    wanted = os.environ.get(EXECUTOR_ENV, "lean")
    if wanted == "rclpy":
        return RclpySpinner, f"rclpy's SingleThreadedExecutor ({EXECUTOR_ENV}=rclpy)"
    version = rclpy_version()
    if version not in LEAN_SPINNER_RCLPY:
        return RclpySpinner, (
            f"rclpy's SingleThreadedExecutor: NodeSpinner was written for rclpy {', '.join(LEAN_SPINNER_RCLPY)}, "
            f"this is {version}"
        )
    return NodeSpinner, f"NodeSpinner (rclpy {version})"


def make_spinner(node: Node, take_all: bool = False) -> NodeSpinner | RclpySpinner:
    """The spinner for `node`, logged once at debug level (at info when it falls back);
    `take_all`: see NodeSpinner (rclpy's executor takes one message a callback)."""
    spinner_type, why = spinner_choice()
    log = node.get_logger()
    (log.debug if spinner_type is NodeSpinner else log.info)(f"spinning with {why}")
    return NodeSpinner(node, take_all) if spinner_type is NodeSpinner else RclpySpinner(node)


def run_node(make_node: Callable[[list[str]], Node], argv: list[str] | None = None) -> int:
    """Init rclpy with `argv` (ROS arguments included), make the node (given the arguments) and
    spin it until SIGINT/SIGTERM; returns the exit code."""
    with StopRequest().catching() as stop:
        exit_with_parent()
        return _spin(make_node, sys.argv if argv is None else argv, stop)


def _spin(make_node: Callable[[list[str]], Node], argv: list[str], stop: StopRequest) -> int:
    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    exit_code = 0
    node: Node | None = None
    try:
        node = make_node(argv)
        spinner = make_spinner(node)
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
        with teardown_deadline():
            if node is not None:
                node.destroy_node()
            if rclpy.ok():
                rclpy.shutdown()
    return exit_code
