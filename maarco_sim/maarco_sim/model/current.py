"""The water current (docs/realism.md): a world-frame (`odom`) velocity, a mean plus per axis an
Ornstein-Uhlenbeck fluctuation, seeded, and discretised exactly so that its statistics do not
depend on the step:

    x' = m + (x - m) exp(-h / tau) + sigma sqrt(1 - exp(-2 h / tau)) xi,   xi ~ N(0, 1)

It starts at its mean, tends back to it (not to zero), and with sigma = 0 is the constant mean
without drawing a number. ROS-free.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from maarco_sim.model.kinematics import Array


@dataclasses.dataclass(frozen=True)
class CurrentSettings:
    """sim_node's current_* parameters."""

    mean: tuple[float, float, float] = (0.0, 0.0, 0.0)  # [m/s] in odom
    sigma: tuple[float, float, float] = (0.0, 0.0, 0.0)  # stationary standard deviation [m/s]
    time_constant: float = 10.0  # tau [s]
    seed: int = 0

    @property
    def active(self) -> bool:
        return any(self.mean) or any(self.sigma)


class Current:
    """The current's velocity, stepped with the integrator."""

    def __init__(self, settings: CurrentSettings) -> None:
        self.settings = settings
        self.mean = np.array(settings.mean, dtype=float)
        self.sigma = np.array(settings.sigma, dtype=float)
        self.velocity: Array = self.mean.copy()
        self._rng = np.random.default_rng(settings.seed)
        self._fluctuates = bool(np.any(self.sigma > 0.0))

    def set_mean(self, mean: Array | list[float]) -> None:
        """A new mean [m/s] (at run time): the fluctuation keeps going around it."""
        new = np.asarray(mean, dtype=float)
        self.velocity = self.velocity + (new - self.mean)
        self.mean = new

    def step(self, h: float) -> Array:
        """Advance h [s]; the velocity [m/s] for the next step."""
        if self._fluctuates:
            decay = math.exp(-h / self.settings.time_constant)
            spread = self.sigma * math.sqrt(1.0 - decay * decay)
            self.velocity = self.mean + (self.velocity - self.mean) * decay + spread * self._rng.standard_normal(3)
        return self.velocity
