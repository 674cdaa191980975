"""The sea floor (docs/realism.md): a horizontal plane the vehicle rests on and cannot pass, ROS-free.

A stiff spring-damper pushes up at each body's lowest point below the floor: the console
(a spheroid, semi-axes a_cc along x and b_cc, centred at (0, 0, z_cc)) and each drive (a cylinder of
radius r_hd and length l_hd at (0, +-d_hd, z_d)), both at derivation.body_heights (z_b unless the
drives are mounted lower). With e the world up in body axes, a body point P
is at height z + e . P; the lowest point of the spheroid is c - A^2 e / |A e| (A = diag(a, b, b)),
that of a drive c + (-sign(e_x) l/2, -r e_y / s, -r e_z / s) with s = |(e_y, e_z)|. Each pushes with
F = max(0, k delta - c delta_dot) along world up, delta the depth below the floor. Stiffness and
damping are assumed figures (parameters), stiff enough that the vehicle sinks in by millimetres.
"""

from __future__ import annotations

import dataclasses
import math

from maarco_sim.model.derivation import body_heights
from maarco_sim.model.params import VehicleParams

Wrench = tuple[float, float, float, float, float, float]


@dataclasses.dataclass(frozen=True)
class SeaFloorSettings:
    """sim_node's sea_floor_z, floor_stiffness and floor_damping."""

    floor_z: float  # the plane z = floor_z of odom [m]
    stiffness: float = 5000.0  # k [N/m] per contact
    damping: float = 200.0  # c [N s/m] per contact


class SeaFloor:
    """The contact wrench of the floor on the vehicle."""

    def __init__(self, params: VehicleParams, settings: SeaFloorSettings) -> None:
        self.params = params
        self.settings = settings
        p = params
        # beyond this depth below the origin no point of the hull reaches: no contact to compute
        self.reach = math.hypot(p.d_hd + p.r_hd, p.l_hd / 2.0) + abs(p.z_b) + max(p.a_cc, p.b_cc) + abs(p.drive_mount_z)
        self.console_z, self.drive_z = body_heights(p)

    def lowest_points(self, up: tuple[float, float, float]) -> list[tuple[float, float, float]]:
        """Each body's lowest point in base_link [m] for world up e."""
        p = self.params
        e1, e2, e3 = up
        a, b = p.a_cc, p.b_cc
        norm = math.sqrt((a * e1) ** 2 + (b * e2) ** 2 + (b * e3) ** 2)
        console = (-a * a * e1 / norm, -b * b * e2 / norm, self.console_z - b * b * e3 / norm)
        s = math.hypot(e2, e3)
        half = p.l_hd / 2.0
        x_end = -math.copysign(half, e1) if e1 != 0.0 else 0.0
        ry, rz = (-p.r_hd * e2 / s, -p.r_hd * e3 / s) if s > 1e-12 else (0.0, 0.0)
        drives = [(x_end, y + ry, self.drive_z + rz) for y in (p.d_hd, -p.d_hd)]
        return [console, *drives]

    def wrench(self, height: float, up: tuple[float, float, float], nu: list[float]) -> Wrench | None:
        """The floor's push [N, N m] on the vehicle at height z [m] of its origin, world up e and
        velocity nu in base_link; None while nothing touches."""
        if height - self.reach > self.settings.floor_z:
            return None
        e1, e2, e3 = up
        uu, vv, ww, pp, qq, rr = nu
        k, c = self.settings.stiffness, self.settings.damping
        fx = fy = fz = mx = my = mz = 0.0
        touching = False
        for px, py, pz in self.lowest_points(up):
            depth = self.settings.floor_z - (height + e1 * px + e2 * py + e3 * pz)
            if depth <= 0.0:
                continue
            # the point's velocity v + w x P, and its rate up the world vertical
            vx, vy, vz = uu + qq * pz - rr * py, vv + rr * px - pp * pz, ww + pp * py - qq * px
            push = max(0.0, k * depth - c * (e1 * vx + e2 * vy + e3 * vz))
            gx, gy, gz = push * e1, push * e2, push * e3
            fx, fy, fz = fx + gx, fy + gy, fz + gz
            mx, my, mz = mx + py * gz - pz * gy, my + pz * gx - px * gz, mz + px * gy - py * gx
            touching = True
        return (fx, fy, fz, mx, my, mz) if touching else None
