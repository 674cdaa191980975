"""The twin's child processes: started with the run's environment, watched, and stopped in
reverse order of start (SIGINT, then SIGTERM, then SIGKILL after a grace period each)."""

from __future__ import annotations

import contextlib
import signal
import subprocess
import time
from collections.abc import Callable
from pathlib import Path

from maarco_ros.runtime import EXIT_WITH_PARENT, StopRequest

GRACE = 5.0  # wall seconds per stop signal


class RunError(RuntimeError):
    """The run could not complete (the message says why)."""


class Children:
    """Named child processes, each logging to <log_dir>/<name>.log."""

    def __init__(self, env: dict[str, str], log_dir: Path, stop: StopRequest) -> None:
        self.env = env
        self.log_dir = log_dir
        self.stop_request = stop
        self.processes: dict[str, subprocess.Popen[bytes]] = {}

    def start(self, name: str, argv: list[str], niceness: int = 0) -> None:
        """Start a child; a positive niceness lets it yield the CPU to the lockstep pair."""
        log = (self.log_dir / f"{name}.log").open("wb")
        command = ["nice", "-n", str(niceness), *argv] if niceness else argv  # nice execs: same PID
        env = {**self.env, EXIT_WITH_PARENT: "1"}  # a killed orchestrator leaves no orphans
        self.processes[name] = subprocess.Popen(command, env=env, stdout=log, stderr=subprocess.STDOUT)

    def check(self, allow: frozenset[str] = frozenset(), stop_is_error: bool = True) -> None:
        """RunError on Ctrl-C (unless not `stop_is_error`), or when a child other than those in
        `allow` has exited."""
        if stop_is_error and self.stop_request.requested:
            raise RunError("interrupted (Ctrl-C): the nodes were stopped")
        for name, process in self.processes.items():
            if name not in allow and process.poll() is not None:
                raise RunError(f"{name} exited early (code {process.returncode}): {self.log_tail(name)}")

    def wait_for(
        self,
        condition: Callable[[], bool],
        what: str,
        deadline: float,
        poll: Callable[[], None] = lambda: time.sleep(0.02),
    ) -> None:
        """Wait until `condition()`; RunError when a child dies or the deadline (monotonic) passes."""
        while not condition():
            self.check()
            if time.monotonic() > deadline:
                raise RunError(f"{what} within the start-up timeout")
            poll()

    def stop(self, name: str) -> int | None:
        process = self.processes[name]
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
            if process.poll() is not None:
                break
            process.send_signal(sig)
            with contextlib.suppress(subprocess.TimeoutExpired):
                process.wait(GRACE)
        return process.poll()

    def stop_all(self) -> None:
        """Stop every child: each signal to all of them at once (reverse order of start), the
        next one to those still running after the grace period."""
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
            running = [p for p in reversed(self.processes.values()) if p.poll() is None]
            if not running:
                return
            for process in running:
                process.send_signal(sig)
            deadline = time.monotonic() + GRACE
            for process in running:
                with contextlib.suppress(subprocess.TimeoutExpired):
                    process.wait(max(0.0, deadline - time.monotonic()))

    def log_tail(self, name: str, lines: int = 5) -> str:
        text = (self.log_dir / f"{name}.log").read_text(errors="replace").strip().splitlines()
        return " | ".join(text[-lines:])
