"""The reference that `cmd_vel` drives (ROS-free): a desired pose moved at the commanded velocity.

    reference = VelocityReference(t, eta, timeout=0.5)
    reference.command(t, BodyVelocity(surge=0.1, heave=0.0, yaw_rate=0.0))
    eta_d, eta_d_dot, eta_d_ddot = reference.sample(t + 0.02)

The desired pose starts at the vehicle's pose, level (roll and pitch 0), and moves in the horizontal
plane at the surge speed along its desired heading, up at the heave speed and round at the yaw rate,
integrated exactly (an arc for constant surge and yaw rate). A command older than `timeout` (sim
time) stops it: from then on the desired pose holds where it stopped, until the next command.
Sampling is stateful, at non-decreasing times (one call per control cycle).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from maarco_sim.model.kinematics import Array

STRAIGHT = 1e-9  # below this yaw rate [rad/s] the arc is integrated as a straight line


@dataclasses.dataclass(frozen=True)
class BodyVelocity:
    """What a geometry_msgs/Twist on cmd_vel asks for (body FLU)."""

    surge: float  # linear.x [m/s], forward
    heave: float  # linear.z [m/s], up
    yaw_rate: float  # angular.z [rad/s], counter-clockwise seen from above


class VelocityReference:
    """eta_d, eta_d_dot, eta_d_ddot for the latest velocity command, with its timeout."""

    def __init__(self, time: float, eta: Array, timeout: float) -> None:
        """Start holding the pose eta [m, rad] (levelled) at time [s]; commands expire after timeout [s]."""
        start = np.asarray(eta, dtype=float).copy()
        start[3:5] = 0.0
        self.pose = start.tolist()
        self.time = time
        self.start_time = time
        self.end_time = math.inf  # it never finishes: after a timeout it holds
        self.timeout = timeout
        self.velocity = BodyVelocity(0.0, 0.0, 0.0)
        self.command_time = -math.inf

    def command(self, time: float, velocity: BodyVelocity) -> None:
        """A new command, received at time [s] (sim time), effective at once."""
        self.sample(time)
        self.velocity = velocity
        self.command_time = time

    @property
    def active(self) -> bool:
        """The latest command has not timed out at the last sample."""
        return self.time - self.command_time <= self.timeout

    def sample(self, t: float) -> tuple[Array, Array, Array]:
        """(eta_d, eta_d_dot, eta_d_ddot) at t [s]: [m, rad], per s, per s^2."""
        if t > self.time:
            moving_until = min(t, self.command_time + self.timeout)
            if moving_until > self.time:
                self._advance(moving_until - self.time)
            self.time = t
        if not self.active:
            return np.array(self.pose), np.zeros(6), np.zeros(6)
        u, w, r = self.velocity.surge, self.velocity.heave, self.velocity.yaw_rate
        c, s = math.cos(self.pose[5]), math.sin(self.pose[5])
        rate = np.array([u * c, u * s, w, 0.0, 0.0, r])
        acceleration = np.array([-u * r * s, u * r * c, 0.0, 0.0, 0.0, 0.0])
        return np.array(self.pose), rate, acceleration

    def _advance(self, dt: float) -> None:
        """Move the desired pose dt [s] at the commanded velocity."""
        u, w, r = self.velocity.surge, self.velocity.heave, self.velocity.yaw_rate
        psi = self.pose[5]
        if abs(r) < STRAIGHT:
            self.pose[0] += u * math.cos(psi) * dt
            self.pose[1] += u * math.sin(psi) * dt
        else:
            self.pose[0] += u / r * (math.sin(psi + r * dt) - math.sin(psi))
            self.pose[1] -= u / r * (math.cos(psi + r * dt) - math.cos(psi))
        self.pose[2] += w * dt
        self.pose[5] = psi + r * dt
