"""Health statuses (`maarco_sim.health.Status`) as a diagnostic_msgs/DiagnosticArray on /diagnostics."""

from __future__ import annotations

from collections.abc import Sequence

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from maarco_ros.health_status import Status
from maarco_ros.ros_time import Stamp

LEVELS = {"OK": DiagnosticStatus.OK, "WARN": DiagnosticStatus.WARN, "ERROR": DiagnosticStatus.ERROR}
HARDWARE_ID = "maarco"


def diagnostic_array(stamp: Stamp, statuses: Sequence[Status]) -> DiagnosticArray:
    """One DiagnosticArray stamped in sim time."""
    array = DiagnosticArray()
    array.header.stamp.sec, array.header.stamp.nanosec = stamp
    for status in statuses:
        message = DiagnosticStatus(
            level=LEVELS[status.level], name=status.name, message=status.message, hardware_id=HARDWARE_ID
        )
        message.values = [KeyValue(key=key, value=value) for key, value in status.values]
        array.status.append(message)
    return array
