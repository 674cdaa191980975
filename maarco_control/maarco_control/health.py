"""The controller's health, as /diagnostics reports it (ROS-free), once per second of sim time:

`maarco: controller`: what it follows (a Path, a goal's plan, cmd_vel, cmd_wrench or nothing), the tracking errors, and
the steps with a singular allocation or a saturated drive, and on the ground the land law's mode (and whether it
found that the ground cannot turn the hull); WARN when the position error exceeds
`position_error_warn` or the allocation was singular in the interval.
"""

from __future__ import annotations

import math

from maarco_control.land_law import LandMode
from maarco_control.tracker import ControlStep, Mode, Tracker
from maarco_control.velocity_reference import VelocityReference
from maarco_ros.health_status import REPORT_PERIOD_NS, Status


class ControllerHealth:
    """Watches the control cycles; `update` returns the status when one is due."""

    def __init__(self, tracker: Tracker, position_error_warn: float) -> None:
        self.tracker = tracker
        self.position_error_warn = position_error_warn  # [m]
        self.next_report_ns: int | None = None
        self.worst_error = 0.0
        self.singular = 0
        self.saturated = 0

    def state(self, step: ControlStep) -> str:
        """What the controller is doing, in words."""
        reference = self.tracker.reference
        if step.mode == Mode.HOLD:
            return "holding station" if step.has_reference else "no input yet: holding station"
        if step.mode == Mode.WRENCH:
            return "allocating cmd_wrench (tracking law bypassed)"
        if step.mode == Mode.OPEN_LOOP:
            schedule = self.tracker.schedule
            done = schedule is not None and step.time - (self.tracker.schedule_start or 0.0) > schedule.duration
            return (
                "input schedule finished: holding its last commands"
                if done
                else "playing the input schedule (open loop)"
            )
        if isinstance(reference, VelocityReference):
            return "following cmd_vel" if reference.active else "cmd_vel timed out: holding the reached pose"
        source = "goal_pose plan" if step.mode == Mode.GOAL else "reference Path"
        if reference is not None and step.time > reference.end_time:
            return f"{source} finished: holding its last pose"
        return f"tracking the {source}"

    def land_state(self, step: ControlStep) -> str | None:
        """The land law's mode in words while it drives, else None."""
        land = self.tracker.land
        if step.land is None or land is None:
            return None
        if step.land_mode == LandMode.CRAB and land.cannot_turn:
            return "crab: this ground rolls the drums instead of turning the hull (no turn on the spot)"
        return "steer" if step.land_mode == LandMode.STEER else "crab"

    def update(self, time_ns: int, step: ControlStep) -> Status | None:
        """After each control cycle at time_ns; the status of the last second when one is due."""
        error = math.hypot(*step.law.error[:3].tolist())
        self.worst_error = max(self.worst_error, error)
        self.singular += step.allocation.singular
        self.saturated += any(step.allocation.saturated)
        if self.next_report_ns is None:
            self.next_report_ns = time_ns + REPORT_PERIOD_NS
        if time_ns < self.next_report_ns:
            return None
        state = self.state(step)
        problems = []
        if self.worst_error > self.position_error_warn:
            problems.append(f"position error {self.worst_error:.3g} m over {self.position_error_warn:g} m")
        if self.singular:
            problems.append(f"allocation singular in {self.singular} steps (on its side or nose)")
        values = [
            ("reference", state),
            ("position error [m]", f"{error:.3e}"),
            ("worst position error [m]", f"{self.worst_error:.3e}"),
            ("heading error [rad]", f"{float(step.law.error[5]):.3e}"),
            ("allocation singular [steps]", str(self.singular)),
            ("saturated [steps]", str(self.saturated)),
        ]
        land = self.land_state(step)
        if land is not None:
            values.append(("land law", land))
        status = Status(
            "maarco: controller",
            "WARN" if problems else "OK",
            "; ".join(problems) if problems else state,
            tuple(values),
        )
        self.next_report_ns += REPORT_PERIOD_NS * max(1, (time_ns - self.next_report_ns) // REPORT_PERIOD_NS + 1)
        self.worst_error, self.singular, self.saturated = 0.0, 0, 0
        return status
