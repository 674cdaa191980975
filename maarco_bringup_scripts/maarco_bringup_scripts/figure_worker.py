"""The figures of a run drawn in a child process (`plot.py --serve`), started with the run so that
importing matplotlib overlaps the run's start-up instead of adding to the time the user waits."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

Limits = tuple[float, float]  # (thrust_max, ballast_max) [N], as plot.Limits (not imported: matplotlib)
FIGURE_NICENESS = 10  # it imports while the run starts; it must not slow the lockstep loop


class FigureWorker:
    """One child that plots one bag."""

    def __init__(self) -> None:
        command = ["nice", "-n", str(FIGURE_NICENESS), sys.executable, "-m", "maarco_bringup_scripts.plot", "--serve"]
        self.process = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)

    def request(self, bag: Path, out_dir: Path, limits: Limits) -> None:
        """Plot `bag` into out_dir (limits: thrust_max, ballast_max [N])."""
        assert self.process.stdin is not None
        self.process.stdin.write(json.dumps({"bag": str(bag), "out": str(out_dir), "limits": list(limits)}) + "\n")
        self.process.stdin.close()

    def result(self, timeout: float = 30.0) -> list[Path]:
        """The figures' paths; RuntimeError with the child's reason if it failed."""
        assert self.process.stdout is not None
        out = self.process.stdout.read()  # until the child exits
        self.process.wait(timeout)
        lines = out.strip().splitlines()
        answer = json.loads(lines[-1]) if lines else {"error": f"the figure process exited ({self.process.returncode})"}
        if "error" in answer:
            raise RuntimeError(answer["error"])
        return [Path(p) for p in answer["paths"]]

    def cancel(self) -> None:
        """No figures (the run failed): the child exits."""
        if self.process.poll() is None:
            self.process.communicate(input="", timeout=30)
