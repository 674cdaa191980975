"""The drives as rotating screws (docs/realism.md), ROS-free: thrust from rotation and slip, not a
force source. No open simulator models an Archimedes-screw drive; this is the propeller analogy
with slip, an assumption to replace with measured data when there is some.

Per drive i, with rotation rate n_i [rev/s] (positive in the sense that gives forward thrust),
the screw's lead p [m/rev] and the drive's axial speed through the water u_a,i [m/s]:

    T_i = k_T |n_i| (n_i - u_a,i / p),   Q_i = +-k_Q |n_i| (n_i - u_a,i / p)  about body x,
    k_T = T_max / n_max^2 (T_max at n_max standing still),   k_Q = k_T p / (2 pi eta).

Zero thrust at zero slip (n_i p = u_a,i) and no singularity at n_i = 0. The drums are of opposite
hand: Q is + for the left drive and - for the right, so the torques cancel at equal thrusts. The
motor follows its set-point to first order with time constant tau_m, discretised exactly; the
drive's own speed controller takes the set-point from the commanded thrust by inverting T_i at the
present axial speed, so DriveCommand keeps its meaning (thrust [N]).
"""

from __future__ import annotations

import dataclasses
import math


@dataclasses.dataclass(frozen=True)
class ScrewSettings:
    """sim_node's screw_* parameters."""

    n_max: float = 5.0  # largest rotation rate [rev/s]
    motor_time_constant: float = 0.15  # tau_m [s]
    lead: float = 0.1  # p, advance per revolution [m]
    efficiency: float = 0.4  # eta [-]


class ScrewDrives:
    """What the screws give at given rotation rates, and how their motors follow a set-point."""

    def __init__(self, settings: ScrewSettings, thrust_max: float) -> None:
        self.settings = settings
        self.k_t = thrust_max / settings.n_max**2  # [N s^2]
        self.k_q = self.k_t * settings.lead / (2.0 * math.pi * settings.efficiency)  # [N m s^2]

    def thrust(self, n: float, axial_speed: float) -> float:
        """T [N] at rotation rate n [rev/s] and axial speed through the water [m/s]."""
        return self.k_t * abs(n) * (n - axial_speed / self.settings.lead)

    def torques(self, n: tuple[float, float], axial_speeds: tuple[float, float]) -> tuple[float, float]:
        """Reaction torques (Q_L, Q_R) about body x [N m]: + for the left drum, - for the right."""
        lead = self.settings.lead
        return (
            self.k_q * abs(n[0]) * (n[0] - axial_speeds[0] / lead),
            -self.k_q * abs(n[1]) * (n[1] - axial_speeds[1] / lead),
        )

    def set_point(self, thrust: float, axial_speed: float) -> float:
        """The rotation rate [rev/s] whose steady thrust at this axial speed is `thrust` [N],
        within +-n_max: of the rates that give it, the nearest the slip-free rate u_a / p, so that
        the set-point moves continuously through zero thrust (a small braking thrust slows the
        screw a little rather than reversing it)."""
        slip_free = axial_speed / self.settings.lead  # [rev/s]
        tau = thrust / self.k_t
        roots = []
        for sign, discriminant in ((1.0, slip_free * slip_free + 4.0 * tau), (-1.0, slip_free * slip_free - 4.0 * tau)):
            if discriminant >= 0.0:  # sign: the branch n >= 0 (n^2 - s n = tau) or n < 0 (-n^2 + s n = tau)
                root = math.sqrt(discriminant)
                roots += [n for n in (0.5 * (slip_free + root), 0.5 * (slip_free - root)) if (n >= 0.0) == (sign > 0)]
        n = min(roots, key=lambda r: abs(r - slip_free)) if roots else 0.0
        n_max = self.settings.n_max
        return min(max(n, -n_max), n_max)

    def next_rates(
        self,
        h: float,
        rates: tuple[float, float],
        thrusts: tuple[float, float],
        axial_speeds: tuple[float, float],
        stopped: tuple[bool, bool] = (False, False),
        rate_commands: tuple[float | None, float | None] = (None, None),
    ) -> tuple[float, float]:
        """The rates [rev/s] h [s] on from `rates`, the motors following the set-points of the
        commanded thrusts [N] to first order, exactly, or a drive's rate command [rev/s] (within
        +-n_max) where given; a stopped drive's screw stands still."""
        decay = math.exp(-h / self.settings.motor_time_constant)
        n_max = self.settings.n_max
        out = [0.0, 0.0]
        for i in (0, 1):
            if not stopped[i]:
                command = rate_commands[i]
                if command is None:
                    target = self.set_point(thrusts[i], axial_speeds[i])
                else:
                    target = min(max(command, -n_max), n_max)
                out[i] = target + (rates[i] - target) * decay
        return out[0], out[1]
