"""The parameters that more than one node's table declares, defined once (the tables add them
where they belong; maarco_sim.parameters, maarco_control.parameters)."""

from __future__ import annotations

from maarco_ros.parameter_table import ParameterSpec

RECORDER_WAIT_MAX = ParameterSpec(
    "recorder_wait_max",
    "double",
    10.0,
    "s",
    "wait_for_recorder: give up waiting after this long (wall), with a WARN naming the unmatched topics",
    minimum=0.0,
)
