"""The screws and the belly on the ground (docs/terrain.md), ROS-free: the slow reference, written
as vectors; the simulator and the batch run the same equations compiled (batch_kernel._ground_wrench),
held to this by test_ground_contact.py.

Each drive is cut into SEGMENTS along its axis. A segment is a drum of radius R = r_hd + h_b (the
blades' tips) at (x_k, +-d_hd, z_b + drive_mount_z) in base_link; its point nearest the ground, L,
sinks by delta along the ground's normal n. On a deformable ground Bekker's pressure
p = k z^n (k = k_c / l_hd + k_phi) acts over the sunk arc, so the segment of length dl carries

    N_s = dl k 2 R^(n+1) int_0^theta0 (cos t - cos theta0)^n cos t dt,   cos theta0 = max(1 - delta / R, 0)

(the whole arc bears: a drum at rest, or moving along its axis, presses the soil on both sides of
its lowest line). The integral, R^(n+1) F(delta / R), is tabulated per material at ARC_POINTS
sinkages (arc_table, by a Gauss-Legendre quadrature) and interpolated, within 2e-4 of F, so that a
step costs one power per segment. On a rigid ground (ice) N_s = k_ice (dl / l_hd) delta. Hunt and Crossley's
damping, N = max(0, N_s (1 + lambda delta_dot)), keeps a 5 ms RK4 step stable and starts at zero.

In the tangent plane the drum's surface at L slides over the ground at v_rel = v_L + Omega_i R e_c
(v_L the body's velocity there, Omega_i = h_i 2 pi n_i the drum's spin about body x, h the hand:
-1 left, +1 right, so that positive rates drive forward; e_c = a x d the drum's circumferential
direction at L). The blade crosses L along t ~ p a_t + h 2 pi R e_c (a_t the axis in the plane),
b = t x n across it:

- across the blade the soil's strength S = c A + N tan(phi) (A = chord x dl; ice: S = mu_b N) is
  mobilised by the shear displacement j of the soil leaving the patch: dj/dt = v_b - j / T, T the
  time a soil element stays under the patch (l_hd over the axial speed, the chord over the
  sideways one), F_b = -S Phi(j / K) sign(j), Phi(chi) = 1 - (1 - e^-chi) / chi. At a steady slip s
  over a patch of length l, j = s l and F_b = S [1 - K / (s l) (1 - e^(-s l / K))]: Wong's
  integral of Janosi and Hanamoto's law; at rest j holds like a spring (a parked rover holds);
- along the blade the drum slides with Dahl's friction: dz/dt = v_t - |v_t| z / z_max,
  F_t = -mu_t N z / z_max (Coulomb's mu_t N while sliding; it holds at rest);
- the rut: the compaction resistance k delta^(n+1) / (n + 1) per metre of width opposes the
  segment's motion, over the chord when it moves along its axis and over dl when it rolls sideways.

On an ice sheet the ground is the face on the vehicle's side of the sheet's mid-surface, its top
(normal up) or its underside (normal down: L is then the drum's point nearest the ice above), each
of its own material (the top may be snow on the ice: GroundSettings.underside); on the ground a
region's material where it holds the contact (GroundSettings.material_at). Each
segment and the belly meet the plane under their centre (GroundSettings.contact_plane): on a
lead's edge the tangent plane of its cone, over open water nothing.

The console's belly (the spheroid's lowest point) bears as a paraboloid of radii a^2 / b and b,
N_s = k 2 pi sqrt(rho_x rho_y) delta^(n+1) / (n + 1) (k for its width 2 b_cc), slides with Dahl's
friction in two directions, and ploughs its own rut.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np

from maarco_sim.model.derivation import body_heights
from maarco_sim.model.ground_layout import (
    ARC_POINTS,
    ARC_QUADRATURE,
    ARC_SINKAGE_MAX,
    BELLY_ROW,
    GROUND_ROWS,
    SEGMENTS,
    SHEAR_ROW,
)
from maarco_sim.model.kinematics import Array, rotation_from_quaternion
from maarco_sim.model.params import VehicleParams
from maarco_sim.model.terrain import GroundSettings, Material

HANDS = (-1.0, 1.0)  # left, right: the drum's spin about body x is h 2 pi n


def mobilised(chi: float) -> float:
    """Phi(chi) = 1 - (1 - e^-chi) / chi: the mean of 1 - e^(-j/K) over j from 0 to chi K."""
    if chi < 1e-4:
        return chi / 2.0 - chi * chi / 6.0
    return 1.0 - (1.0 - math.exp(-chi)) / chi


def mobilised_slope(chi: float) -> float:
    """dPhi/dchi = (1 - e^-chi (1 + chi)) / chi^2 (1/2 at 0, 0 at saturation)."""
    if chi < 1e-4:
        return 0.5 - chi / 3.0
    return (1.0 - math.exp(-chi) * (1.0 + chi)) / (chi * chi)


def shear_force(strength: float, j: float, j_rate: float, k: float, damping: float) -> float:
    """The soil's resistance [N] to a shear displacement j [m] (growing at j_rate [m/s]) across the
    blade: S Phi(|j| / K) sign(j), plus LuGre's damping sigma_1 dj/dt with sigma_1 = damping
    sqrt(k_t), k_t = S Phi'(|j| / K) / K the tangent stiffness (0 in a steady slip, so that Wong's
    law holds there; `damping` = 2 zeta sqrt(m) [kg^0.5]), within +-S."""
    chi = abs(j) / k
    stiffness = strength * mobilised_slope(chi) / k
    force = math.copysign(strength * mobilised(chi), j) + damping * math.sqrt(stiffness) * j_rate
    return min(max(force, -strength), strength)


def friction_force(limit: float, z: float, z_rate: float, z_max: float, damping: float) -> float:
    """Dahl's friction [N] at the displacement z [m] (growing at z_rate [m/s]): limit z / z_max,
    plus the damping of its tangent stiffness (limit / z_max) (1 - |z| / z_max), which fades as
    it slides, within +-limit."""
    stiffness = limit / z_max * (1.0 - min(abs(z) / z_max, 1.0))
    force = limit * z / z_max + damping * math.sqrt(stiffness) * z_rate
    return min(max(force, -limit), limit)


def arc_integral_exact(sinkage: float, n: float) -> float:
    """F(zeta) = 2 int_0^theta0 (cos t - cos theta0)^n cos t dt, cos theta0 = max(1 - zeta, 0): the
    integral of z^n over the sunk arc of a drum of radius 1 sunk by zeta (z the local sinkage; a
    drum of radius R sunk by delta gives R^(n+1) F(delta / R)). By ARC_QUADRATURE Gauss-Legendre
    nodes in w, t = theta0 (1 - w^2), which makes the integrand smooth where the arc meets the
    ground; to 1e-9 of an adaptive quadrature."""
    c0 = 1.0 - sinkage
    theta0 = math.acos(max(c0, 0.0))
    nodes, weights = _gauss_legendre()
    w = 0.5 * (nodes + 1.0)
    t = theta0 * (1.0 - w * w)
    integrand = np.clip(np.cos(t) - c0, 0.0, None) ** n * np.cos(t) * 2.0 * theta0 * w
    return 2.0 * float(0.5 * weights @ integrand)


@functools.cache
def _gauss_legendre() -> tuple[Array, Array]:
    """ARC_QUADRATURE Gauss-Legendre nodes and weights on [-1, 1]."""
    nodes, weights = np.polynomial.legendre.leggauss(ARC_QUADRATURE)
    return nodes, weights


@functools.cache
def arc_table(n: float) -> tuple[float, ...]:
    """G(zeta) = F(zeta) / zeta^(n + 1/2) at the ARC_POINTS sinkages from 0 to ARC_SINKAGE_MAX: smooth
    (F's endpoint behaviour divided out), so that a straight line between points is within 2e-4 of
    F. At 0 its limit, 2 sqrt(2) J(n), J(n) = sqrt(pi) Gamma(n + 1) / (2 Gamma(n + 3/2))."""
    step = ARC_SINKAGE_MAX / (ARC_POINTS - 1)
    first = 2.0 * math.sqrt(2.0) * math.sqrt(math.pi) * math.gamma(n + 1.0) / (2.0 * math.gamma(n + 1.5))
    return (first, *(arc_integral_exact(k * step, n) / (k * step) ** (n + 0.5) for k in range(1, ARC_POINTS)))


def arc_integral(sinkage: float, n: float, table: tuple[float, ...]) -> float:
    """F(zeta) from the table (arc_table(n)): zeta^(n + 1/2) times G interpolated linearly
    (extrapolated from the last two points beyond ARC_SINKAGE_MAX)."""
    position = sinkage / (ARC_SINKAGE_MAX / (ARC_POINTS - 1))
    k = min(int(position), ARC_POINTS - 2)
    g = table[k] + (position - k) * (table[k + 1] - table[k])
    return math.pow(sinkage, n + 0.5) * g


def tow_pull(rotation: Array, velocity: Array, force: float, slip_speed: float) -> Array:
    """A load towed behind on the ground (a sled, its sliding friction F [N]): the pull on the
    vehicle in base_link [N], -F s h at the origin, with h body x made level (odom) and s =
    u_h / sqrt(u_h^2 + v_e^2) the sign of the speed along it u_h [m/s] regularised over the
    contact's slip_speed v_e: the sled's Coulomb friction, which only takes work out."""
    heading = rotation[:, 0] * np.array([1.0, 1.0, 0.0])
    level = float(np.linalg.norm(heading))
    if level < 1e-9:  # standing on end: no heading to pull along
        return np.zeros(3)
    heading /= level
    speed = float((rotation @ velocity) @ heading)
    pull: Array = rotation.T @ (-force * speed / math.sqrt(speed * speed + slip_speed * slip_speed) * heading)
    return pull


@dataclasses.dataclass
class DriveContact:
    """What one drive feels of the ground: in contact, load N [N], deepest sinkage [m], slip [-]
    (0 rolling as the blade says, 1 spinning in place; load-weighted) and the ground's torque on
    the drum about its axis [N m] (what loads the motor)."""

    contact: bool = False
    load: float = 0.0
    sinkage: float = 0.0
    slip: float = 0.0
    torque: float = 0.0


@dataclasses.dataclass
class GroundReport:
    """The contact's outcome at a state: the wrench on the vehicle in base_link [N, N m], the shear
    states' rates (GROUND_ROWS), each drive's contact and the belly's load [N]."""

    wrench: Array
    rates: Array
    drives: tuple[DriveContact, DriveContact]
    belly_load: float


@dataclasses.dataclass(frozen=True)
class MaterialTerms:
    """What the contact computes once of a material for this vehicle's drums and belly."""

    material: Material
    drive_modulus: float  # k for the drums' width b = l_hd [N/m^(n+2)]
    belly_modulus: float  # k for the console's width 2 b_cc
    arc_table: tuple[float, ...]  # arc_table(n)
    spring_scale: float  # a segment's push per F(delta / R): dl k R^(n+1) [N]
    rut_scale: float  # the rut's resistance per (delta / R)^(n+1): k R^(n+1) / (n + 1) [N/m]

    @classmethod
    def of(cls, m: Material, params: VehicleParams) -> MaterialTerms:
        radius, segment = params.r_hd + params.blade_height, params.l_hd / SEGMENTS
        drive = m.modulus(params.l_hd)
        power = radius ** (m.n + 1.0)
        return cls(
            m, drive, m.modulus(2.0 * params.b_cc), arc_table(m.n), segment * drive * power, drive * power / (m.n + 1.0)
        )


class GroundContact:
    """The ground's push and traction on the vehicle (the module docstring's equations)."""

    def __init__(self, params: VehicleParams, settings: GroundSettings, lead: float, mass: float) -> None:
        """`lead`: the screws' advance per revolution p [m/rev]; `mass`: the vehicle's, m_T [kg]."""
        self.params, self.settings, self.lead = params, settings, lead
        p = params
        self.radius = p.r_hd + p.blade_height  # R [m]
        self.console_z, self.drive_z = body_heights(p)  # the console's centre and the drive axes in base_link [m]
        self.segment = p.l_hd / SEGMENTS  # dl [m]
        self.top = MaterialTerms.of(settings.material, p)  # the ground's, or an ice sheet's top's
        self.underside = MaterialTerms.of(settings.underside, p)  # an ice sheet's underside's
        self.regions = tuple(MaterialTerms.of(region.material, p) for region in settings.regions)
        self._terms = {t.material: t for t in (*self.regions, self.underside, self.top)}  # by material
        # the shear states' damping 2 zeta sqrt(m) [kg^0.5], m the vehicle's mass shared over its patches
        self.damping = 2.0 * settings.contact.shear_damping_ratio * math.sqrt(mass / (2 * SEGMENTS))

    def _tangential(
        self,
        terms: MaterialTerms,
        normal: float,
        area: float,
        v_rel: Array,
        b: Array,
        t: Array,
        j: float,
        z: float,
        relax: float,
    ) -> tuple[float, float, float, float]:
        """(F_b, F_t, dj/dt, dz/dt) of one patch."""
        m, c = terms.material, self.settings.contact
        strength = m.blade_bite * normal if m.rigid else m.cohesion * area + normal * math.tan(m.friction_angle)
        v_b, v_t = float(v_rel @ b), float(v_rel @ t)
        j_rate, z_rate = v_b - relax * j, v_t - abs(v_t) * z / c.friction_displacement
        return (
            -shear_force(strength, j, j_rate, m.shear_modulus, self.damping),
            -friction_force(m.sliding_friction * normal, z, z_rate, c.friction_displacement, self.damping),
            j_rate,
            z_rate,
        )

    def _rut(self, terms: MaterialTerms, depth: float) -> float:
        """The compaction resistance per metre of the drums' rut width, k delta^(n+1) / (n + 1) [N/m] (0 on ice)."""
        m = terms.material
        return 0.0 if m.rigid else terms.rut_scale * math.pow(depth / self.radius, m.n + 1.0)

    def _resisting(self, speed: float) -> float:
        """-speed / sqrt(speed^2 + v_e^2): the compaction's direction, smooth through rest."""
        v_e = self.settings.contact.slip_speed
        return -speed / math.sqrt(speed * speed + v_e * v_e)

    def evaluate(self, x: Array | list[float]) -> GroundReport:
        """The contact at the state x (the kernel's rows: p, q, nu, ..., n_L, n_R at 15:17, the
        shear states from SHEAR_ROW)."""
        x = np.asarray(x, dtype=float)
        p, c = self.params, self.settings.contact
        rotation: Array = np.array(rotation_from_quaternion(x[3:7].tolist()))
        v, w = x[7:10], x[10:13]
        force, moment = np.zeros(3), np.zeros(3)
        rates = np.zeros(GROUND_ROWS)
        drives = (DriveContact(), DriveContact())
        axis = np.array([1.0, 0.0, 0.0])
        for i, (y, hand) in enumerate(zip((p.d_hd, -p.d_hd), HANDS, strict=True)):
            spin = hand * 2.0 * math.pi * x[15 + i]  # Omega_i [rad/s]
            report = drives[i]
            weighted_slip = weighted_spin = 0.0
            for k in range(SEGMENTS):
                row_j, row_z = i * SEGMENTS + k, SEGMENTS * 2 + i * SEGMENTS + k
                j, z = x[SHEAR_ROW + row_j], x[SHEAR_ROW + row_z]
                centre = np.array([-0.5 * p.l_hd + (k + 0.5) * self.segment, y, self.drive_z])
                face = self._plane(x, rotation, centre)
                if face is None:  # over open water
                    rates[row_j], rates[row_z] = -j / c.lift_time_constant, -z / c.lift_time_constant
                    continue
                n, height0, terms = face
                m = terms.material
                across = math.hypot(n[1], n[2])
                if across < 1e-9:  # standing on end: the drum's side does not face the ground
                    rates[row_j], rates[row_z] = -j / c.lift_time_constant, -z / c.lift_time_constant
                    continue
                down = -np.array([0.0, n[1], n[2]]) / across  # d: from the axis toward the ground
                e_c = np.cross(axis, down)
                a_t = np.cross(e_c, n)
                point = centre + self.radius * down  # L
                depth = -(height0 + float(n @ point))
                if depth <= 0.0:
                    rates[row_j], rates[row_z] = -j / c.lift_time_constant, -z / c.lift_time_constant
                    continue
                v_point = v + np.cross(w, point)
                depth_rate = -float(n @ v_point)
                if m.rigid:
                    spring = c.ice_stiffness * self.segment / p.l_hd * depth
                else:
                    spring = terms.spring_scale * arc_integral(depth / self.radius, m.n, terms.arc_table)
                normal = max(0.0, spring * (1.0 + c.normal_damping * depth_rate))
                c0 = max(1.0 - depth / self.radius, 0.0)
                chord = 2.0 * self.radius * math.sqrt(1.0 - c0 * c0)  # 2 R sin(theta0)
                v_spin = spin * self.radius * e_c
                v_rel = v_point + v_spin
                v_rel = v_rel - float(n @ v_rel) * n
                blade = self.lead * a_t + hand * 2.0 * math.pi * self.radius * e_c
                t = blade / np.linalg.norm(blade)
                b = np.cross(t, n)
                v_axial, v_side = float(v_point @ a_t), float(v_point @ e_c)
                relax = max(abs(v_axial) / p.l_hd, abs(v_side) / max(chord, p.blade_height))
                f_b, f_t, rates[row_j], rates[row_z] = self._tangential(
                    terms, normal, chord * self.segment, v_rel, b, t, j, z, relax
                )
                rut = self._rut(terms, depth)
                f_axial = self.segment / p.l_hd * chord * rut * self._resisting(v_axial)
                f_side = self.segment * rut * self._resisting(v_side)
                f = normal * n + f_b * b + f_t * t + f_axial * a_t + f_side * e_c
                force += f
                moment += np.cross(point, f)
                report.contact = True
                report.load += normal
                report.sinkage = max(report.sinkage, depth)
                report.torque += float(np.cross(self.radius * down, f) @ axis)
                weighted_slip += normal * float(v_rel @ b)
                weighted_spin += normal * float(v_spin @ b)
            report.slip = weighted_slip / weighted_spin if abs(weighted_spin) > 1e-12 else 0.0
        belly_load = self._belly(x, rotation, force, moment, rates)
        if self.settings.tow_force > 0.0:  # a towed load's pull, at the origin
            force += tow_pull(rotation, v, self.settings.tow_force, c.slip_speed)
        return GroundReport(np.concatenate([force, moment]), rates, drives, belly_load)

    def _plane(self, x: Array, rotation: Array, centre: Array) -> tuple[Array, float, MaterialTerms] | None:
        """The plane that the contact of a body point (a segment's centre on its axis, the console's;
        base_link [m]) meets, as its normal in base_link and the body origin's height along it
        [m], and the material there; None over open water (GroundSettings.contact_plane,
        material_at)."""
        world = x[0:3] + rotation @ centre
        z, wx, wy = float(x[2]), float(world[0]), float(world[1])
        plane = self.settings.contact_plane(z, wx, wy)
        if plane is None:
            return None
        return (
            rotation.T @ np.array(plane.g),
            plane.height(x[0:3].tolist()),
            self._terms[self.settings.material_at(z, wx, wy)],
        )

    def _belly(self, x: Array, rotation: Array, force: Array, moment: Array, rates: Array) -> float:
        """The console's belly: its push, friction and rut added to force and moment; its Dahl
        states' rates into rates; its load [N]."""
        p, c = self.params, self.settings.contact
        a, b = p.a_cc, p.b_cc
        row = BELLY_ROW - SHEAR_ROW
        states = x[BELLY_ROW : BELLY_ROW + 2]
        face = self._plane(x, rotation, np.array([0.0, 0.0, self.console_z]))
        if face is None:  # over open water
            rates[row : row + 2] = -states / c.lift_time_constant
            return 0.0
        n, height0, terms = face
        m = terms.material
        scale = np.array([a, b, b])
        point = -(scale**2) * n / np.linalg.norm(scale * n) + np.array([0.0, 0.0, self.console_z])
        depth = -(height0 + float(n @ point))
        across = math.hypot(n[1], n[2])
        if depth <= 0.0 or across < 1e-9:
            rates[row : row + 2] = -states / c.lift_time_constant
            return 0.0
        v_point = x[7:10] + np.cross(x[10:13], point)
        depth_rate = -float(n @ v_point)
        rut = 0.0 if m.rigid else terms.belly_modulus * depth ** (m.n + 1.0) / (m.n + 1.0)
        # a paraboloid of radii a^2 / b (along x) and b (across): 2 pi sqrt(a^2 / b * b) = 2 pi a
        spring = c.ice_stiffness * depth if m.rigid else 2.0 * math.pi * a * rut
        normal = max(0.0, spring * (1.0 + c.normal_damping * depth_rate))
        down = -np.array([0.0, n[1], n[2]]) / across
        along = np.cross(np.cross(np.array([1.0, 0.0, 0.0]), down), n)  # body x in the plane
        f = normal * n
        # each direction of motion meets the rut's width across it: the chord of curvature b, then a^2 / b
        for k, (tangent, curvature) in enumerate(((along, b), (np.cross(n, along), a * a / b))):
            width = 2.0 * math.sqrt(min(2.0 * curvature * depth, curvature * curvature))
            speed = float(v_point @ tangent)
            rates[row + k] = speed - abs(speed) * states[k] / c.friction_displacement
            friction = friction_force(
                m.sliding_friction * normal, states[k], rates[row + k], c.friction_displacement, self.damping
            )
            f = f + (width * rut * self._resisting(speed) - friction) * tangent
        force += f
        moment += np.cross(point, f)
        return normal
