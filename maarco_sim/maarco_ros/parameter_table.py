"""Parameter tables: one per node, each entry with its name, type, default, unit, range and
description (in the manner of generate_parameter_library), and the `--params-file` YAML they load.

ROS-free: the nodes declare from a table (`maarco_ros.parameters`), and headless runs, the ROS-free
closed loop and `maarco-model` read the same table, so a default is written once. `coerce` is the one
check of a value: an integer is accepted where a float is expected, and anything else out of type
or range is a `ParameterError` that names the parameter.
"""

from __future__ import annotations

import dataclasses
import difflib
import json
import math
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any, Literal

import yaml

Kind = Literal["double", "integer", "bool", "string", "double_array"]

# Keys every ROS 2 node accepts besides its own (rclpy declares them itself).
STANDARD_ROS_KEYS = frozenset({"use_sim_time", "start_type_description_service"})
STANDARD_ROS_PREFIXES = ("qos_overrides.",)


class ParameterError(ValueError):
    """A parameter is unknown, of the wrong type or out of range (the message names it)."""


@dataclasses.dataclass(frozen=True)
class ParameterSpec:
    """One parameter of a node: name, kind, default, unit, allowed range and what it does."""

    name: str
    kind: Kind
    default: Any
    unit: str  # SI unit, "-" for dimensionless, "" for none (bool, string)
    description: str
    minimum: float | None = None  # inclusive unless minimum_exclusive
    maximum: float | None = None  # inclusive
    minimum_exclusive: bool = False
    choices: tuple[str, ...] = ()  # for strings
    length: int | None = None  # for arrays
    runtime: bool = False  # may be changed while the node runs (else read at start-up)
    optional: bool = False  # may be left unset (None, the default then): "derived" where it is

    def __post_init__(self) -> None:
        if self.default is None and not self.optional:
            raise ValueError(f"{self.name}: only an optional parameter may default to None")
        object.__setattr__(self, "default", self.coerce(self.default))

    def coerce(self, value: Any) -> Any:
        """The value in this parameter's type (int accepted for float, a list for an array; None
        for an optional one left unset), or ParameterError naming the parameter and the rule it
        breaks."""
        if value is None and self.optional:
            return None
        if self.kind == "double":
            return self._number(value)
        if self.kind == "double_array":
            if isinstance(value, str | bytes) or not isinstance(value, Sequence):
                raise ParameterError(f"{self.name}: expected a list of {self.length or 'some'} numbers, got {value!r}")
            values = tuple(self._number(v) for v in value)
            if self.length is not None and len(values) != self.length:
                raise ParameterError(f"{self.name}: expected {self.length} values, got {len(values)}")
            return values
        if self.kind == "integer":
            if isinstance(value, bool) or not isinstance(value, int):
                raise ParameterError(f"{self.name}: expected an integer, got {value!r}")
            self._check_range(value)
            return value
        if self.kind == "bool":
            if not isinstance(value, bool):
                raise ParameterError(f"{self.name}: expected true or false, got {value!r}")
            return value
        if not isinstance(value, str):
            raise ParameterError(f"{self.name}: expected a string, got {value!r}")
        if self.choices and value not in self.choices:
            raise ParameterError(f"{self.name}: {value!r} is invalid; choose one of: {', '.join(self.choices)}")
        return value

    def _number(self, value: Any) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ParameterError(f"{self.name}: expected a number, got {value!r}")
        number = float(value)
        if not math.isfinite(number):
            raise ParameterError(f"{self.name}: {value!r} is invalid; it must be finite")
        self._check_range(number)
        return number

    def _check_range(self, value: float) -> None:
        low_ok = self.minimum is None or (value > self.minimum if self.minimum_exclusive else value >= self.minimum)
        high_ok = self.maximum is None or value <= self.maximum
        if not (low_ok and high_ok):
            raise ParameterError(f"{self.name}: {value!r} is invalid; it must be {self.range_text()}")

    def range_text(self) -> str:
        """The allowed values in words, e.g. '> 0', 'in [0, 1]', 'one of: a, b'."""
        if self.choices:
            return "one of: " + ", ".join(self.choices)
        if self.kind == "bool":
            return "true or false"
        low = None if self.minimum is None else f"{'>' if self.minimum_exclusive else '>='} {self.minimum:g}"
        high = None if self.maximum is None else f"<= {self.maximum:g}"
        each = "each " if self.kind == "double_array" else ""
        if low and high:
            return f"{each}{low} and {high}"
        return f"{each}{low or high}" if (low or high) else "any"


