"""The data and the request of an identification: recordings, the fittable quantities, settings."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence

import numpy as np

from maarco_sim.model import VehicleModel, VehicleParams
from maarco_sim.model.coefficients import OVERRIDABLE
from maarco_sim.model.integrator import DEFAULT_STEP
from maarco_sim.model.kinematics import Array

GAINS = ("thrust_gain_left", "thrust_gain_right", "ballast_gain_left", "ballast_gain_right")
FITTABLE = (*OVERRIDABLE.names, "z_b", *GAINS)
"""What `identify` can estimate: any derived coefficient, z_b, and each drive's thrust and ballast gain."""
CHANNELS = ("x", "y", "z", "roll", "pitch", "yaw", "u", "v", "w", "p", "q", "r")
ANGLES = frozenset({"roll", "pitch", "yaw"})
RATES = ("p", "q", "r")


class IdentificationError(ValueError):
    """The data or the request cannot be identified from (the message says what is missing)."""


@dataclasses.dataclass(frozen=True)
class Recording:
    """One run: the inputs held between grid stamps, and the measured channels at their own stamps.

    grid: (K + 1,) stamps [s], about uniform; inputs: (K, 4) [T_L, T_R, b_L, b_R] [N], input k
    held over (grid[k], grid[k + 1]]; channels: name (of CHANNELS) -> (times [s], values [m, rad,
    m/s, rad/s]), eta in odom and nu in base_link. gyro_bias: p, q, r come from a gyro whose
    constant bias is to be fitted too."""

    name: str
    grid: Array
    inputs: Array
    channels: Mapping[str, tuple[Array, Array]]
    gyro_bias: bool = False

    @classmethod
    def from_states(cls, name: str, odom_t: Array, eta: Array, nu: Array, input_t: Array, inputs: Array) -> Recording:
        """From odometry (eta, nu at odom_t) and the applied inputs, each held over the step that
        ends at its stamp (DriveState's convention, as `maarco_twin.replay`)."""
        odom_t, input_t = np.asarray(odom_t, dtype=float), np.asarray(input_t, dtype=float)
        if len(odom_t) < 3 or len(input_t) == 0:
            raise IdentificationError(
                f"{name}: needs odometry and inputs, got {len(odom_t)} and {len(input_t)} messages"
            )
        index = np.minimum(np.searchsorted(input_t, odom_t[1:] - 1e-9), len(input_t) - 1)
        states = np.column_stack([eta, nu])
        channels = {c: (odom_t, states[:, i]) for i, c in enumerate(CHANNELS)}
        return cls(name, odom_t, np.asarray(inputs, dtype=float)[index], channels)

    @property
    def duration(self) -> float:
        return float(self.grid[-1] - self.grid[0])


@dataclasses.dataclass(frozen=True)
class Settings:
    """How the fit runs."""

    window: float = 5.0  # output-error windows [s]
    smoothing: float = 0.3  # Savitzky-Golay window for the states and their derivatives [s]
    integrator_dt: float = 2.0 * DEFAULT_STEP  # RK4 step [s]: 10 ms is within 1e-8 of the simulator's 5 ms
    max_evaluations: int = 40  # of the output-error residual
    equation_error_only: bool = False


def parameter_values(params: VehicleParams, names: Sequence[str]) -> list[float]:
    """The values of the fittable quantities `names` in a parameter set."""
    coefficients = VehicleModel(params).coefficients()
    gains = (*params.thrust_gain, *params.ballast_gain)
    return [params.z_b if n == "z_b" else gains[GAINS.index(n)] if n in GAINS else coefficients[n] for n in names]


def with_values(params: VehicleParams, names: Sequence[str], values: Sequence[float] | Array) -> VehicleParams:
    """The parameter set with the fittable quantities `names` set to `values`."""
    coefficients = dict(params.coefficients)
    gains = list((*params.thrust_gain, *params.ballast_gain))
    z_b = params.z_b
    for name, value in zip(names, values, strict=True):
        if name == "z_b":
            z_b = float(value)
        elif name in GAINS:
            gains[GAINS.index(name)] = float(value)
        else:
            coefficients[name] = float(value)
    return params.replace(
        z_b=z_b, thrust_gain=tuple(gains[:2]), ballast_gain=tuple(gains[2:]), coefficients=coefficients
    )


def check_names(names: Sequence[str]) -> None:
    """IdentificationError naming a quantity that cannot be fitted, or one given twice."""
    unknown = [n for n in names if n not in FITTABLE]
    if unknown:
        raise IdentificationError(
            f"cannot fit {', '.join(unknown)}: not a coefficient; fittable: {', '.join(FITTABLE)}"
        )
    if len(set(names)) != len(names) or not names:
        raise IdentificationError(f"give each quantity to fit once, at least one: got {list(names)}")


def bounds(name: str, reference: float) -> tuple[float, float]:
    """Bounds of the relative value s = theta / reference: the sign constraints of the quantity."""
    if name in OVERRIDABLE.positive or name in GAINS:
        return (1e-3, np.inf)
    return (0.0, np.inf)  # z_b >= 0; hydrodynamic derivatives <= 0 (their reference is negative)
