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

A motor's torque may be limited (`torque_max` [N m], sim_node's screw_torque_max; unset, none).
Its load L_i is what it must give to hold its rate, in the rate's sense: the water's torque on
the drum and the ground's (motor_loads). Over a step of h from n_0, the lag's next rate n_1 asks
for L_i + 2 pi J (n_1 - n_0) / h, J the drum's inertia (drum_inertia); where that is more than
torque_max, the motor gives torque_max and the rate goes n_0 + h (+-torque_max - L_i) / (2 pi J)
instead (torque_limited): on a load it cannot hold, the screw slows.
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
    torque_max: float | None = None  # a motor's largest torque [N m]; None: no limit


def drum_inertia(mass: float, radius: float) -> float:
    """J [kg m^2] of a drum about its axis: the drive's mass m_hd [kg] as the solid cylinder of
    radius r_hd [m] that the vehicle's inertia takes it for (water_ballast), m r^2 / 2 (assumed:
    its water, half of m_hd's trim, does not all turn with it)."""
    return mass * radius * radius / 2.0


class ScrewDrives:
    """What the screws give at given rotation rates, and how their motors follow a set-point."""

    def __init__(self, settings: ScrewSettings, thrust_max: float, inertia: float) -> None:
        """thrust_max [N] at n_max standing still; inertia J [kg m^2] of a drum (drum_inertia)."""
        self.settings = settings
        self.k_t = thrust_max / settings.n_max**2  # [N s^2]
        self.k_q = self.k_t * settings.lead / (2.0 * math.pi * settings.efficiency)  # [N m s^2]
        self.spin_inertia = 2.0 * math.pi * inertia  # [N m s^2/rev]: torque per rate change
        self.torque_max = math.inf if settings.torque_max is None else settings.torque_max  # [N m]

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

    def torque_limited(self, h: float, n0: float, n1: float, load: float) -> float:
        """The rate [rev/s] h [s] on from n0: the lag's n1, or where that asks more than torque_max
        of the motor against its load [N m], the rate its largest torque reaches (the module's)."""
        torque = load + self.spin_inertia * (n1 - n0) / h
        if abs(torque) <= self.torque_max:
            return n1
        return n0 + h * (math.copysign(self.torque_max, torque) - load) / self.spin_inertia

    def next_rates(
        self,
        h: float,
        rates: tuple[float, float],
        thrusts: tuple[float, float],
        axial_speeds: tuple[float, float],
        stopped: tuple[bool, bool] = (False, False),
        rate_commands: tuple[float | None, float | None] = (None, None),
        loads: tuple[float, float] = (0.0, 0.0),
    ) -> tuple[float, float]:
        """The rates [rev/s] h [s] on from `rates`, the motors following the set-points of the
        commanded thrusts [N] to first order, exactly, or a drive's rate command [rev/s] (within
        +-n_max) where given, each within its torque against its load [N m] (motor_loads, at the
        step's start); a stopped drive's screw stands still."""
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
                out[i] = self.torque_limited(h, rates[i], target + (rates[i] - target) * decay, loads[i])
        return out[0], out[1]


def motor_loads(water: tuple[float, float], ground: tuple[float, float]) -> tuple[float, float]:
    """What each motor must give to hold its rate [N m], in the rate's sense, from the water's
    torques on the drums about body x (ScrewDrives.torques, as the body feels them) and the ground's
    (ground_contact.DriveContact.torque): the drum spins h 2 pi n about body x, h = -1 left, +1 right."""
    return water[0] + ground[0], -(water[1] + ground[1])
