"""The simulator's and the drives' health, as /diagnostics reports it (ROS-free): once per second
of sim time, a status per component with a level, a message and key values.

- `maarco: simulator`: the step rate and real-time factor over the last report interval, commands
  rejected, the mode; WARN while the command has timed out (thrust forced to zero).
- `maarco: drive left` / `maarco: drive right`: applied thrust and ballast, the ballast's fill, the
  steps in which the simulator clipped the command, the injected faults; WARN when it clipped in
  the interval, ERROR while a fault is injected (maarco_sim.faults).
"""

from __future__ import annotations

from maarco_ros.health_status import REPORT_PERIOD_NS, Level, Status
from maarco_sim.simulator import Simulator


class SimulatorHealth:
    """Counts steps and clipping between reports; `due` says when a report is wanted."""

    def __init__(self, sim: Simulator, mode: str, wall_now: float) -> None:
        self.sim, self.mode = sim, mode
        self.next_report_ns = sim.time_ns + REPORT_PERIOD_NS
        self.window_start = (wall_now, sim.time_ns)
        self.steps = 0
        self.clipped = [0, 0, 0, 0]

    def stepped(self) -> None:
        """After each step of the simulator."""
        self.steps += 1
        self.clipped = [n + flag for n, flag in zip(self.clipped, self.sim.saturated, strict=True)]

    def due(self) -> bool:
        return self.sim.time_ns >= self.next_report_ns

    def report(self, wall_now: float, paused: bool) -> list[Status]:
        """The statuses of the interval since the last report, which starts a new one."""
        sim = self.sim
        wall0, sim0 = self.window_start
        wall = max(wall_now - wall0, 1e-9)
        rtf = (sim.time_ns - sim0) * 1e-9 / wall
        step_rate = self.steps / wall
        level: Level
        if sim.timed_out:
            level, message = "WARN", "no valid drive command for cmd_timeout: thrust forced to zero, ballast held"
        else:
            level, message = "OK", "paused" if paused else "stepping"
        statuses = [
            Status(
                "maarco: simulator",
                level,
                message,
                (
                    ("sim time [s]", f"{sim.time_ns * 1e-9:.3f}"),
                    ("mode", self.mode),
                    ("step rate [1/s wall]", f"{step_rate:.1f}"),
                    ("real-time factor", f"{rtf:.2f}"),
                    ("rejected commands", str(sim.rejected_commands)),
                    ("command timed out", str(sim.timed_out).lower()),
                ),
            )
        ]
        for drive, side in enumerate(("left", "right")):
            thrust, ballast = drive, 2 + drive
            clipped = self.clipped[thrust] + self.clipped[ballast]
            applied_b = sim.applied[ballast]
            fill = sim.fills[drive]
            faults = sim.faults.describe(drive)
            if faults:
                level, message = "ERROR", "fault: " + ", ".join(faults)
            elif clipped:
                level, message = "WARN", f"command clipped to the limits in {clipped} steps"
            else:
                level, message = "OK", "within limits"
            statuses.append(
                Status(
                    f"maarco: drive {side}",
                    level,
                    message,
                    (
                        ("thrust applied [N]", f"{sim.applied[thrust]:.4f}"),
                        ("ballast applied [N]", f"{applied_b:.4f}"),
                        ("ballast fill [-]", f"{fill:.3f}"),
                        ("thrust clipped [steps]", str(self.clipped[thrust])),
                        ("ballast clipped [steps]", str(self.clipped[ballast])),
                        ("faults", ", ".join(faults) if faults else "none"),
                    ),
                )
            )
        self.next_report_ns += REPORT_PERIOD_NS * max(1, (sim.time_ns - self.next_report_ns) // REPORT_PERIOD_NS + 1)
        self.window_start = (wall_now, sim.time_ns)
        self.steps = 0
        self.clipped = [0, 0, 0, 0]
        return statuses
