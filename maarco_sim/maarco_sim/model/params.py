"""Vehicle parameters of MAARCO: geometry, masses, fluid, drag coefficients, actuator limits.

`VEHICLE_PARAMETERS` is the table (name, type, default, unit, range, description) of docs/model.md
"Geometry and mass" and of the drag and limit figures; `VehicleParams` is the validated, immutable
set the model is built from, with the table's defaults. Derived values are computed in
`maarco_sim.model.coefficients`, never typed in; the `coefficients.<name>` keys override any of them
by name (a calibration, e.g. `maarco identify`'s output). Both nodes declare these keys (with
`preset`), so one `--params-file` section configures the plant and the controller's model alike.
"""

from __future__ import annotations

import dataclasses
import difflib
import types
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Literal, get_args

from maarco_ros.parameter_table import ParameterError, ParameterSpec, ParameterTable, load_ros_parameters
from maarco_sim.model.coefficients import OVERRIDABLE, UNITS

Preset = Literal["default", "paper", "realistic"]
PRESETS: dict[str, dict[str, Any]] = {
    "default": {},
    "paper": {"z_b": 0.0},  # the CB at the CM, as the paper: pitch is then unstable in surge
    "realistic": {},  # the vehicle's figures are the default's; sim_node's realism switches go on
}
assert tuple(PRESETS) == get_args(Preset)


def _length(name: str, default: float, description: str) -> ParameterSpec:
    return ParameterSpec(name, "double", default, "m", description, minimum=0.0, minimum_exclusive=True)


def _coefficient(name: str, default: float, description: str) -> ParameterSpec:
    return ParameterSpec(name, "double", default, "-", description, minimum=0.0)


def _gain(name: str, what: str) -> ParameterSpec:
    description = f"{what} each drive produces per newton commanded, [left, right] (a drive's calibration)"
    return ParameterSpec(
        name, "double_array", (1.0, 1.0), "-", description, minimum=0.0, minimum_exclusive=True, length=2
    )


OVERRIDE_PREFIX = "coefficients."


def _override(name: str) -> ParameterSpec:
    """`coefficients.<name>`: unset, the coefficient is derived; set, it replaces the derived value."""
    positive = name in OVERRIDABLE.positive
    return ParameterSpec(
        OVERRIDE_PREFIX + name,
        "double",
        None,
        UNITS[name],
        f"replaces the derived {name} (unset: from the geometry, docs/model.md)",
        minimum=0.0 if positive else None,
        minimum_exclusive=positive,
        maximum=None if positive else 0.0,
        optional=True,
    )


