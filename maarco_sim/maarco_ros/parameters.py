"""A node's parameters, declared from its table (`maarco_ros.parameter_table`).

Each parameter gets a ParameterDescriptor with its description, unit, range and whether it may
change at run time, so `ros2 param describe` shows the table. Values are checked by the table's
`coerce`, at start-up and on every set: an integer is accepted where a float is expected (rclpy
would refuse `thrust_max: 5` for a float), a value out of range is refused with the table's reason,
a parameter read only at start-up refuses changes, and an optional one (a coefficient override)
is declared unset unless a params file sets it. Keys of the node's own sections in its
`--params-file` files that the table does not know are logged as warnings that name them.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter

from maarco_ros.parameter_table import ParameterError, ParameterSpec, ParameterTable, read_sections

_FLOAT_LIMIT = sys.float_info.max
_INT_LIMIT = 2**63 - 1


def descriptor(spec: ParameterSpec) -> ParameterDescriptor:
    """The ROS descriptor of one table entry (dynamically typed: `coerce` is the type check)."""
    unit = f" [{spec.unit}]" if spec.unit else ""
    result = ParameterDescriptor(
        description=f"{spec.description}{unit}",
        additional_constraints=f"{spec.range_text()}; "
        + ("settable at run time" if spec.runtime else "read at start-up"),
        dynamic_typing=True,
    )
    low = spec.minimum
    high = spec.maximum
    if spec.kind == "double" and (low is not None or high is not None):
        result.floating_point_range = [
            FloatingPointRange(
                from_value=-_FLOAT_LIMIT if low is None else low,
                to_value=_FLOAT_LIMIT if high is None else high,
                step=0.0,
            )
        ]
    if spec.kind == "integer" and (low is not None or high is not None):
        result.integer_range = [
            IntegerRange(
                from_value=-_INT_LIMIT if low is None else int(low),
                to_value=_INT_LIMIT if high is None else int(high),
                step=0,
            )
        ]
    return result


def _ros_value(value: Any) -> Any:
    return list(value) if isinstance(value, tuple) else value


def _floats(value: Any) -> bool:
    """A float, or a sequence of floats only (as rclpy types DOUBLE and DOUBLE_ARRAY)."""
    if isinstance(value, float):
        return True
    return not isinstance(value, str | bytes | int) and all(isinstance(v, float) for v in value)


class DeclaredParameters:
    """The table's parameters declared on `node`; `values` holds the checked values (tuples for
    arrays). `on_change[name]` is called with the new value of a run-time parameter once set."""

    def __init__(self, node: Node, table: ParameterTable, ros_args: list[str]) -> None:
        self.node = node
        self.table = table
        self.on_change: dict[str, Callable[[Any], None]] = {}
        self._declaring = True
        node.add_on_set_parameters_callback(self._check)
        node.add_post_set_parameters_callback(self._changed)
        self.values: dict[str, Any] = {}
        defaults = table.defaults()
        for spec in table:
            value = node.declare_parameter(spec.name, _ros_value(defaults[spec.name]), descriptor(spec)).value
            if spec.name == table.PRESET_KEY and table.presets:  # the preset's defaults for what follows
                defaults = table.defaults(spec.coerce(value))
            self.values[spec.name] = coerced = spec.coerce(value)
            if value is not None and spec.kind in ("double", "double_array") and not _floats(value):
                # an integer given for a float: store it as the float it is
                node.set_parameters([Parameter(spec.name, value=_ros_value(coerced))])
        self._declaring = False
        for warning in unknown_node_keys(node.get_name(), table, ros_args):
            node.get_logger().warn(warning)

    def _check(self, parameters: list[Parameter]) -> SetParametersResult:
        for parameter in parameters:
            spec = self.table.specs.get(parameter.name)
            if spec is None:
                continue
            if not self._declaring and not spec.runtime:
                return SetParametersResult(
                    successful=False, reason=f"{spec.name} is read at start-up only; restart the node to change it"
                )
            try:
                spec.coerce(parameter.value)
            except ParameterError as error:
                return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    def _changed(self, parameters: list[Parameter]) -> None:
        if self._declaring:
            return
        for parameter in parameters:
            spec = self.table.specs.get(parameter.name)
            if spec is None:
                continue
            self.values[spec.name] = value = spec.coerce(parameter.value)
            if spec.name in self.on_change:
                self.on_change[spec.name](value)


def params_files(ros_args: list[str]) -> list[str]:
    """The `--params-file` paths among a process's ROS arguments."""
    files = []
    inside = False
    for k, arg in enumerate(ros_args):
        if arg == "--ros-args":
            inside = True
        elif arg == "--":
            inside = False
        elif inside and arg == "--params-file" and k + 1 < len(ros_args):
            files.append(ros_args[k + 1])
    return files


def unknown_node_keys(node_name: str, table: ParameterTable, ros_args: list[str]) -> list[str]:
    """Warnings for keys in the sections for this node (not the wildcard ones, which other nodes
    share) of its params files that its table does not know."""
    warnings = []
    for path in params_files(ros_args):
        try:
            sections = read_sections(path)
        except ParameterError:
            continue  # rcl has parsed it already; its own error wins
        for section in sections:
            if section.is_wildcard or section.node_name != node_name:
                continue
            for key in table.unknown(list(section.parameters)):
                warnings.append(
                    f"{path}: section {section.key!r}: unknown parameter {key!r} ignored{table.suggestion(key)}"
                )
    return warnings
