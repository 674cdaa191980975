"""The process `maarco run` execs into once it has prepared a run through the nodes
(orchestrator.exec_run): it runs the plan (supervisor.supervise) with no numpy beside the nodes,
then imports the report's modules and reports (cli.run.report); at the end it removes the run's
folder and releases its ROS domain.

    python -m maarco_bringup_scripts.supervised_run HANDOVER.json
"""

from __future__ import annotations

import json
import shutil
import socket
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from maarco_bringup_scripts.processes import RunError
from maarco_bringup_scripts.supervisor import ExecutedRun, RunPlan, supervise
from maarco_ros.signals import StopRequest

if TYPE_CHECKING:
    from maarco_bringup_scripts.cli.run import RunReport, Started

EXIT_INTERRUPTED = 2  # the CLI's exit code for Ctrl-C (cli.common.EXIT_USAGE: that module imports numpy)


def main(argv: list[str]) -> int:
    """The exec'd half of `maarco run`: the plan's run, then the report (cli.run.report, which
    imports the scoring and starts the figures only now); the run's folder is removed and its
    domain released at the end."""
    values = json.loads(Path(argv[0]).read_text())
    handover = ExecutedRun(
        RunPlan.from_json(values["plan"]), values["launch"], values["domain_socket"], Path(values["report"])
    )
    domain = socket.socket(fileno=handover.domain_socket)
    bag = handover.plan.bag
    assert bag is not None  # (exec_run: a run has one)
    stop = StopRequest()
    reported: list[tuple[RunReport, Started]] = []

    def start_report() -> None:  # the controller and the recorder have gone: the report's imports now
        from maarco_bringup_scripts.cli.run import load_report, start_report

        context = load_report(handover.report)
        reported.append((context, start_report(context)))

    try:
        try:
            with stop.catching():
                timing = supervise(handover.plan, stop, handover.launch, start_report)
        except RunError as error:
            from maarco_bringup_scripts.cli.run import run_failed

            return run_failed(bag, error)
        from maarco_bringup_scripts.cli.run import report

        context, started = reported[0]
        return report(context, timing, started)
    except KeyboardInterrupt:  # Ctrl-C after the run, in the report: as the CLI says it
        print("maarco run: interrupted (Ctrl-C)", file=sys.stderr)
        return EXIT_INTERRUPTED
    finally:
        domain.close()
        shutil.rmtree(handover.plan.work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