class ParameterTable:
    """The parameters of one node, in declaration order.

    With `presets`, the parameter PRESET_KEY (a string) names a preset: a set of changed defaults
    for the parameters after it, which any value given for them overrides in turn.
    """

    PRESET_KEY = "preset"

    def __init__(
        self, node: str, specs: Sequence[ParameterSpec], presets: Mapping[str, Mapping[str, Any]] | None = None
    ) -> None:
        self.node = node
        self.presets: Mapping[str, Mapping[str, Any]] = presets or {}
        self.specs: dict[str, ParameterSpec] = {}
        for spec in specs:
            if spec.name in self.specs:
                raise ValueError(f"{node}: parameter {spec.name} listed twice")
            self.specs[spec.name] = spec

    def __iter__(self) -> Iterator[ParameterSpec]:
        return iter(self.specs.values())

    def __contains__(self, name: object) -> bool:
        return name in self.specs

    def __getitem__(self, name: str) -> ParameterSpec:
        return self.specs[name]

    def default(self, name: str) -> Any:
        return self.specs[name].default

    def defaults(self, preset: str | None = None) -> dict[str, Any]:
        """The defaults, those of `preset` where it changes them."""
        values = {spec.name: spec.default for spec in self}
        if preset is not None and self.presets:
            values[self.PRESET_KEY] = self.specs[self.PRESET_KEY].coerce(preset)
            values.update({name: self.specs[name].coerce(v) for name, v in self.presets[preset].items()})
        return values

    def resolve(self, values: Mapping[str, Any]) -> dict[str, Any]:
        """Every parameter of the table: the defaults (of the preset given, if any) overlaid with
        `values` (checked; keys the table does not know are left out, see `unknown`)."""
        resolved = self.defaults(values.get(self.PRESET_KEY) if self.presets else None)
        for name, value in values.items():
            if name in self.specs:
                resolved[name] = self.specs[name].coerce(value)
        return resolved

    def typed(self, values: Mapping[str, Any]) -> dict[str, Any]:
        """`values` as a params file must give them to rcl: each known one in its declared type (an
        integer written as a float where a double is declared, arrays as lists of one type: rcl
        refuses `[10, 10.5]`); ParameterError for a bad value. Unknown keys pass unchanged."""
        typed = {}
        for name, value in values.items():
            coerced = self.specs[name].coerce(value) if name in self.specs else value
            typed[name] = list(coerced) if isinstance(coerced, tuple) else coerced
        return typed

    def unknown(self, keys: Iterator[str] | Sequence[str] | set[str]) -> list[str]:
        """The keys that are neither in this table nor standard ROS node parameters."""
        return [
            key
            for key in keys
            if key not in self.specs and key not in STANDARD_ROS_KEYS and not key.startswith(STANDARD_ROS_PREFIXES)
        ]

    def suggestion(self, key: str) -> str:
        """' (did you mean X?)' for a misspelt key, else ''."""
        close = difflib.get_close_matches(key, list(self.specs), n=1)
        return f" (did you mean {close[0]}?)" if close else ""

    def markdown(self) -> str:
        """The table as Markdown: name, type, default, unit, range, description."""
        rows = [
            f"### `{self.node}`",
            "",
            "| name | type | default | unit | range | description |",
            "|---|---|---|---|---|---|",
        ]
        for spec in self:
            default = "unset" if spec.default is None else yaml_value(spec.default)
            note = "; settable at run time" if spec.runtime else ""
            cells = [f"`{spec.name}`", spec.kind, f"`{default}`", spec.unit, spec.range_text(), spec.description + note]
            rows.append("| " + " | ".join(cell.replace("|", "\\|") for cell in cells) + " |")
        return "\n".join(rows) + "\n"


def yaml_value(value: Any) -> str:
    """A parameter value as a params file writes it (true/false, [a, b])."""
    if isinstance(value, tuple):
        return "[" + ", ".join(yaml_value(v) for v in value) + "]"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        text = repr(value)  # YAML 1.1 (and ROS) read 5e-05 as a string: it needs the "."
        mantissa, _, exponent = text.partition("e")
        return f"{mantissa}.0e{exponent}" if exponent and "." not in mantissa else text
    if isinstance(value, str):
        return json.dumps(value)  # quoted: an empty or a JSON string stays a string
    return f"{value}"


