"""A component's health as /diagnostics reports it (ROS-free): what maarco_sim.health and
maarco_control.health produce and maarco_ros.diagnostics turns into diagnostic_msgs."""

from __future__ import annotations

import dataclasses
from typing import Literal

Level = Literal["OK", "WARN", "ERROR"]
REPORT_PERIOD_NS = 1_000_000_000  # sim time between reports [ns]


@dataclasses.dataclass(frozen=True)
class Status:
    """One component's health (what a diagnostic_msgs/DiagnosticStatus carries)."""

    name: str
    level: Level
    message: str
    values: tuple[tuple[str, str], ...]
