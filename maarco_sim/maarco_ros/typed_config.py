"""A node's typed config generated from its parameter table, as generate_parameter_library's
`get_params()` struct is generated from its YAML.

`config_source` writes the Python source of a frozen dataclass with one typed field per parameter
(its unit, range and description in the field's docstring), `from_values` (a params file's flat
values, resolved and checked by the table) and `values` (back to them). The vehicle's parameters,
which every node reads, are one field of the vehicle's own type. tools/generate_configs.py writes
the modules; test/unit/test_configs.py fails when one is out of date with its table.
"""

from __future__ import annotations

import dataclasses
import textwrap

from maarco_ros.parameter_table import ParameterSpec, ParameterTable

_TYPES = {"double": "float", "integer": "int", "bool": "bool", "string": "str"}


@dataclasses.dataclass(frozen=True)
class NestedGroup:
    """Parameters of the table that the config holds as one field of another frozen type."""

    field: str  # the config's field, e.g. "vehicle"
    type_name: str  # e.g. "VehicleParams"
    table: ParameterTable  # its parameters (those of `table` that are also in the node's table)
    import_line: str  # e.g. "from maarco_sim.model.params import VehicleParams"
    description: str  # the type reads the flat values with `from_mapping` and gives them with `as_mapping`


def _annotation(spec: ParameterSpec) -> str:
    if spec.kind == "double_array":
        kind = "tuple[float, ...]"  # its length is checked (the docstring gives it)
    elif spec.choices:
        kind = "Literal[" + ", ".join(repr(c) for c in spec.choices) + "]"
    else:
        kind = _TYPES[spec.kind]
    return f"{kind} | None" if spec.optional else kind


def _doc(spec: ParameterSpec) -> str:
    unit = f"[{spec.unit}] " if spec.unit else ""
    if spec.length is not None:
        unit = f"{spec.length} values, {unit}"
    rule = spec.range_text()
    rule = "" if rule in ("any", "true or false") or spec.choices else f" ({rule})"
    runtime = "; settable at run time" if spec.runtime and "run time" not in spec.description else ""
    return f"{unit}{spec.description}{rule}{runtime}".replace('"""', "'''").replace("\\", "\\\\")


def _docstring(text: str) -> list[str]:
    """A field's docstring lines, wrapped to the line length."""
    wrapped = textwrap.wrap(text, 108)
    wrapped[0] = '"""' + wrapped[0]
    wrapped[-1] += '"""'
    return ["    " + line for line in wrapped]


def config_source(
    table: ParameterTable, class_name: str, table_import: str, table_name: str, nested: NestedGroup, summary: str
) -> str:
    """The module source of `class_name`: `nested.field`, then one field per parameter of `table`
    that is not in `nested.table` (the preset, if any, first)."""
    own = [spec for spec in table if spec.name not in nested.table or spec.name == ParameterTable.PRESET_KEY]
    lines = [
        f'"""{summary}',
        "",
        f"Generated from {table_name} by tools/generate_configs.py: edit the table, then run",
        '`make configs`. Do not edit by hand."""',
        "",
        "from __future__ import annotations",
        "",
        "import dataclasses",
        "from collections.abc import Mapping",
        "from typing import Any, Literal",
        "",
        nested.import_line,
        table_import,
        "",
        "",
        "@dataclasses.dataclass(frozen=True)",
        f"class {class_name}:",
        f'    """{table.node}\'s parameters, typed and checked (docs/parameters.md)."""',
        "",
    ]
    for spec in own:
        if spec.name == ParameterTable.PRESET_KEY:
            lines += [f"    {spec.name}: {_annotation(spec)} = {spec.default!r}", *_docstring(_doc(spec)),
                      f"    {nested.field}: {nested.type_name} = dataclasses.field(default_factory={nested.type_name})",
                      *_docstring(nested.description)]  # fmt: skip
            continue
        lines += [f"    {spec.name}: {_annotation(spec)} = {spec.default!r}", *_docstring(_doc(spec))]
    lines += [
        "",
        "    def __post_init__(self) -> None:",
        "        for name in OWN_FIELDS:  # each value checked and in its declared type",
        f"            object.__setattr__(self, name, {table_name}[name].coerce(getattr(self, name)))",
        "",
        "    @classmethod",
        f"    def from_values(cls, values: Mapping[str, Any] | None = None) -> {class_name}:",
        '        """From flat values (a params file\'s ros__parameters): the table\'s defaults, those of the',
        '        preset given where it changes them, overlaid with `values`; ParameterError naming a bad one."""',
        f"        resolved = {table_name}.resolve(values or {{}})",
        f"        {nested.field} = {nested.type_name}.from_mapping(resolved)",
        f"        return cls({nested.field}={nested.field}, **{{name: resolved[name] for name in OWN_FIELDS}})",
        "",
        "    def values(self) -> dict[str, Any]:",
        '        """The flat values `from_values` reads back to this config."""',
        "        own = {name: getattr(self, name) for name in OWN_FIELDS}",
        f"        return {{**own, **self.{nested.field}.as_mapping()}}",
        "",
        "",
        f"OWN_FIELDS = tuple(f.name for f in dataclasses.fields({class_name}) if f.name != {nested.field!r})",
        f'"""The parameters {class_name} holds as fields of their own (the rest are in `{nested.field}`)."""',
        "",
    ]
    if own and own[0].name != ParameterTable.PRESET_KEY:
        raise ValueError(f"{table.node}: the config generator expects the preset first")
    return "\n".join(lines)
