"""The simulator's `paused` parameter set from another node: the recorder resumes a run's
simulator once everything has matched, and `maarco pause` / `maarco resume` hold or free a running
twin's sim time."""

from __future__ import annotations

import time

import rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future

from maarco_bringup_scripts.processes import RunError
from maarco_ros.runtime import RclpySpinner


class PauseRequest:
    """Sets `paused` on `sim_node` (its full name) through its parameter service, without blocking:
    call `poll()` from the node's spin loop until it returns True."""

    def __init__(self, node: Node, sim_node: str, paused: bool) -> None:
        self.sim_node, self.paused = sim_node, paused
        self.client = AsyncParameterClient(node, sim_node)
        self.answer: Future | None = None

    def poll(self) -> bool:
        """True once the simulator has taken it; RunError if it refused."""
        if self.answer is None:
            if self.client.services_are_ready():
                self.answer = self.client.set_parameters([Parameter("paused", value=self.paused)])
            return False
        if not self.answer.done():
            return False
        result = self.answer.result().results[0]
        if not result.successful:
            raise RunError(f"{self.sim_node} refused paused={self.paused}: {result.reason}")
        return True

    def waiting_for(self) -> str:
        """What it waits for, for an error message."""
        if self.answer is None:
            return f"{self.sim_node}'s parameter service did not appear"
        return f"{self.sim_node} did not answer"


def set_paused(sim_node: str, paused: bool, timeout: float) -> None:
    """`maarco pause` / `maarco resume`: set `paused` of a running simulator, in this process's ROS
    environment, within `timeout` [wall s] (RunError if it cannot be reached or refuses)."""
    context = rclpy.Context()
    rclpy.init(args=["--ros-args"], context=context, signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = Node("maarco_pause", context=context)
        spinner, request = RclpySpinner(node), PauseRequest(node, sim_node, paused)
        deadline = time.monotonic() + timeout
        while not request.poll():
            if time.monotonic() > deadline:
                raise RunError(f"{request.waiting_for()} within {timeout:g} s (is a twin running on this ROS domain?)")
            spinner.spin_once(timeout_sec=0.02)
    finally:
        rclpy.shutdown(context=context)