# --- --params-file YAML ------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class Section:
    """One `<node>: ros__parameters: {...}` section of a params file, flattened with dots."""

    key: str  # as written, e.g. "/**", "/**/sim_node", "/maarco/sim_node"
    parameters: dict[str, Any]

    @property
    def node_name(self) -> str:
        """The last name component: "**" for a wildcard section, else the node's name."""
        return self.key.strip("/").rsplit("/", 1)[-1]

    @property
    def is_wildcard(self) -> bool:
        return self.node_name == "**"


class _ParamsFileDumper(yaml.SafeDumper):  # type: ignore[misc]
    """rcl's params-file parser refuses YAML aliases: every value is written out in full."""

    def ignore_aliases(self, data: Any) -> bool:
        return True


_ParamsFileDumper.add_representer(
    list, lambda dumper, data: dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=True)
)  # arrays on one line, as ROS params files write them


def dump_params_file(document: Mapping[str, Any]) -> str:
    """A `--params-file` YAML ({section: {"ros__parameters": {...}}}) as rcl reads it."""
    return str(yaml.dump(dict(document), Dumper=_ParamsFileDumper, sort_keys=False, default_flow_style=False))


def read_sections(path: str | Path) -> list[Section]:
    """The sections of a ROS 2 `--params-file` YAML; ParameterError (with the reason) when the
    file cannot be read or is not of that form."""
    try:
        document = yaml.safe_load(Path(path).read_text())
    except OSError as error:
        raise ParameterError(f"cannot read parameter file {path}: {error.strerror or error}") from None
    except yaml.YAMLError as error:
        raise ParameterError(f"parameter file {path} is not valid YAML: {error}") from None
    if not isinstance(document, dict):
        raise ParameterError(f"parameter file {path}: expected a mapping of node names to ros__parameters")
    sections = []
    for key, section in document.items():
        if not isinstance(section, dict) or not isinstance(section.get("ros__parameters"), dict):
            raise ParameterError(f"parameter file {path}: section {key!r} has no ros__parameters mapping")
        sections.append(Section(str(key), _flatten(section["ros__parameters"])))
    return sections


def node_values(sections: Sequence[Section], node_name: str | None) -> dict[str, Any]:
    """The flat parameters one node gets: the wildcard sections, then the node's own (matched on
    the last name component, so `/maarco/sim_node`, `/**/sim_node` and `sim_node` all match),
    which win, as in ROS."""
    merged: dict[str, Any] = {}
    wanted = node_name.rsplit("/", 1)[-1] if node_name else None
    for section in sorted(sections, key=lambda s: not s.is_wildcard):
        if section.is_wildcard or (wanted is not None and section.node_name == wanted):
            merged.update(section.parameters)
    return merged


def load_ros_parameters(path: str | Path, node_name: str | None = None) -> dict[str, Any]:
    """The flat `ros__parameters` of a `--params-file` YAML for one node (see `node_values`)."""
    return node_values(read_sections(path), node_name)


def unknown_keys(sections: Sequence[Section], tables: Sequence[ParameterTable], path: str | Path) -> list[str]:
    """Warnings for what no MAARCO node would read: a section for another node, a key of a
    node's section that its table does not know, a key of a wildcard section that no table knows."""
    by_node = {table.node: table for table in tables}
    warnings = []
    for section in sections:
        if section.is_wildcard:
            for key in section.parameters:
                if all(table.unknown([key]) for table in tables):
                    hints = [table.suggestion(key) for table in tables]
                    warnings.append(
                        f"{path}: section {section.key!r}: no MAARCO node has a parameter {key!r}"
                        f"{next((h for h in hints if h), '')}"
                    )
            continue
        table = by_node.get(section.node_name)
        if table is None:
            warnings.append(f"{path}: section {section.key!r} names no MAARCO node (known: {', '.join(by_node)})")
            continue
        for key in table.unknown(list(section.parameters)):
            warnings.append(
                f"{path}: section {section.key!r}: {table.node} has no parameter {key!r}{table.suggestion(key)}"
            )
    return warnings


def _flatten(values: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    flat: dict[str, Any] = {}
    for key, value in values.items():
        if isinstance(value, Mapping):
            flat.update(_flatten(value, f"{prefix}{key}."))
        else:
            flat[f"{prefix}{key}"] = value
    return flat
