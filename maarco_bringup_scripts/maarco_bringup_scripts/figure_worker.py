"""The figures of a run drawn in a child process (`plot.py --serve`), started when the run is over
(its memory never beside the nodes'): it imports matplotlib while the parent reads the run's
series, which it then gets from the parent (the bag is read once)."""

from __future__ import annotations

import contextlib
import json
import pickle
import subprocess
import sys
import threading
from pathlib import Path

from maarco_twin.scoring import RunSeries

Limits = tuple[float, float]  # (thrust_max, ballast_max) [N], as plot.Limits (not imported: matplotlib)


class FigureWorker:
    """One child that plots one bag."""

    def __init__(self) -> None:
        command = [sys.executable, "-m", "maarco_bringup_scripts.plot", "--serve"]
        self.process = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.PIPE)
        self.sender: threading.Thread | None = None

    def request(
        self, series: RunSeries, run: str, out_dir: Path, limits: Limits, surface_z: float | None = None
    ) -> None:
        """Plot the run's series (named `run`) into out_dir (limits: thrust_max, ballast_max [N];
        the water surface [m] in odom, None if the run had none)."""
        request = {"series": series, "run": run, "out": str(out_dir), "limits": limits, "surface_z": surface_z}
        self.sender = threading.Thread(target=self._send, args=(pickle.dumps(request),), name="figures", daemon=True)
        self.sender.start()

    def _send(self, request: bytes) -> None:
        """Write the request and close the pipe, from a thread: the child reads it once it has
        imported matplotlib, and a pipe holds 64 KB of the series' megabytes until then."""
        assert self.process.stdin is not None
        with contextlib.suppress(BrokenPipeError):  # the child has died: `result` says why
            try:
                self.process.stdin.write(request)
            finally:
                self.process.stdin.close()

    def result(self, timeout: float = 30.0) -> list[Path]:
        """The figures' paths; RuntimeError with the child's reason if it failed."""
        assert self.process.stdout is not None
        out = self.process.stdout.read().decode(errors="replace")  # until the child exits
        if self.sender is not None:
            self.sender.join()  # (done: the child has read its request, or died)
        self.process.wait(timeout)
        lines = out.strip().splitlines()
        answer = json.loads(lines[-1]) if lines else {"error": f"the figure process exited ({self.process.returncode})"}
        if "error" in answer:
            raise RuntimeError(answer["error"])
        return [Path(p) for p in answer["paths"]]