VEHICLE_PARAMETERS = ParameterTable(
    "vehicle",
    [
        ParameterSpec(
            "preset",
            "string",
            "default",
            "",
            "parameter set applied first; the keys below override it "
            "(default: z_b = 1 cm; paper: z_b = 0, the paper's assumption)",
            choices=get_args(Preset),
        ),
        _length("r_hd", 0.0318, "helical drive (HD) radius (paper Table I)"),
        _length("l_hd", 0.3175, "HD length"),
        _length("a_cc", 0.1619, "central console (CC) ellipsoid semi-major axis, along body x; must exceed b_cc"),
        _length("b_cc", 0.0810, "CC semi-minor axes, along body y and z"),
        _length("d_hd", 0.335, "lateral offset of each HD centre from the CM (left +y, right -y)"),
        ParameterSpec("m_cc", "double", 3.8742, "kg", "CC mass", minimum=0.0, minimum_exclusive=True),
        ParameterSpec("m_hd", "double", 1.2914, "kg", "mass of one HD", minimum=0.0, minimum_exclusive=True),
        ParameterSpec(
            "z_b",
            "double",
            0.01,
            "m",
            "height of the centre of buoyancy above the CM (metacentric height; docs/model.md says why 1 cm)",
            minimum=0.0,
        ),
        ParameterSpec(
            "m_s",
            "double",
            0.4,
            "kg",
            "the sliding mass in the console (part of m_cc; sim_node's sliding_mass; assumed)",
            minimum=0.0,
        ),
        ParameterSpec(
            "blade_height",
            "double",
            0.01,
            "m",
            "height of the screws' blades above the drums (the drums on the ground; docs/terrain.md; assumed)",
            minimum=0.0,
        ),
        ParameterSpec(
            "drive_mount_z",
            "double",
            0.0,
            "m",
            "height of the drive axes above the console's centre, negative below (a land rover's: -0.05;"
            " docs/terrain.md; assumed)",
            maximum=0.0,
        ),
        _length(
            "x_s_max", 0.08, "the sliding mass's travel each way from the console's centre, along body x (assumed)"
        ),
        ParameterSpec("rho", "double", 1000.0, "kg/m^3", "water density", minimum=0.0, minimum_exclusive=True),
        ParameterSpec("g", "double", 9.81, "m/s^2", "gravity", minimum=0.0, minimum_exclusive=True),
        _coefficient("c_dn", 1.2, "CC normal (cross-flow) drag coefficient"),
        _coefficient("c_ao", 0.25, "CC axial drag coefficient"),
        _coefficient("c_d_hd", 1.1, "HD cross-flow drag coefficient of a cylinder"),
        ParameterSpec(
            "linear_damping",
            "double_array",
            (0.0,) * 6,
            "N s/m, N m s/rad",
            "linear damping [X_u, Y_v, Z_w, K_p, M_q, N_r], added to the quadratic drag",
            maximum=0.0,
            length=6,
        ),
        ParameterSpec(
            "thrust_max", "double", 10.0, "N", "|T_i| limit of each drive", minimum=0.0, minimum_exclusive=True
        ),
        _gain("thrust_gain", "thrust"),
        _gain("ballast_gain", "net buoyancy"),
        *(_override(name) for name in OVERRIDABLE.names),
    ],
    PRESETS,
)
"""The vehicle's parameters; `preset` first, then the fields of VehicleParams."""

_V = VEHICLE_PARAMETERS


