"""Allocation of a body wrench tau = [X, Y, Z, K, M, N] to u = [T_L, T_R, b_L, b_R] (docs/control.md,
Allocation).

tau = B(eta) u. The four actuated rows (X, Z, K, N) are solved exactly; where |e3| = |cos(theta)
cos(phi)| < 0.1 (on its side or nose) the system is near singular and a damped least-squares
solution is used instead. With calibrated drive gains G (force per newton commanded) the commands are
G^-1 of those forces. Then each command is clipped to its limits. Sway Y is not actuated, nor is
pitch M unless the vehicle has its sliding mass: then M is realised by the mass's position, whose
weight's moment about the origin is m_s g e3 x_s (e3 = cos(theta) cos(phi)), clipped to its travel.
What B(eta) u and the mass do not realise of tau is reported, not treated as an error.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from maarco_sim.model import input_wrench
from maarco_sim.model.kinematics import Array

SINGULAR_E3 = 0.1  # below this |cos(theta) cos(phi)| the damped solution is used [-]
DAMPING = 0.1  # damping of the least-squares solution near the singularity [-]
ACTUATED_ROWS = (0, 2, 3, 5)  # X, Z, K, N


@dataclasses.dataclass(frozen=True)
class Allocation:
    """Drive commands for one wrench and what they leave out."""

    u: Array  # [T_L, T_R, b_L, b_R], within limits [N]
    saturated: tuple[bool, bool, bool, bool]  # clipped at its limit
    singular: bool  # the damped least-squares solution was used
    realised: Array  # B(eta) u, and the sliding mass's moment [N, N m]
    unrealised: Array  # tau - realised: Y, M (without the sliding mass) and anything clipped [N, N m]
    mass_command: float = 0.0  # the sliding mass's set-point along body x, within its travel [m]
    mass_saturated: bool = False  # it was clipped at its travel (or no authority near e3 = 0)


@dataclasses.dataclass(frozen=True)
class SlidingMass:
    """The pitch actuator as the allocation sees it: m_s [kg] within +-x_max [m], gravity g [m/s^2]."""

    m_s: float
    x_max: float
    g: float

    def moment(self, position: float, e3: float) -> float:
        """The pitch moment [N m] of the mass's weight at x_s [m] about the origin (nose down positive)."""
        return self.m_s * self.g * e3 * position

    def position_for(self, moment: float, e3: float) -> tuple[float, bool]:
        """(x_s [m] within the travel, clipped) whose weight gives the pitch moment [N m]; with
        |e3| < SINGULAR_E3 (on its nose or side) the mass has no authority: the middle, saturated."""
        if abs(e3) < SINGULAR_E3:
            return 0.0, moment != 0.0
        wanted = moment / (self.m_s * self.g * e3)
        position = min(max(wanted, -self.x_max), self.x_max)
        return position, position != wanted


def damped_allocation(
    X: float, Z: float, K: float, N: float, e1: float, e3: float, d: float
) -> tuple[float, float, float, float]:
    """The damped least-squares u = (B^T B + DAMPING^2 I)^-1 B^T [X, Z, K, N] for the four actuated
    rows of B (dynamics.input_matrix), with e1, e3 of world up in body axes and d = d_hd [m].

    In the sums and differences a = T_L + T_R, t = T_R - T_L, s = b_L + b_R, v = b_L - b_R (an
    orthogonal change of variables, scaled by sqrt 2, so |u|^2 = (a^2 + t^2 + s^2 + v^2) / 2) the
    rows split in two: X = a + e1 s, Z = e3 s, and K = d e3 v, N = d t - d e1 v. Each pair is a
    2x2 damped problem with the damping mu = DAMPING^2 / 2, solved in closed form. Scalar arithmetic
    only (no LAPACK), so the result is the same to the last bit on every CPU (docs/runtime.md)."""
    mu = 0.5 * DAMPING * DAMPING
    p, q, r = 1.0 + mu, e1, e1 * e1 + e3 * e3 + mu  # the normal matrix of (a, s)
    f, g = X, e1 * X + e3 * Z
    det = p * r - q * q
    thrust_sum, ballast_sum = (r * f - q * g) / det, (p * g - q * f) / det
    dd = d * d
    p, q, r = dd + mu, -dd * e1, dd * (e1 * e1 + e3 * e3) + mu  # the normal matrix of (t, v)
    f, g = d * N, d * e3 * K - d * e1 * N
    det = p * r - q * q
    thrust_diff, ballast_diff = (r * f - q * g) / det, (p * g - q * f) / det
    return (
        0.5 * (thrust_sum - thrust_diff),
        0.5 * (thrust_sum + thrust_diff),
        0.5 * (ballast_sum + ballast_diff),
        0.5 * (ballast_sum - ballast_diff),
    )


def allocate(
    tau: Array,
    phi: float,
    theta: float,
    d_hd: float,
    thrust_max: float,
    ballast_max: float,
    gains: tuple[float, float, float, float] | None = None,
    sliding_mass: SlidingMass | None = None,
) -> Allocation:
    """u for the wrench tau [N, N m] at roll phi and pitch theta [rad]; d_hd [m], limits [N], the
    drives' gains [T_L, T_R, b_L, b_R] [-] (None: all 1); with a `sliding_mass`, its set-point for
    the pitch moment tau[4]."""
    ct = math.cos(theta)
    up = (-math.sin(theta), ct * math.sin(phi), ct * math.cos(phi))
    e1, _, e3 = up
    d = d_hd
    X, Z, K, N = (float(tau[i]) for i in ACTUATED_ROWS)
    singular = abs(e3) < SINGULAR_E3
    if singular:
        u = list(damped_allocation(X, Z, K, N, e1, e3, d))
    else:  # the four actuated rows of the B(eta) table, solved exactly
        ballast_sum = Z / e3  # b_L + b_R
        ballast_diff = K / (d * e3)  # b_L - b_R
        thrust_sum = X - e1 * ballast_sum  # T_L + T_R
        thrust_diff = N / d + e1 * ballast_diff  # T_R - T_L
        u = [
            0.5 * (thrust_sum - thrust_diff),
            0.5 * (thrust_sum + thrust_diff),
            0.5 * (ballast_sum + ballast_diff),
            0.5 * (ballast_sum - ballast_diff),
        ]
    if gains is not None:
        u = [ui / gain for ui, gain in zip(u, gains, strict=True)]
    limits = (thrust_max, thrust_max, ballast_max, ballast_max)
    clipped = [min(max(ui, -limit), limit) for ui, limit in zip(u, limits, strict=True)]
    saturated = (clipped[0] != u[0], clipped[1] != u[1], clipped[2] != u[2], clipped[3] != u[3])
    produced = clipped if gains is None else [ui * gain for ui, gain in zip(clipped, gains, strict=True)]
    realised = np.array(input_wrench(up, d, produced))
    mass_command, mass_saturated = 0.0, False
    if sliding_mass is not None:
        mass_command, mass_saturated = sliding_mass.position_for(float(tau[4]), e3)
        realised[4] += sliding_mass.moment(mass_command, e3)
    return Allocation(
        u=np.array(clipped),
        saturated=saturated,
        singular=singular,
        realised=realised,
        unrealised=np.asarray(tau, dtype=float) - realised,
        mass_command=mass_command,
        mass_saturated=mass_saturated,
    )
