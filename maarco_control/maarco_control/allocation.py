"""Allocation of a body wrench tau = [X, Y, Z, K, M, N] to u = [T_L, T_R, b_L, b_R] (docs/control.md,
Allocation).

tau = B(eta) u. The four actuated rows (X, Z, K, N) are solved exactly; where |e3| = |cos(theta)
cos(phi)| < 0.1 (on its side or nose) the system is near singular and a damped least-squares
solution is used instead. With calibrated drive gains G (force per newton commanded) the commands are
G^-1 of those forces. Then each command is clipped to its limits. Sway Y and pitch M are not
actuated: what B(eta) u does not realise of tau is reported, not treated as an error.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from maarco_sim.model import input_matrix, input_wrench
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
    realised: Array  # B(eta) u [N, N m]
    unrealised: Array  # tau - realised: Y, M and anything clipped [N, N m]


def allocate(
    tau: Array,
    phi: float,
    theta: float,
    d_hd: float,
    thrust_max: float,
    ballast_max: float,
    gains: tuple[float, float, float, float] | None = None,
) -> Allocation:
    """u for the wrench tau [N, N m] at roll phi and pitch theta [rad]; d_hd [m], limits [N], the
    drives' gains [T_L, T_R, b_L, b_R] [-] (None: all 1)."""
    ct = math.cos(theta)
    up = (-math.sin(theta), ct * math.sin(phi), ct * math.cos(phi))
    e1, _, e3 = up
    d = d_hd
    X, Z, K, N = (float(tau[i]) for i in ACTUATED_ROWS)
    singular = abs(e3) < SINGULAR_E3
    if singular:
        rows = input_matrix(up, d)[list(ACTUATED_ROWS)]
        wanted = np.array([X, Z, K, N])
        u = np.linalg.solve(rows.T @ rows + DAMPING**2 * np.eye(4), rows.T @ wanted).tolist()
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
    return Allocation(
        u=np.array(clipped),
        saturated=saturated,
        singular=singular,
        realised=realised,
        unrealised=np.asarray(tau, dtype=float) - realised,
    )
