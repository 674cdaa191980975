"""ROS parameters of the vehicle model, declared the same way by every MAARCO node.

The keys are the fields of `maarco_sim.model.VehicleParams` plus `preset` (default | paper),
so one `--params-file` YAML (e.g. a `/**` section) configures the plant and the controller's
model alike.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from rclpy.node import Node

from maarco_sim.model import PRESETS, VehicleParams
from maarco_sim.model.params import ParameterError


def declare_vehicle_parameters(node: Node) -> VehicleParams:
    """Declare `preset` and the vehicle keys on `node` (defaults of the preset) and build the
    validated params."""
    preset = node.declare_parameter("preset", "default").value
    if preset not in PRESETS:
        raise ParameterError(f"preset: unknown preset {preset!r}; choose one of: {', '.join(PRESETS)}")
    base = VehicleParams.preset(preset)
    values: dict[str, Any] = {}
    for field in dataclasses.fields(VehicleParams):
        default = getattr(base, field.name)
        value = node.declare_parameter(field.name, list(default) if isinstance(default, tuple) else default).value
        values[field.name] = tuple(value) if isinstance(default, tuple) else value
    return base.replace(**values)


def to_ros_time(time_ns: int) -> tuple[int, int]:
    """(sec, nanosec) of a time in integer nanoseconds."""
    return time_ns // 1_000_000_000, time_ns % 1_000_000_000


def from_ros_time(sec: int, nanosec: int) -> int:
    """Integer nanoseconds of a builtin_interfaces/Time."""
    return sec * 1_000_000_000 + nanosec
