"""MAARCO with water in its drums and a current (docs/realism.md), in the textbook matrix form of
Fossen (2011), ROS-free. The paper's model (`dynamics.VehicleModel`) stays as it is: this is what
`realistic` runs instead.

The paper's masses are the vehicle trimmed at half fill: each drive's m_hd includes half its
cylinder of water. With V_i the water in drive i (0 to V_cyl = pi r_hd^2 l_hd) and the excess
dm_i = rho (V_i - V_cyl / 2):

    m = m_T + dm_L + dm_R,   r_g = (dm_L r_L + dm_R r_R) / m,   r_L,R = (0, +-d_hd, 0)
    I_o = the console's + each drive's solid cylinder of mass m_hd + dm_i (own terms, parallel axis)
    M_RB = [[m I, -m S(r_g)], [m S(r_g), I_o]]                                   (Fossen eq. 3.44)
    C_RB = [[m S(w), -m S(w) S(r_g)], [m S(r_g) S(w), -S(I_o w)]]                (Fossen eq. 3.60)
    M_RB nu_dot + C_RB(nu) nu + M_A nu_r_dot + C_A(nu_r) nu_r + D(nu_r) nu_r + g(eta) = tau + tau_in

with the relative velocity nu_r = nu - nu_c, nu_c = [R^T v_c; 0] for a world current v_c (held over
a step, so nu_c_dot = [nu_c x w; 0] in the body), B = m_T g at r_b = (0, 0, z_b) (the envelope is
unchanged), the weight m g at r_g, and tau the thrusts only: the ballast is the water's weight. The
pump drives each fill toward the volume that gives the commanded net buoyancy b_i,

    V_i* = clip(V_cyl / 2 - b_i / (rho g), 0, V_cyl),   V_i_dot = clip((V_i* - V_i) / tau_fill, -Q_max, Q_max),

and water taken in at rest must be brought to the drive's speed: tau_in is the force -rho V_i_dot v_i
at r_i while filling (v_i the drive centre's velocity through the water); water pumped out leaves
with the vehicle's speed and gives no force. At half fill and in still water every term is the
paper's.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np

from maarco_sim.model.derivation import body_hydrodynamics
from maarco_sim.model.dynamics import VehicleModel, input_wrench
from maarco_sim.model.hydrostatics import SUBMERGED_FRACTIONS as SUBMERGED
from maarco_sim.model.hydrostatics import Immersion, SlicedHull
from maarco_sim.model.integrator import rk4_step
from maarco_sim.model.kinematics import Array, rotation_from_quaternion, skew
from maarco_sim.model.screw_drives import ScrewDrives, ScrewSettings
from maarco_sim.model.sea_floor import SeaFloor, SeaFloorSettings, Wrench


@dataclasses.dataclass(frozen=True)
class SurfaceSettings:
    """The water surface (sim_node's surface_z and hydrostatic_slices)."""

    surface_z: float = 2.0  # the plane z = surface_z of odom [m]
    slices: int = 24  # discs per body


@dataclasses.dataclass(frozen=True)
class PumpSettings:
    """The ballast pumps (sim_node's fill_time_constant and pump_flow_max)."""

    fill_time_constant: float = 0.5  # tau_fill [s]
    pump_flow_max: float = 5e-5  # Q_max [m^3/s] (3 L/min)


class WaterBallastModel:
    """The equation of motion of one parameter set with variable fills and a current. With
    `water=False` the fills stay at half and the ballast is the paper's ideal force (a current
    without water ballast)."""

    def __init__(
        self,
        model: VehicleModel,
        pumps: PumpSettings,
        water: bool = True,
        surface: SurfaceSettings | None = None,
        screws: ScrewSettings | None = None,
        floor: SeaFloorSettings | None = None,
    ) -> None:
        """With `surface`, the sliced hydrostatics near it (maarco_sim.model.hydrostatics): the
        scalar form then scales each body's added mass, drag and thrust with its immersion. With
        `screws`, the thrust comes from the screws' rotation (maarco_sim.model.screw_drives); with
        `floor`, the sea floor holds it up (maarco_sim.model.sea_floor)."""
        self.model = model
        self.screws = ScrewDrives(screws, model.coeff.thrust_max) if screws is not None else None
        self.floor = SeaFloor(model.params, floor) if floor is not None else None
        self.pumps = pumps
        self.water = water
        p, c = model.params, model.coeff
        self.surface = surface
        self.hull = SlicedHull(p, surface.slices) if surface is not None else None
        self.console_hydro, self.drive_hydro = body_hydrodynamics(p)
        self.v_cyl = math.pi * p.r_hd**2 * p.l_hd  # [m^3]
        self.rho, self.g, self.d = p.rho, p.g, p.d_hd
        self.m_T = c.m_T
        self.buoyancy = c.weight  # B = m_T g [N]
        self.r_b = np.array([0.0, 0.0, p.z_b])
        self.drive_positions = (np.array([0.0, p.d_hd, 0.0]), np.array([0.0, -p.d_hd, 0.0]))
        self.m_a = -np.diag([c.X_udot, c.Y_vdot, c.Z_wdot, c.K_pdot, c.M_qdot, c.N_rdot])
        # for the scalar form: the console's inertia and each drive's per kg of its mass
        hd_y = (3.0 * p.r_hd**2 + p.l_hd**2) / 12.0
        self._drive_inertia_per_kg = (p.r_hd**2 / 2.0 + p.d_hd**2, hd_y, hd_y + p.d_hd**2)
        self.console_inertia = np.array(
            [
                p.m_cc * 2.0 * p.b_cc**2 / 5.0,
                p.m_cc * (p.a_cc**2 + p.b_cc**2) / 5.0,
                p.m_cc * (p.a_cc**2 + p.b_cc**2) / 5.0,
            ]
        )
        for i, name in enumerate(("I_xx", "I_yy", "I_zz")):
            if name in p.coefficients:  # a calibrated total: the console has what the drives leave
                self.console_inertia[i] = p.coefficients[name] - 2.0 * p.m_hd * self._drive_inertia_per_kg[i]
        self._console_inertia = tuple(float(i) for i in self.console_inertia)
        self._drives_mass = 2.0 * p.m_hd

    # --- mass properties ------------------------------------------------------------------------
    def excess_masses(self, fills: Array) -> Array:
        """dm_i = rho (V_i - V_cyl / 2) [kg] for fills [V_L, V_R] [m^3]."""
        return self.rho * (np.asarray(fills, dtype=float) - 0.5 * self.v_cyl)

    def mass_properties(self, fills: Array) -> tuple[float, Array, Array]:
        """(m [kg], r_g [m] in base_link, I_o = diag(I_xx, I_yy, I_zz) about the origin [kg m^2])."""
        p = self.model.params
        dm = self.excess_masses(fills)
        m = self.m_T + float(dm.sum())
        r_g = (dm[0] * self.drive_positions[0] + dm[1] * self.drive_positions[1]) / m
        inertia = self.console_inertia + float((p.m_hd + dm).sum()) * np.array(self._drive_inertia_per_kg)
        return m, r_g, np.diag(inertia)

    def rigid_body_mass(self, fills: Array) -> Array:
        """M_RB, 6x6 (Fossen eq. 3.44)."""
        m, r_g, inertia = self.mass_properties(fills)
        m_rb = np.zeros((6, 6))
        m_rb[:3, :3] = m * np.eye(3)
        m_rb[:3, 3:] = -m * skew(r_g)
        m_rb[3:, :3] = m * skew(r_g)
        m_rb[3:, 3:] = inertia
        return m_rb

    def mass_matrix(self, fills: Array) -> Array:
        """M = M_RB + M_A, 6x6, symmetric positive definite for every fill."""
        return self.rigid_body_mass(fills) + self.m_a

    # --- forces ---------------------------------------------------------------------------------
    def rigid_body_coriolis(self, fills: Array, nu: Array) -> Array:
        """C_RB(nu), 6x6 (Fossen eq. 3.60), skew-symmetric."""
        m, r_g, inertia = self.mass_properties(fills)
        w = np.asarray(nu[3:], dtype=float)
        c = np.zeros((6, 6))
        c[:3, :3] = m * skew(w)
        c[:3, 3:] = -m * skew(w) @ skew(r_g)
        c[3:, :3] = m * skew(r_g) @ skew(w)
        c[3:, 3:] = -skew(inertia @ w)
        return c

    def added_mass_coriolis(self, nu_r: Array) -> Array:
        """C_A(nu_r), 6x6 (paper eq. 7), skew-symmetric."""
        m_a = self.m_a
        a1 = m_a[:3, :3] @ np.asarray(nu_r[:3], dtype=float)
        a2 = m_a[3:, 3:] @ np.asarray(nu_r[3:], dtype=float)
        c = np.zeros((6, 6))
        c[:3, 3:] = -skew(a1)
        c[3:, :3] = -skew(a1)
        c[3:, 3:] = -skew(a2)
        return c

    def restoring(self, up: Array, fills: Array) -> Array:
        """g(eta): minus the weight m g at r_g and the buoyancy B at r_b, for world up e in body axes."""
        m, r_g, _ = self.mass_properties(fills)
        e = np.asarray(up, dtype=float)
        weight = m * self.g
        force = (self.buoyancy - weight) * e
        moment = np.cross(r_g, -weight * e) + np.cross(self.r_b, self.buoyancy * e)
        return -np.concatenate([force, moment])

    def target_fill(self, ballast: float) -> float:
        """V_i* [m^3] for a commanded net buoyancy b_i [N] (positive lighter)."""
        return min(max(0.5 * self.v_cyl - ballast / (self.rho * self.g), 0.0), self.v_cyl)

    def fill_rate(self, fill: float, target: float) -> float:
        """V_i_dot [m^3/s]: first order toward the target, limited by the pump."""
        q_max = self.pumps.pump_flow_max
        return min(max((target - fill) / self.pumps.fill_time_constant, -q_max), q_max)

    def ballast_forces(self, fills: Array) -> Array:
        """The static net buoyancy of each drive, -rho g (V_i - V_cyl / 2) [N] (what DriveState reports)."""
        return -self.g * self.excess_masses(fills)

    def acceleration(
        self,
        up: Array,
        nu: Array,
        fills: Array,
        fill_rates: Array,
        thrusts: Array,
        current_body: Array,
        ideal_ballast: Array | None = None,
    ) -> Array:
        """nu_dot [m/s^2, rad/s^2] in base_link: the equation above solved for nu_dot, for world up
        e, nu, the fills [m^3] and their rates [m^3/s], thrusts [T_L, T_R] [N], the current's
        velocity in body axes [m/s] and, without water, the ideal ballast forces [b_L, b_R] [N]."""
        nu = np.asarray(nu, dtype=float)
        w = nu[3:]
        v_c = np.asarray(current_body, dtype=float)
        nu_c = np.concatenate([v_c, np.zeros(3)])
        nu_r = nu - nu_c
        nu_c_dot = np.concatenate([np.cross(v_c, w), np.zeros(3)])
        t_l, t_r = thrusts
        tau = np.array([t_l + t_r, 0.0, 0.0, 0.0, 0.0, self.d * (t_r - t_l)])
        if ideal_ballast is not None:
            tau += input_wrench((float(up[0]), float(up[1]), float(up[2])), self.d, [0.0, 0.0, *ideal_ballast])
        for position, rate in zip(self.drive_positions, fill_rates, strict=True):
            if rate > 0.0:  # intake: the water taken in is brought to the drive's speed
                force = -self.rho * rate * (nu_r[:3] + np.cross(w, position))
                tau += np.concatenate([force, np.cross(position, force)])
        rhs = (
            tau
            - self.rigid_body_coriolis(fills, nu) @ nu
            - self.added_mass_coriolis(nu_r) @ nu_r
            - self.model.damping_matrix(nu_r) @ nu_r
            - self.restoring(up, fills)
            + self.m_a @ nu_c_dot
        )
        return np.linalg.solve(self.mass_matrix(fills), rhs)

    def body_acceleration(
        self,
        up: tuple[float, float, float],
        nu: list[float],
        fills: list[float],
        rates: list[float],
        u: list[float],
        current_body: tuple[float, float, float],
        immersion: Immersion | None = None,
        contact: Wrench | None = None,
    ) -> list[float]:
        """The same as `acceleration`, in scalars (what the integrator runs). u = [T_L, T_R, b_L,
        b_R]: b the ideal ballast forces when `water` is off, else unused. r_g lies along body y,
        so M couples only (u, r) and (w, p): two 2x2 systems and two scalars. With an `immersion`
        (near the surface) each body's added mass, drag and thrust scale with its immersed
        fraction, and the buoyancy with the immersed volume, at its centroid."""
        p, c = self.model.params, self.model.coeff
        e1, e2, e3 = up
        uu, vv, ww, pp, qq, rr = nu
        cu, cv, cw = current_body
        ur, vr, wr = uu - cu, vv - cv, ww - cw  # relative to the water
        rho, g, d = self.rho, self.g, self.d
        dm_l, dm_r = rho * (fills[0] - 0.5 * self.v_cyl), rho * (fills[1] - 0.5 * self.v_cyl)
        m = self.m_T + dm_l + dm_r
        my = d * (dm_l - dm_r)  # m y_g
        drives_mass = self._drives_mass + dm_l + dm_r  # both drives with their water [kg]
        hd_x, hd_y, hd_z = self._drive_inertia_per_kg  # each drive's (solid cylinder + parallel axis) per kg
        i_x = self._console_inertia[0] + drives_mass * hd_x
        i_y = self._console_inertia[1] + drives_mass * hd_y
        i_z = self._console_inertia[2] + drives_mass * hd_z
        qd: Sequence[float] = self.model._quadratic_drag
        ld: Sequence[float] = self.model._linear_drag
        buoyancy, (bx, by, bz) = self.buoyancy, (0.0, 0.0, p.z_b)
        t_l, t_r, b_l, b_r = u
        if immersion is None or immersion.fractions == SUBMERGED:
            xa, ya, za, ka, ma, na = -c.X_udot, -c.Y_vdot, -c.Z_wdot, -c.K_pdot, -c.M_qdot, -c.N_rdot
        else:
            f_cc, f_l, f_r = immersion.fractions
            f_hd = f_l + f_r
            cc, hd = self.console_hydro, self.drive_hydro
            xa, ya, za, ka, ma, na = [-(f_cc * a + f_hd * b) for a, b in zip(cc.added_mass, hd.added_mass, strict=True)]
            qd = [f_cc * a + f_hd * b for a, b in zip(cc.quadratic_drag, hd.quadratic_drag, strict=True)]
            vf = immersion.volume_fraction
            ld = (vf * ld[0], vf * ld[1], vf * ld[2], vf * ld[3], vf * ld[4], vf * ld[5])
            buoyancy *= immersion.volume_fraction
            bx, by, bz = immersion.centre
            if self.screws is None:
                t_l, t_r = t_l * f_l, t_r * f_r  # a screw in air gives no thrust
        screw_torque = 0.0
        if self.screws is not None:  # thrust and reaction torque from the screws' rotation and slip
            n = (self.screws.rates[0], self.screws.rates[1])
            axial = (ur - rr * d, ur + rr * d)  # each drive centre's surge through the water
            t_l_screw, t_r_screw = self.screws.thrust(n[0], axial[0]), self.screws.thrust(n[1], axial[1])
            q_l, q_r = self.screws.torques(n, axial)
            if immersion is not None and immersion.fractions != SUBMERGED:
                _, f_l, f_r = immersion.fractions
                t_l_screw, t_r_screw, q_l, q_r = t_l_screw * f_l, t_r_screw * f_r, q_l * f_l, q_r * f_r
            t_l, t_r, screw_torque = t_l_screw, t_r_screw, q_l + q_r
        # tau: thrusts along x at (0, +-d, 0), the ideal ballast along world up
        fx, fy, fz = t_l + t_r, 0.0, 0.0
        mx, my_, mz = screw_torque, 0.0, d * (t_r - t_l)
        if not self.water:
            b_sum = b_l + b_r
            fx, fy, fz = fx + e1 * b_sum, e2 * b_sum, e3 * b_sum
            mx, mz = mx + d * e3 * (b_l - b_r), mz + d * e1 * (b_r - b_l)
        for side, rate in ((1.0, rates[0]), (-1.0, rates[1])):
            if rate > 0.0:  # intake: F = -rho Vdot (v_r + w x r_i) at r_i = (0, side d, 0)
                k = -rho * rate
                gx, gy, gz = k * (ur - rr * side * d), k * vr, k * (wr + pp * side * d)
                fx, fy, fz = fx + gx, fy + gy, fz + gz
                mx, mz = mx + side * d * gz, mz - side * d * gx  # r_i x F
        # - C_RB(nu) nu: linear -m (w x v) + m w x (r_g x w); angular -m r_g x (w x v) - w x (I w)
        wxv = (qq * ww - rr * vv, rr * uu - pp * ww, pp * vv - qq * uu)
        rgxw = (my * rr / m, 0.0, -my * pp / m)  # r_g x w with r_g = (0, y_g, 0): (y r, 0, -y p)
        fx += -m * wxv[0] + m * (qq * rgxw[2] - rr * rgxw[1])
        fy += -m * wxv[1] + m * (rr * rgxw[0] - pp * rgxw[2])
        fz += -m * wxv[2] + m * (pp * rgxw[1] - qq * rgxw[0])
        mx += -my * wxv[2] - (qq * i_z * rr - rr * i_y * qq)
        my_ += -(rr * i_x * pp - pp * i_z * rr)
        mz += my * wxv[0] - (pp * i_y * qq - qq * i_x * pp)
        # - C_A(nu_r) nu_r: linear -(w x A1), angular -(v_r x A1) - (w x A2); A1 = M_A,lin v_r, A2 = M_A,ang w
        a1 = (xa * ur, ya * vr, za * wr)
        a2 = (ka * pp, ma * qq, na * rr)
        fx -= qq * a1[2] - rr * a1[1]
        fy -= rr * a1[0] - pp * a1[2]
        fz -= pp * a1[1] - qq * a1[0]
        mx -= (vr * a1[2] - wr * a1[1]) + (qq * a2[2] - rr * a2[1])
        my_ -= (wr * a1[0] - ur * a1[2]) + (rr * a2[0] - pp * a2[2])
        mz -= (ur * a1[1] - vr * a1[0]) + (pp * a2[1] - qq * a2[0])
        # - D(nu_r) nu_r
        fx += (qd[0] * abs(ur) + ld[0]) * ur
        fy += (qd[1] * abs(vr) + ld[1]) * vr
        fz += (qd[2] * abs(wr) + ld[2]) * wr
        mx += (qd[3] * abs(pp) + ld[3]) * pp
        my_ += (qd[4] * abs(qq) + ld[4]) * qq
        mz += (qd[5] * abs(rr) + ld[5]) * rr
        # - g(eta): (B - W) e; -W r_g x e + B r_b x e
        weight = m * g
        fx += (buoyancy - weight) * e1
        fy += (buoyancy - weight) * e2
        fz += (buoyancy - weight) * e3
        mx += -g * my * e3 + buoyancy * (by * e3 - bz * e2)
        my_ += buoyancy * (bz * e1 - bx * e3)
        mz += g * my * e1 + buoyancy * (bx * e2 - by * e1)
        if contact is not None:  # the sea floor's push (maarco_sim.model.sea_floor)
            fx, fy, fz = fx + contact[0], fy + contact[1], fz + contact[2]
            mx, my_, mz = mx + contact[3], my_ + contact[4], mz + contact[5]
        # + M_A nu_c_dot, nu_c_dot = v_c x w
        fx += xa * (cv * rr - cw * qq)
        fy += ya * (cw * pp - cu * rr)
        fz += za * (cu * qq - cv * pp)
        # M nu_dot = f: (u, r) and (w, p) coupled by m y_g, v and q alone
        m00, m55, m22, m33 = m + xa, i_z + na, m + za, i_x + ka
        det_ur = m00 * m55 - my * my
        det_wp = m22 * m33 - my * my
        return [
            (m55 * fx + my * mz) / det_ur,
            fy / (m + ya),
            (m33 * fz - my * mx) / det_wp,
            (m22 * mx - my * fz) / det_wp,
            my_ / (i_y + ma),
            (m00 * mz + my * fx) / det_ur,
        ]

    def energy(self, height: float, up: Array, nu: Array, fills: Array) -> float:
        """Kinetic 1/2 nu^T M nu plus the potential of the weight and the buoyancy [J], for constant
        fills: height z [m] of the origin in odom, e = world up in body axes (the third row of R)."""
        m, r_g, _ = self.mass_properties(fills)
        e = np.asarray(up, dtype=float)
        kinetic = 0.5 * float(nu @ self.mass_matrix(fills) @ nu)
        return kinetic + m * self.g * (height + float(e @ r_g)) - self.buoyancy * (height + float(e @ self.r_b))


class WaterBallastIntegrator:
    """RK4 of the state [p, q, nu, V_L, V_R] (docs/realism.md) under u = [T_L, T_R, b_L, b_R] and
    a world current held over the step, the quaternion normalised after each step."""

    def __init__(self, plant: WaterBallastModel, dt: float) -> None:
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt must be a positive number of seconds, got {dt!r}")
        self.plant = plant
        self.dt = dt

    def derivative(
        self,
        x: list[float],
        u: list[float],
        current: tuple[float, float, float],
        stuck: tuple[bool, bool] = (False, False),
        leak: tuple[float, float] = (0.0, 0.0),
    ) -> list[float]:
        """d/dt of the 15-element state under u [N] and the world current [m/s]; a stuck drum's fill
        does not move, a leak [m^3/s] adds to the pump's flow."""
        plant = self.plant
        _, _, _, qw, qx, qy, qz, vu, vv, vw, wp, wq, wr, fill_l, fill_r = x
        (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = rotation_from_quaternion(x[3:7])
        immersion = None
        if plant.hull is not None and plant.surface is not None:
            immersion = plant.hull.immersion(x[2], (r20, r21, r22), plant.surface.surface_z)
        rates = [0.0, 0.0]
        if plant.water:
            for i, (fill, ballast) in enumerate(((fill_l, u[2]), (fill_r, u[3]))):
                rate = 0.0 if stuck[i] else plant.fill_rate(fill, plant.target_fill(ballast))
                rate += leak[i]
                if immersion is not None and not immersion.drive_centres_wet[i]:
                    rate = min(rate, 0.0)  # a drive floods only while under water; it can always pump out
                if (fill <= 0.0 and rate < 0.0) or (fill >= plant.v_cyl and rate > 0.0):
                    rate = 0.0
                rates[i] = rate
        cx, cy, cz = current
        current_body = (r00 * cx + r10 * cy + r20 * cz, r01 * cx + r11 * cy + r21 * cz, r02 * cx + r12 * cy + r22 * cz)
        contact = plant.floor.wrench(x[2], (r20, r21, r22), x[7:13]) if plant.floor is not None else None
        nu_dot = plant.body_acceleration(
            (r20, r21, r22), x[7:13], [fill_l, fill_r], rates, u, current_body, immersion, contact
        )
        return [
            r00 * vu + r01 * vv + r02 * vw,
            r10 * vu + r11 * vv + r12 * vw,
            r20 * vu + r21 * vv + r22 * vw,
            0.5 * (-qx * wp - qy * wq - qz * wr),
            0.5 * (qw * wp + qy * wr - qz * wq),
            0.5 * (qw * wq - qx * wr + qz * wp),
            0.5 * (qw * wr + qx * wq - qy * wp),
            *nu_dot,
            *rates,
        ]

    def axial_speeds(self, x: list[float], current: Array | tuple[float, float, float] | None) -> tuple[float, float]:
        """Each drive centre's surge through the water [m/s], [left, right], at the state x."""
        surge, yaw_rate = x[7], x[12]
        if current is not None:
            cx, cy, cz = (float(c) for c in current)
            rows = rotation_from_quaternion(x[3:7])
            surge -= rows[0][0] * cx + rows[1][0] * cy + rows[2][0] * cz  # the current's body x
        d = self.plant.d
        return (surge - yaw_rate * d, surge + yaw_rate * d)

    def step_list(
        self,
        x: list[float],
        u: list[float],
        h: float,
        current: Array | tuple[float, float, float],
        stuck: tuple[bool, bool] = (False, False),
        leak: tuple[float, float] = (0.0, 0.0),
    ) -> list[float]:
        """One RK4 step of h [s] (integrator.rk4_step), the fills kept within the drums; raises
        NonFiniteStateError on a non-finite result."""
        c = (float(current[0]), float(current[1]), float(current[2]))
        produced = self.plant.model.produced(u)  # the drives' gains: what they make of the commands
        y = rk4_step(lambda s: self.derivative(s, produced, c, stuck, leak), x, h, u)
        v_cyl = self.plant.v_cyl
        y[13:15] = [min(max(v, 0.0), v_cyl) for v in y[13:15]]
        return y
