"""The five reference scenarios (docs/scenarios.md) as analytic trajectories.

Each is a sequence of segments from the previous pose to a target, with the minimum-jerk profile
s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5; a hold keeps the pose. Poses are [x, y, z, yaw] in `odom`
(roll = pitch = 0), time from the scenario start [s]. Start: at rest at the origin.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from maarco_sim.model.kinematics import Array

PATH_RATE = 20.0  # [Hz]: a scenario reaches the controller as a Path sampled at this rate


@dataclasses.dataclass(frozen=True)
class Segment:
    duration: float  # [s]
    target: tuple[float, float, float, float] | None  # [x, y, z, yaw] [m, rad]; None = hold


@dataclasses.dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    segments: tuple[Segment, ...]

    @property
    def duration(self) -> float:
        """Total duration [s]."""
        return sum(s.duration for s in self.segments)

    def pose(self, t: float) -> Array:
        """eta_d(t) = [x, y, z, roll, pitch, yaw] [m, rad] at scenario time t [s] (held outside)."""
        start = np.zeros(4)
        elapsed = 0.0
        for segment in self.segments:
            target = start if segment.target is None else np.asarray(segment.target, dtype=float)
            if t < elapsed + segment.duration:
                tau = max(0.0, (t - elapsed) / segment.duration)
                s = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)
                now = start + s * (target - start)
                return np.array([now[0], now[1], now[2], 0.0, 0.0, now[3]])
            start = target
            elapsed += segment.duration
        return np.array([start[0], start[1], start[2], 0.0, 0.0, start[3]])

    def samples(self, rate: float) -> tuple[Array, Array]:
        """(times, poses) at t = k / rate for k = 0 ... rate * T, the last exactly at the end."""
        count = round(rate * self.duration)
        times = np.arange(count + 1) / rate
        return times, np.array([self.pose(t) for t in times])


def _hold(duration: float) -> Segment:
    return Segment(duration, None)


_DIAG = (2.0 * math.cos(-math.pi / 4), 2.0 * math.sin(-math.pi / 4))

SCENARIOS: dict[str, Scenario] = {
    s.name: s
    for s in (
        Scenario("surge", "20 s forward to x = 2 m, hold 5 s", (Segment(20, (2, 0, 0, 0)), _hold(5))),
        Scenario("heave", "20 s up to z = +1 m, hold 5 s", (Segment(20, (0, 0, 1, 0)), _hold(5))),
        Scenario("yaw", "20 s turn to yaw = +pi/2, hold 5 s", (Segment(20, (0, 0, 0, math.pi / 2)), _hold(5))),
        Scenario(
            "sink-surge-heave",
            "sink 1 m, surge 2 m, rise back to z = 0 (57 s)",
            (
                Segment(15, (0, 0, -1, 0)),
                _hold(2),
                Segment(20, (2, 0, -1, 0)),
                _hold(2),
                Segment(15, (2, 0, 0, 0)),
                _hold(3),
            ),
        ),
        Scenario(
            "sink-yaw-surge",
            "sink 1 m, turn to yaw = -pi/4, surge 2 m along the new heading (57 s)",
            (
                Segment(15, (0, 0, -1, 0)),
                _hold(2),
                Segment(15, (0, 0, -1, -math.pi / 4)),
                _hold(2),
                Segment(20, (_DIAG[0], _DIAG[1], -1, -math.pi / 4)),
                _hold(3),
            ),
        ),
    )
}


def get_scenario(name: str) -> Scenario:
    """The scenario called `name`; KeyError with the known names otherwise."""
    try:
        return SCENARIOS[name]
    except KeyError:
        raise KeyError(f"unknown scenario {name!r}; known: {', '.join(SCENARIOS)}") from None
