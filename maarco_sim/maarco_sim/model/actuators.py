"""Actuator model of the two helical drives: limits, and an optional first-order lag and rate limit.

u = [T_L, T_R, b_L, b_R] [N]. Limits: |T_i| <= thrust_max, |b_i| <= ballast_max (half the drive's
cylinder volume of water, from geometry). The paper's actuators are ideal and instant, which stays
the default (time constant 0, no rate limit).
"""

from __future__ import annotations

import dataclasses
import math

from maarco_sim.model.coefficients import Coefficients


@dataclasses.dataclass(frozen=True)
class ActuatorDynamics:
    """Optional actuator dynamics; zero disables each part."""

    thrust_time_constant: float = 0.0  # first-order lag of the thrust [s]
    ballast_time_constant: float = 0.0  # first-order lag of the ballast [s]
    thrust_rate_limit: float = 0.0  # |dT/dt| limit [N/s]
    ballast_rate_limit: float = 0.0  # |db/dt| limit [N/s]

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{field.name}: {value!r} is invalid; it must be finite and >= 0")


def clip_command(u: list[float], coeff: Coefficients) -> tuple[list[float], list[bool]]:
    """u clipped to the actuator limits, and which of the four were outside them."""
    limits = (coeff.thrust_max, coeff.thrust_max, coeff.ballast_max, coeff.ballast_max)
    clipped = [max(-lim, min(lim, v)) for v, lim in zip(u, limits, strict=True)]
    return clipped, [c != v for c, v in zip(clipped, u, strict=True)]


class Actuators:
    """The applied u of the drives, following the (clipped) command through the dynamics."""

    def __init__(self, coeff: Coefficients, dynamics: ActuatorDynamics | None = None) -> None:
        self.coeff = coeff
        self.dynamics = dynamics if dynamics is not None else ActuatorDynamics()
        self.applied = [0.0, 0.0, 0.0, 0.0]
        self.has_dynamics = any(getattr(self.dynamics, f.name) > 0.0 for f in dataclasses.fields(ActuatorDynamics))

    def update(self, command: list[float], dt: float) -> list[float]:
        """Advance the applied input by dt [s] towards `command` (already clipped); returns it."""
        if not self.has_dynamics:  # ideal drives: the command applies at once
            self.applied = list(command)
            return self.applied
        dyn = self.dynamics
        time_constants = (dyn.thrust_time_constant,) * 2 + (dyn.ballast_time_constant,) * 2
        rate_limits = (dyn.thrust_rate_limit,) * 2 + (dyn.ballast_rate_limit,) * 2
        applied = []
        for current, target, tau, rate in zip(self.applied, command, time_constants, rate_limits, strict=True):
            goal = target if tau == 0.0 else current + (target - current) * (1.0 - math.exp(-dt / tau))
            if rate > 0.0:
                goal = current + max(-rate * dt, min(rate * dt, goal - current))
            applied.append(goal)
        self.applied = applied
        return applied
