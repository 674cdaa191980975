"""Vehicle parameters of MAARCO: geometry, masses, fluid, drag coefficients, actuator limits.

Every coefficient of the model comes from a field here (SI units in the comments); derived values
are computed in `maarco_sim.model.coefficients`. Parameters load from the same YAML file the
simulator node takes (`--ros-args --params-file`), flat keys under `ros__parameters`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml


class ParameterError(ValueError):
    """A vehicle parameter is missing, of the wrong type or out of range."""


@dataclasses.dataclass(frozen=True)
class VehicleParams:
    """Immutable, validated MAARCO parameters (paper Table I; defaults of spec/MODEL.md)."""

    r_hd: float = 0.0318  # helical drive (HD) radius [m]
    l_hd: float = 0.3175  # HD length [m]
    a_cc: float = 0.1619  # central console (CC) ellipsoid semi-major axis, along body x [m]
    b_cc: float = 0.0810  # CC semi-minor axes, along body y and z [m]
    d_hd: float = 0.335  # lateral offset of each HD centre from the CM [m]
    m_cc: float = 3.8742  # CC mass [kg]
    m_hd: float = 1.2914  # mass of one HD [kg]
    z_b: float = 0.01  # height of the centre of buoyancy above the CM [m]
    rho: float = 1000.0  # water density [kg/m^3]
    g: float = 9.81  # gravity [m/s^2]
    c_dn: float = 1.2  # CC normal (cross-flow) drag coefficient [-]
    c_ao: float = 0.25  # CC axial drag coefficient [-]
    c_d_hd: float = 1.1  # HD cross-flow drag coefficient of a cylinder [-]
    linear_damping: tuple[float, float, float, float, float, float] = (0.0,) * 6
    # [X_u, Y_v, Z_w, K_p, M_q, N_r], each <= 0 [N s/m (forces), N m s/rad (moments)]
    thrust_max: float = 10.0  # |T_i| limit of each drive [N]

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if field.name == "linear_damping":
                values = tuple(float(v) for v in value)
                if len(values) != 6:
                    raise ParameterError(f"linear_damping: expected 6 values, got {len(values)}")
                object.__setattr__(self, "linear_damping", values)
                for v in values:
                    _check(field.name, v, math.isfinite(v) and v <= 0.0, "finite and <= 0")
                continue
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ParameterError(f"{field.name}: expected a number, got {value!r}")
            object.__setattr__(self, field.name, float(value))
        positive = ("r_hd", "l_hd", "a_cc", "b_cc", "d_hd", "m_cc", "m_hd", "rho", "g", "thrust_max")
        for name in positive:
            value = getattr(self, name)
            _check(name, value, math.isfinite(value) and value > 0.0, "finite and > 0")
        for name in ("z_b", "c_dn", "c_ao", "c_d_hd"):
            value = getattr(self, name)
            _check(name, value, math.isfinite(value) and value >= 0.0, "finite and >= 0")
        if not self.a_cc > self.b_cc:
            raise ParameterError(
                f"a_cc ({self.a_cc} m) must exceed b_cc ({self.b_cc} m): the central console is a"
                " prolate spheroid elongated along body x"
            )

    def replace(self, **changes: Any) -> VehicleParams:
        """A copy with some fields changed (validated again)."""
        unknown = set(changes) - PARAMETER_NAMES
        if unknown:
            raise ParameterError(f"unknown vehicle parameter(s): {', '.join(sorted(unknown))}")
        return dataclasses.replace(self, **changes)

    @classmethod
    def preset(cls, name: str) -> VehicleParams:
        """A named parameter set: `default` (z_b = 1 cm) or `paper` (z_b = 0, as the paper)."""
        try:
            return cls(**PRESETS[name])
        except KeyError:
            raise ParameterError(f"unknown preset {name!r}; choose one of: {', '.join(PRESETS)}") from None

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> VehicleParams:
        """Parameters from flat keys: an optional `preset`, then any field overriding it.

        Keys that are not vehicle parameters (rates, modes of a node) are ignored.
        """
        base = cls.preset(str(values.get("preset", "default")))
        return base.replace(**{k: v for k, v in values.items() if k in PARAMETER_NAMES})

    @classmethod
    def from_yaml(cls, path: str | Path, node_name: str | None = None) -> VehicleParams:
        """Parameters from a ROS 2 `--params-file` YAML (`<node>: ros__parameters: {...}`).

        Sections for `/**` and then for `node_name` (if given) are merged, the node's winning,
        as ROS does. Raises ParameterError on an unreadable or malformed file.
        """
        return cls.from_mapping(load_ros_parameters(path, node_name))


PARAMETER_NAMES = frozenset(f.name for f in dataclasses.fields(VehicleParams))

PRESETS: dict[str, dict[str, Any]] = {
    "default": {},
    "paper": {"z_b": 0.0},
}


def _check(name: str, value: float, ok: bool, expectation: str) -> None:
    if not ok:
        raise ParameterError(f"{name}: {value!r} is invalid; it must be {expectation}")


def load_ros_parameters(path: str | Path, node_name: str | None = None) -> dict[str, Any]:
    """The flat `ros__parameters` of a `--params-file` YAML for one node.

    Merges the wildcard sections (`/**`, `**`) and the node's own section (matched on its last
    name component, so `/maarco/sim_node` and `sim_node` both match); nested mappings are
    flattened with dots, as ROS does.
    """
    try:
        document = yaml.safe_load(Path(path).read_text())
    except OSError as error:
        raise ParameterError(f"cannot read parameter file {path}: {error.strerror}") from None
    except yaml.YAMLError as error:
        raise ParameterError(f"parameter file {path} is not valid YAML: {error}") from None
    if not isinstance(document, dict):
        raise ParameterError(f"parameter file {path}: expected a mapping of node names")
    merged: dict[str, Any] = {}
    wanted = node_name.rsplit("/", 1)[-1] if node_name else None
    sections = sorted(document.items(), key=lambda item: str(item[0]).strip("/") != "**")
    for key, section in sections:
        name = str(key).strip("/").rsplit("/", 1)[-1]
        if name != "**" and (wanted is None or name != wanted):
            continue
        if not isinstance(section, dict) or not isinstance(section.get("ros__parameters"), dict):
            raise ParameterError(f"parameter file {path}: section {key!r} has no ros__parameters")
        merged.update(_flatten(section["ros__parameters"]))
    return merged


def _flatten(values: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    flat: dict[str, Any] = {}
    for key, value in values.items():
        if isinstance(value, Mapping):
            flat.update(_flatten(value, f"{prefix}{key}."))
        else:
            flat[f"{prefix}{key}"] = value
    return flat
