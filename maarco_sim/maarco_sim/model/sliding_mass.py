"""The paper's pitch actuator (seed paper, §II): a mass sliding along body x inside the central
console (docs/realism.md), ROS-free. The slow reference form; the kernel (batch_kernel) runs the same.

The mass m_s is part of the console's m_cc, so m_T is unchanged. Its rail runs along body x
through the origin (the console's centre in x and y, at the CM's height: assumed), so at x_s the
CG moves by m_s x_s / m along x and the inertia about the origin gains m_s x_s^2 in I_yy and I_zz
(no product of inertia). A position servo drives it: the velocity it asks for is first order
toward the (clipped) set-point, rate limited, and the carriage's own speed loop follows that with a
short time constant, so the mass is a body with a finite acceleration, never a point that jumps:

    v_cmd = clip((clip(x_cmd, +-x_max) - x_s) / tau_s, +-v_max),   x_s_dot = v_s,
    v_s_dot = (v_cmd - v_s) / tau_v        (tau_v < tau_s / 4: overdamped, no overshoot).

Moving inside the hull at rho = (x_s, 0, 0) with rho_dot, rho_ddot along x, the mass adds to the
hull's equation of motion (Newton-Euler of hull and mass together, body axes) the terms that the
rigid-body M_RB and C_RB at the present r_g and I_o do not hold:

    force  -m_s (rho_ddot + 2 w x rho_dot) = -m_s (a_s, 2 r v_s, -2 q v_s),
    moment -m_s rho x rho_ddot - m_s w x (rho x rho_dot) - I_o_dot w = -2 m_s x_s v_s (0, q, r),

the force being the servo's reaction (what accelerates the mass) and the Coriolis of its motion.
With drag off the energy changes at the servo's power F_s v_s, F_s = m_s (a_x + g e_x), a_x the
mass's absolute acceleration along body x (test_sliding_mass.py).
"""

from __future__ import annotations

import dataclasses
import math

Wrench = tuple[float, float, float, float, float, float]


@dataclasses.dataclass(frozen=True)
class SlidingMassSettings:
    """sim_node's sliding_mass_* parameters: the servo (the mass and its travel are the vehicle's)."""

    time_constant: float = 0.2  # tau_s, of the position loop [s] (assumed)
    rate_max: float = 0.05  # v_max [m/s] (assumed)
    velocity_time_constant: float = 0.02  # tau_v, the carriage's speed loop [s] (assumed)

    def __post_init__(self) -> None:
        for name in ("time_constant", "rate_max", "velocity_time_constant"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"sliding_mass {name} must be a positive number, got {value!r}")
        if not self.velocity_time_constant < self.time_constant / 4.0:
            raise ValueError(
                f"sliding_mass_velocity_time_constant ({self.velocity_time_constant} s) must be under a quarter of "
                f"sliding_mass_time_constant ({self.time_constant} s), or the mass overshoots its set-point"
            )


def servo_acceleration(
    settings: SlidingMassSettings, x_max: float, position: float, velocity: float, command: float
) -> float:
    """a_s = v_s_dot [m/s^2] of the carriage at x_s [m], v_s [m/s] for the set-point x_cmd [m]."""
    target = min(max(command, -x_max), x_max)
    wanted = min(max((target - position) / settings.time_constant, -settings.rate_max), settings.rate_max)
    return (wanted - velocity) / settings.velocity_time_constant


def reaction(m_s: float, position: float, velocity: float, acceleration: float, q: float, r: float) -> Wrench:
    """The moving mass's terms on the hull [N, N m] in base_link (the module's equations), for its
    position x_s [m], velocity [m/s] and acceleration [m/s^2] along body x and the pitch and yaw
    rates q, r [rad/s]."""
    k = 2.0 * m_s * velocity
    return (-m_s * acceleration, -k * r, k * q, 0.0, -k * position * q, -k * position * r)