@dataclasses.dataclass(frozen=True)
class VehicleParams:
    """Immutable, validated MAARCO parameters; units and ranges in VEHICLE_PARAMETERS."""

    r_hd: float = _V.default("r_hd")  # [m]
    l_hd: float = _V.default("l_hd")  # [m]
    a_cc: float = _V.default("a_cc")  # [m]
    b_cc: float = _V.default("b_cc")  # [m]
    d_hd: float = _V.default("d_hd")  # [m]
    m_cc: float = _V.default("m_cc")  # [kg]
    m_hd: float = _V.default("m_hd")  # [kg]
    z_b: float = _V.default("z_b")  # [m]
    m_s: float = _V.default("m_s")  # [kg]
    x_s_max: float = _V.default("x_s_max")  # [m]
    blade_height: float = _V.default("blade_height")  # [m]
    drive_mount_z: float = _V.default("drive_mount_z")  # [m]
    rho: float = _V.default("rho")  # [kg/m^3]
    g: float = _V.default("g")  # [m/s^2]
    c_dn: float = _V.default("c_dn")  # [-]
    c_ao: float = _V.default("c_ao")  # [-]
    c_d_hd: float = _V.default("c_d_hd")  # [-]
    linear_damping: tuple[float, float, float, float, float, float] = _V.default("linear_damping")
    thrust_max: float = _V.default("thrust_max")  # [N]
    thrust_gain: tuple[float, float] = _V.default("thrust_gain")  # [-], [left, right]
    ballast_gain: tuple[float, float] = _V.default("ballast_gain")  # [-], [left, right]
    coefficients: Mapping[str, float] = dataclasses.field(default_factory=dict)
    """Derived coefficients replaced by value, by name (`coefficients.<name>` in a params file)."""

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            if field.name != "coefficients":
                object.__setattr__(self, field.name, _V[field.name].coerce(getattr(self, field.name)))
        overrides = {}
        for name, value in dict(self.coefficients).items():
            if name not in OVERRIDABLE.names:
                raise ParameterError(
                    f"unknown coefficient {name!r}{_did_you_mean(name)}; overridable: {', '.join(OVERRIDABLE.names)}"
                )
            overrides[name] = _V[OVERRIDE_PREFIX + name].coerce(value)
        object.__setattr__(self, "coefficients", types.MappingProxyType(dict(sorted(overrides.items()))))
        if not self.m_s < self.m_cc:
            raise ParameterError(
                f"m_s ({self.m_s} kg) must be less than m_cc ({self.m_cc} kg): it is part of the console"
            )
        if not self.a_cc > self.b_cc:
            raise ParameterError(
                f"a_cc ({self.a_cc} m) must exceed b_cc ({self.b_cc} m): the central console is a"
                " prolate spheroid elongated along body x"
            )
        if not self.x_s_max < self.a_cc:
            raise ParameterError(
                f"x_s_max ({self.x_s_max} m) must be less than a_cc ({self.a_cc} m): the rail is in the console"
            )

    def replace(self, **changes: Any) -> VehicleParams:
        """A copy with some fields changed (validated again)."""
        unknown = set(changes) - PARAMETER_NAMES
        if unknown:
            raise ParameterError(f"unknown vehicle parameter(s): {', '.join(sorted(unknown))}")
        return dataclasses.replace(self, **changes)

    @classmethod
    def preset(cls, name: str) -> VehicleParams:
        """A named parameter set: `default` (z_b = 1 cm), `paper` (z_b = 0, as the paper) or
        `realistic` (the default's figures: the realism switches are sim_node's)."""
        try:
            return cls(**PRESETS[name])
        except KeyError:
            raise ParameterError(f"unknown preset {name!r}; choose one of: {', '.join(PRESETS)}") from None

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> VehicleParams:
        """Parameters from flat keys: an optional `preset`, then any field overriding it.

        `coefficients.<name>` keys (None: unset) override derived coefficients; an unknown name is
        a ParameterError. Keys that are not vehicle parameters (rates, modes of a node) are ignored.
        """
        base = cls.preset(_V["preset"].coerce(values.get("preset", _V.default("preset"))))
        fields = {k: v for k, v in values.items() if k in PARAMETER_NAMES and k != "coefficients"}
        overrides = {
            k.removeprefix(OVERRIDE_PREFIX): v
            for k, v in values.items()
            if k.startswith(OVERRIDE_PREFIX) and v is not None
        }
        return base.replace(**fields, coefficients=overrides) if overrides else base.replace(**fields)

    def as_mapping(self) -> dict[str, Any]:
        """The flat params-file keys that `from_mapping` reads back to this set: every field, and each override as
        `coefficients.<name>` (what `maarco identify` writes)."""
        values: dict[str, Any] = {}
        for field in dataclasses.fields(self):
            if field.name != "coefficients":
                values[field.name] = getattr(self, field.name)
        values.update({OVERRIDE_PREFIX + name: value for name, value in self.coefficients.items()})
        return values

    @classmethod
    def from_yaml(cls, path: str | Path, node_name: str | None = None) -> VehicleParams:
        """Parameters from a ROS 2 `--params-file` YAML (`<node>: ros__parameters: {...}`).

        Sections for `/**` and then for `node_name` (if given) are merged, the node's winning,
        as ROS does. Raises ParameterError on an unreadable or malformed file.
        """
        return cls.from_mapping(load_ros_parameters(path, node_name))


def _did_you_mean(name: str) -> str:
    close = difflib.get_close_matches(name, OVERRIDABLE.names, n=1)
    return f" (did you mean {close[0]}?)" if close else ""


PARAMETER_NAMES = frozenset(f.name for f in dataclasses.fields(VehicleParams))
assert (PARAMETER_NAMES - {"coefficients"}) | {"preset"} | {OVERRIDE_PREFIX + n for n in OVERRIDABLE.names} == set(
    VEHICLE_PARAMETERS.specs
), "VehicleParams and its table differ"

__all__ = [
    "OVERRIDE_PREFIX",
    "PRESETS",
    "VEHICLE_PARAMETERS",
    "ParameterError",
    "Preset",
    "VehicleParams",
    "load_ros_parameters",
]
