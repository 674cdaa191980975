"""The twin's child processes: started with the run's environment, each in a process group of
its own, watched, and stopped in reverse order of start (SIGINT, then SIGTERM, then SIGKILL after a
grace period each, to the whole group; an escalation is said on the console).

    with Children(env, log_dir, stop, kept_logs=folder) as children:   # stopped, logs kept, on exit
        children.start("sim_node", [...])

Each child's output goes to <log_dir>/<name>.log and, for its WARN, ERROR and FATAL lines (every
line when verbose), to the console as they happen, prefixed with the child's name as ros2 launch
does: `[sim_node] [WARN] [...] [maarco.sim_node]: ...`.
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path
from types import TracebackType
from typing import IO

from maarco_ros.signals import EXIT_WITH_PARENT, StopRequest

GRACE = 5.0  # wall seconds per stop signal
CONSOLE_LEVELS = re.compile(r"^\[(WARN|ERROR|FATAL)\]")  # rcutils' console format: [LEVEL] [time] [name]: text
# The line that says why a child died: a Python exception's last line ("ValueError: ..."), else an
# rcutils ERROR or FATAL line.
EXCEPTION_LINE = re.compile(r"^(?:[A-Za-z_][\w.]*(?:Error|Exception|Exit|Interrupt|Warning)\b|\[(?:ERROR|FATAL)\])")
_CONSOLE_LOCK = threading.Lock()


def to_console(line: str) -> None:
    """One line to stderr, whole (the children's pumps write from threads)."""
    with _CONSOLE_LOCK:
        print(line, file=sys.stderr, flush=True)


class RunError(RuntimeError):
    """The run could not complete (the message says why)."""


class Children:
    """Named child processes, each logging to <log_dir>/<name>.log; their warnings and errors (every
    line with `verbose`) also go to `console`, unless it is None."""

    def __init__(
        self,
        env: dict[str, str],
        log_dir: Path,
        stop: StopRequest,
        console: Callable[[str], None] | None = to_console,
        verbose: bool = False,
        kept_logs: Path | None = None,
    ) -> None:
        """`kept_logs`: where the logs are copied when the block ends (and named in a failure's
        message)."""
        self.env = env
        self.log_dir = log_dir
        self.kept_logs = kept_logs
        self.stop_request = stop
        self.console = console
        self.verbose = verbose
        self.processes: dict[str, subprocess.Popen[bytes]] = {}
        self.interrupted: set[str] = set()  # sent SIGINT already: `stop_all` does not send it again
        self.pumps: list[threading.Thread] = []

    def __enter__(self) -> Children:
        return self

    def __exit__(
        self, kind: type[BaseException] | None, error: BaseException | None, trace: TracebackType | None
    ) -> None:
        """Every child stopped, and the logs copied to `kept_logs` if it was given."""
        self.stop_all()
        if self.kept_logs is not None:
            self.keep_logs(self.kept_logs)

    def start(self, name: str, argv: list[str]) -> None:
        """Start a child, in a process group of its own (the console's Ctrl-C reaches the
        orchestrator, which stops the children in order). Every child runs at the orchestrator's
        niceness (docs/runtime.md, Niceness)."""
        env = {**self.env, EXIT_WITH_PARENT: "1"}  # a killed orchestrator leaves no orphans
        process = subprocess.Popen(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, process_group=0)
        self.processes[name] = process
        assert process.stdout is not None
        log = (self.log_dir / f"{name}.log").open("wb")
        pump = threading.Thread(target=self._pump, args=(name, process.stdout, log), name=f"log-{name}", daemon=True)
        pump.start()
        self.pumps.append(pump)

    def _pump(self, name: str, stream: IO[bytes], log: IO[bytes]) -> None:
        """Copy a child's output to its log file, line by line, echoing what the console shows."""
        with log:
            for line in iter(stream.readline, b""):
                log.write(line)
                log.flush()
                text = line.decode(errors="replace").rstrip()
                if self.console is not None and (self.verbose or CONSOLE_LEVELS.match(text)):
                    self.console(f"[{name}] {text}")

    def check(self, allow: frozenset[str] = frozenset(), stop_is_error: bool = True) -> None:
        """RunError on Ctrl-C (unless not `stop_is_error`), or when a child other than those in
        `allow` has exited."""
        if stop_is_error and self.stop_request.requested:
            raise RunError("interrupted (Ctrl-C): the nodes were stopped")
        for name, process in self.processes.items():
            if name not in allow and process.poll() is not None:
                where = f" (full log: {self.kept_logs / f'{name}.log'})" if self.kept_logs is not None else ""
                raise RunError(f"{name} exited early (code {process.returncode}): {self.failure(name)}{where}")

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
                raise RunError(f"{what} within the start-up timeout; {self.last_lines()}")
            poll()

    def interrupt(self, *names: str) -> None:
        """SIGINT to these children (every one if none is named), which stop cleanly; `stop_all`
        waits for them and escalates if they have not."""
        for name in names or tuple(self.processes):
            self._signal(self.processes[name], signal.SIGINT)
            self.interrupted.add(name)

    def wait_exit(self, name: str, timeout: float = GRACE) -> None:
        """Wait up to `timeout` [s] for a child to exit (`stop_all` escalates if it has not)."""
        with contextlib.suppress(subprocess.TimeoutExpired):
            self.processes[name].wait(timeout)

    @staticmethod
    def _signal(process: subprocess.Popen[bytes], sig: signal.Signals) -> None:
        """`sig` to the child's process group, if it still runs."""
        if process.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(process.pid, sig)

    def stop_all(self) -> None:
        """Stop every child: each signal to all of them at once (reverse order of start; SIGINT
        only to those not interrupted yet: a second one would end a node's clean teardown), the
        next one to those still running after the grace period."""
        previous = None
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
            running = {n: p for n, p in reversed(self.processes.items()) if p.poll() is None}
            if not running:
                break
            if previous is not None and self.console is not None:
                self.console(
                    f"[maarco] {', '.join(running)} still running {GRACE:g} s after {previous.name}: {sig.name}"
                )
            for name, process in running.items():
                if sig != signal.SIGINT or name not in self.interrupted:
                    self._signal(process, sig)
            previous = sig
            deadline = time.monotonic() + GRACE
            for process in running.values():
                with contextlib.suppress(subprocess.TimeoutExpired):
                    process.wait(max(0.0, deadline - time.monotonic()))
        for pump in self.pumps:  # the children's last lines are in their logs and on the console
            pump.join(timeout=GRACE)

    def keep_logs(self, folder: Path) -> None:
        """Copy every child's log into `folder` (created)."""
        folder.mkdir(parents=True, exist_ok=True)
        for name in self.processes:
            shutil.copyfile(self.log_dir / f"{name}.log", folder / f"{name}.log")

    def last_lines(self) -> str:
        """Each child's last log line ("name: line; ..."), for an error that no child's exit explains."""
        return "; ".join(f"{name}: {(self._lines(name) or ['no output'])[-1]}" for name in self.processes)

    def _lines(self, name: str) -> list[str]:
        """A child's log lines, stripped, without blank lines and a traceback's markers."""
        lines = [line.strip() for line in (self.log_dir / f"{name}.log").read_text(errors="replace").splitlines()]
        return [line for line in lines if line and line.strip("^~ ")]

    def failure(self, name: str) -> str:
        """Why a child died, in one line: the last exception or ERROR line of its log, else its
        last line."""
        lines = self._lines(name)
        for line in reversed(lines):
            if EXCEPTION_LINE.match(line):
                return line
        return lines[-1] if lines else "no output"
