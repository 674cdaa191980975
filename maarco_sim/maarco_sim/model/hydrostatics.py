"""How much of MAARCO is under water, and where the centre of buoyancy is (docs/realism.md, the
surface), ROS-free.

The console (a prolate spheroid, semi-axes a_cc along x and b_cc) and each drive (a cylinder of
radius r_hd and length l_hd at y = +-d_hd) are cut into `slices` discs along body x; the bodies'
geometric centres are at derivation.body_heights in base_link: z = +z_b (the CM sits z_b below
them) unless drive_mount_z lowers the drives, the hull's centroid staying at z_b. A disc of radius R whose
centre lies a signed distance delta below the waterline, measured in the disc's own plane, has

    A = R^2 acos(-delta / R) + delta sqrt(R^2 - delta^2)            under water, and its centroid
    xi = -2/3 (R^2 - delta^2)^(3/2) / A                               along the disc's up direction.

The water surface is the plane z = surface_z of `odom`; a body point P is at height z + e . P, e the
world up in body axes. The immersed fraction of each body scales its added mass, drag and (for a
drive) thrust. The buoyancy is the trim's, m_T g, times the immersed fraction of the whole displaced
volume, at the immersed centroid: fully submerged that is exactly the paper's B at (0, 0, z_b)
(the sliced volume exceeds the trim's m_T / rho by 0.15 %, spread evenly).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from maarco_sim.model.derivation import body_heights
from maarco_sim.model.params import VehicleParams

BODIES = ("console", "drive left", "drive right")


@dataclasses.dataclass(frozen=True)
class Immersion:
    """The vehicle's wetted state at one pose."""

    fractions: tuple[float, float, float]  # immersed volume fraction of the console, drive left, drive right
    volume_fraction: float  # of the whole displaced volume
    centre: tuple[float, float, float]  # centre of buoyancy in base_link [m]
    drive_centres_wet: tuple[bool, bool]  # each drive's centre under water (it can flood)


SUBMERGED_FRACTIONS = (1.0, 1.0, 1.0)


class SlicedHull:
    """The discs of the three bodies, in base_link."""

    def __init__(self, params: VehicleParams, slices: int) -> None:
        p = params
        if slices < 1:
            raise ValueError(f"hydrostatic_slices must be at least 1, got {slices}")
        centres, radii, lengths, bodies = [], [], [], []
        console_z, drive_z = body_heights(p)
        width = 2.0 * p.a_cc / slices
        for k in range(slices):  # the console, midpoints of equal slices
            c = -p.a_cc + (k + 0.5) * width
            centres.append((c, 0.0, console_z))
            radii.append(p.b_cc * math.sqrt(max(0.0, 1.0 - (c / p.a_cc) ** 2)))
            lengths.append(width)
            bodies.append(0)
        width = p.l_hd / slices
        for body, y in ((1, p.d_hd), (2, -p.d_hd)):
            for k in range(slices):
                centres.append((-0.5 * p.l_hd + (k + 0.5) * width, y, drive_z))
                radii.append(p.r_hd)
                lengths.append(width)
                bodies.append(body)
        self.centres = np.array(centres)
        self.radii = np.array(radii)
        self.radii_squared = self.radii**2
        self.full_areas = math.pi * self.radii_squared
        self.volumes = math.pi * self.radii**2 * np.array(lengths)  # each disc's full volume [m^3]
        self.lengths = np.array(lengths)
        self.bodies = np.array(bodies)
        self.body_volumes = self.volumes.reshape(3, -1).sum(axis=1)  # the bodies' discs are contiguous
        self.total_volume = float(self.volumes.sum())
        self.drive_centres = (np.array([0.0, p.d_hd, drive_z]), np.array([0.0, -p.d_hd, drive_z]))
        # no point of the hull is further than this from the origin: beyond it, fully wet or dry
        self.reach = float(np.max(np.linalg.norm(self.centres, axis=1) + self.radii))
        self.z_b = p.z_b

    def immersion(self, height: float, up: tuple[float, float, float], surface_z: float) -> Immersion:
        """The immersion with the origin at world height `height` [m] and world up e in body axes."""
        depth_of_origin = surface_z - height
        if depth_of_origin >= self.reach:  # deep: every slice is under water
            return Immersion(SUBMERGED_FRACTIONS, 1.0, (0.0, 0.0, self.z_b), (True, True))
        e = np.array(up)
        if depth_of_origin <= -self.reach:  # clear of the water
            return Immersion((0.0, 0.0, 0.0), 0.0, (0.0, 0.0, self.z_b), (False, False))
        depth = depth_of_origin - self.centres @ e  # of each disc centre below the surface [m]
        s = math.hypot(e[1], e[2])  # the disc plane's share of the vertical
        r = self.radii
        if s < 1e-9:  # standing on end: each disc is wholly wet or dry
            area = self.full_areas * (depth > 0.0)
            xi_volume = 0.0
        else:
            delta = np.minimum(np.maximum(depth / s, -r), r)
            root = np.sqrt(np.maximum(self.radii_squared - delta * delta, 0.0))
            area = self.radii_squared * np.arccos(-delta / r) + delta * root
            # sum over the discs of xi * volume, xi = -2/3 root^3 / area: the area cancels
            xi_volume = float(-2.0 / 3.0 * (root**3 @ self.lengths))
        volume = area * self.lengths
        fractions_array = volume.reshape(3, -1).sum(axis=1) / self.body_volumes
        immersed = float(volume.sum())
        if immersed <= 0.0:
            centre = (0.0, 0.0, self.z_b)
        else:
            cx, cy, cz = (volume @ self.centres).tolist()
            lift = xi_volume / s if s >= 1e-9 else 0.0  # along the discs' in-plane up, (0, e1, e2) / s
            centre = (cx / immersed, (cy + lift * e[1]) / immersed, (cz + lift * e[2]) / immersed)
        fractions = (float(fractions_array[0]), float(fractions_array[1]), float(fractions_array[2]))
        wet = [bool(depth_of_origin - float(c @ e) > 0.0) for c in self.drive_centres]
        return Immersion(fractions, immersed / self.total_volume, centre, (wet[0], wet[1]))
