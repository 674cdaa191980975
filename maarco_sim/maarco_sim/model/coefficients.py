"""The coefficients of MAARCO's model: the quantities derived from its geometry, each with its unit
(docs/model.md). A leaf: `maarco_sim.model.derivation` computes them from a parameter set."""

from __future__ import annotations

import dataclasses
from typing import Any


def _unit(unit: str) -> Any:
    """A dataclass field with its SI unit in the metadata (`UNITS` reads them)."""
    return dataclasses.field(metadata={"unit": unit})


@dataclasses.dataclass(frozen=True)
class Coefficients:
    """Derived coefficients, SI units (each field's in its metadata, and in UNITS)."""

    m_T: float = _unit("kg")  # total mass
    I_xx: float = _unit("kg m^2")  # principal inertia about the CM
    I_yy: float = _unit("kg m^2")
    I_zz: float = _unit("kg m^2")
    X_udot: float = _unit("kg")  # added mass
    Y_vdot: float = _unit("kg")
    Z_wdot: float = _unit("kg")
    K_pdot: float = _unit("kg m^2")  # added inertia
    M_qdot: float = _unit("kg m^2")
    N_rdot: float = _unit("kg m^2")
    X_uu: float = _unit("kg/m")  # quadratic drag, forces: N per (m/s)^2
    Y_vv: float = _unit("kg/m")
    Z_ww: float = _unit("kg/m")
    K_pp: float = _unit("kg m^2")  # quadratic drag, moments: N m per (rad/s)^2
    M_qq: float = _unit("kg m^2")
    N_rr: float = _unit("kg m^2")
    weight: float = _unit("N")  # W = B = m_T g, the hull trimmed neutral
    thrust_max: float = _unit("N")  # |T_i| limit
    ballast_max: float = _unit("N")  # |b_i| limit: half the drive's cylinder volume of water


UNITS: dict[str, str] = {field.name: field.metadata["unit"] for field in dataclasses.fields(Coefficients)}
"""Unit of each field of Coefficients."""

ADDED_MASS = ("X_udot", "Y_vdot", "Z_wdot", "K_pdot", "M_qdot", "N_rdot")
QUADRATIC_DRAG = ("X_uu", "Y_vv", "Z_ww", "K_pp", "M_qq", "N_rr")


@dataclasses.dataclass(frozen=True)
class Overridable:
    """The coefficients a parameter set may replace by name, and which must be > 0 (the rest,
    hydrodynamic derivatives, <= 0). thrust_max is itself a parameter, so it is not among them."""

    names: tuple[str, ...]
    positive: frozenset[str]


OVERRIDABLE = Overridable(
    tuple(name for name in UNITS if name != "thrust_max"),
    frozenset({"m_T", "I_xx", "I_yy", "I_zz", "weight", "ballast_max"}),
)


@dataclasses.dataclass(frozen=True)
class BodyHydrodynamics:
    """One body's share of the added mass and the quadratic drag, per DOF [X, Y, Z, K, M, N]
    (Fossen's signs, <= 0): the console's, or one drive's. The vehicle's are console + 2 drives."""

    added_mass: tuple[float, float, float, float, float, float]  # [kg, kg m^2]
    quadratic_drag: tuple[float, float, float, float, float, float]  # [kg/m, kg m^2]
