"""A run's processes once it is prepared: start the nodes and the recorder, follow the recorder
through the files it writes, stop them. It imports neither rclpy nor numpy, so that `maarco run`,
which prepares a run with the model, the scenarios and the parameter tables (numpy: 15 MB), can
shed them for the run itself: it execs `python -m maarco_bringup_scripts.supervised_run HANDOVER`,
which runs the plan and then prints the report (docs/runtime.md, "The run's own process").

    plan = orchestrator.plan_run(config, params, env, work)   # the children's command lines
    timing = supervise(plan, stop, launch)                    # in-process (orchestrator.run)
"""

from __future__ import annotations

import dataclasses
import json
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple, NoReturn

from maarco_bringup_scripts.processes import Children, RunError
from maarco_ros.signals import StopRequest

READY_FILE = "recorder.ready"  # the recorder writes there once it has matched every publisher
STARTED_FILE = "recorder.started"  # ... when the first /clock came (the simulator resumed)
REACHED_FILE = "recorder.reached"  # ... when the run's last step is in the bag
STARTUP_TIMEOUT = 60.0  # wall [s], from when the children start (the real vehicle's kernels are ready)


@dataclasses.dataclass
class RunPlan:
    """What a prepared run starts: each child's command line, in the order they start (the
    recorder last), with the run's environment; `work` holds the params file, the recorder's files
    and the logs (copied to `kept_logs`)."""

    env: dict[str, str]
    work: Path
    children: list[tuple[str, list[str]]]
    kept_logs: Path | None = None
    verbose: bool = False
    scenario: bool = True  # a run, which ends once the recorder has its last step (else `maarco up`)
    bag: Path | None = None

    def to_json(self) -> str:
        values = dataclasses.asdict(self)
        for key in ("work", "kept_logs", "bag"):
            values[key] = None if values[key] is None else str(values[key])
        return json.dumps(values)

    @classmethod
    def from_json(cls, text: str) -> RunPlan:
        values = json.loads(text)
        for key in ("work", "kept_logs", "bag"):
            values[key] = None if values[key] is None else Path(values[key])
        values["children"] = [(name, argv) for name, argv in values["children"]]
        return cls(**values)


class Timing(NamedTuple):
    startup_s: float  # wall time from the launch to the first sim step [s]
    loop_s: float  # wall time of the scenario loop, from the first step until the last is recorded [s]


def start(children: Children, plan: RunPlan) -> float:
    """Start every child of the plan, all at once (processes that join a ROS graph together discover
    each other within about 0.1 s); with a recorder, wait until it has matched the nodes'
    publishers. Returns the start-up's deadline (monotonic [s])."""
    deadline = time.monotonic() + STARTUP_TIMEOUT
    for name, argv in plan.children:
        children.start(name, argv)
    if "recorder" in children.processes:
        ready = plan.work / READY_FILE
        what = "the recorder did not match the nodes' publishers"
        children.wait_for(
            ready.exists, what + (" (nor the controller the reference)" if plan.scenario else ""), deadline
        )
    return deadline


def supervise(
    plan: RunPlan, stop: StopRequest, launch: float, while_stopping: Callable[[], None] | None = None
) -> Timing:
    """Run a scenario's plan: start the children, wait for the first step, then for the recorder to
    have the last one (it ends by itself); then stop them. `while_stopping` is called once the bag
    is complete, the nodes told to stop and the controller gone, before the simulator's teardown is
    waited for. RunError when a child dies, the start-up times out or Ctrl-C came."""
    with Children(plan.env, plan.work, stop, verbose=plan.verbose, kept_logs=plan.kept_logs) as children:
        deadline = start(children, plan)
        started = plan.work / STARTED_FILE
        children.wait_for(started.exists, "the simulation did not start", deadline)
        recorder = children.processes["recorder"]
        reached = plan.work / REACHED_FILE  # when the last step was in the bag
        finished = frozenset({"recorder"})
        while recorder.poll() is None:  # it ends by itself once the last step is in the bag
            time.sleep(0.02)
            if reached.exists() and "controller_node" not in finished:
                # Its last command and status are in the bag: stop it before it warns that odometry stopped.
                children.interrupt("controller_node")
                finished |= {"controller_node"}
            children.check(allow=finished)
        if recorder.returncode != 0:
            raise RunError(f"the recorder failed (code {recorder.returncode}): {children.failure('recorder')}")
        first_step = _monotonic_in(started)
        end = _monotonic_in(reached) if reached.exists() else time.monotonic()
        if while_stopping is not None:
            children.interrupt()
            children.wait_exit("controller_node")
            while_stopping()
    if plan.bag is not None and not plan.bag.exists():
        where = f" (full log: {plan.kept_logs / 'recorder.log'})" if plan.kept_logs is not None else ""
        raise RunError(f"the recorder wrote no bag: {children.failure('recorder')}{where}")
    return Timing(startup_s=first_step - launch, loop_s=end - first_step)


def _monotonic_in(file: Path) -> float:
    """The time.monotonic() [s] the recorder wrote into `file` (the clock is the machine's, shared)."""
    return float(file.read_text())


@dataclasses.dataclass
class ExecutedRun:
    """What `maarco run` hands over through its exec (a JSON file in the run's folder): the plan,
    when it was launched (monotonic [s]), the file descriptor of the socket that holds its ROS
    domain, and the pickled report context that `cli.run.report` reads once the nodes have gone."""

    plan: RunPlan
    launch: float
    domain_socket: int
    report: Path


def exec_supervisor(handover: ExecutedRun, handover_file: Path) -> NoReturn:
    """Replace this process by `python -m maarco_bringup_scripts.supervised_run handover_file` (the
    same process id: a parent, Ctrl-C and the children's parent-death signal see no difference)."""
    values = {
        "plan": handover.plan.to_json(),
        "launch": handover.launch,
        "domain_socket": handover.domain_socket,
        "report": str(handover.report),
    }
    handover_file.write_text(json.dumps(values))
    os.set_inheritable(handover.domain_socket, True)
    sys.stdout.flush()
    sys.stderr.flush()
    os.execv(sys.executable, [sys.executable, "-m", "maarco_bringup_scripts.supervised_run", str(handover_file)])
