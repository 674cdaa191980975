"""The real vehicle's equation of motion (docs/realism.md) in the textbook matrix form of Fossen
(2011), ROS-free: water in the drums, a current, the surface, the screws and the sea floor. This is
the slow reference: the simulator and the batch run the same equations compiled
(maarco_sim.model.batch_kernel), and the tests hold that kernel to `ReferenceVehicle` here. The
paper's model (`dynamics.VehicleModel`) stays as it is, and runs when every realism switch is off.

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
paper's. Near the surface each body's added mass and drag scale with its immersed fraction and the
buoyancy with the immersed volume, at its centroid (maarco_sim.model.hydrostatics).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from maarco_sim.model.derivation import body_heights, body_hydrodynamics
from maarco_sim.model.dynamics import VehicleModel, input_wrench
from maarco_sim.model.ground_contact import GroundContact
from maarco_sim.model.ground_layout import SHEAR_ROW
from maarco_sim.model.hydrostatics import SUBMERGED_FRACTIONS as SUBMERGED
from maarco_sim.model.hydrostatics import Immersion, SlicedHull
from maarco_sim.model.integrator import rk4_step
from maarco_sim.model.kinematics import Array, rotation_from_quaternion, skew
from maarco_sim.model.screw_drives import ScrewDrives, ScrewSettings, drum_inertia, motor_loads
from maarco_sim.model.sea_floor import SeaFloor, SeaFloorSettings, Wrench
from maarco_sim.model.sliding_mass import SlidingMassSettings, reaction, servo_acceleration
from maarco_sim.model.terrain import GroundSettings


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
        sliding_mass: SlidingMassSettings | None = None,
        ground: GroundSettings | None = None,
    ) -> None:
        """With `surface`, the sliced hydrostatics near it (maarco_sim.model.hydrostatics) scale each
        body's added mass, drag and thrust with its immersion. With `screws`, the thrust comes from
        the screws' rotation (maarco_sim.model.screw_drives); with `floor`, the sea floor holds it
        up (maarco_sim.model.sea_floor); with `sliding_mass`, the servo moves the vehicle's m_s
        (maarco_sim.model.sliding_mass); with `ground`, the screws drive on it
        (maarco_sim.model.ground_contact; it needs `screws`)."""
        self.sliding_mass = sliding_mass
        self.model = model
        p = model.params
        inertia = drum_inertia(p.m_hd, p.r_hd)
        self.screws = ScrewDrives(screws, model.coeff.thrust_max, inertia) if screws is not None else None
        if ground is not None and screws is None:
            raise ValueError("the ground needs the screws (sim_node's screws, on in the realistic preset)")
        if ground is not None and screws is not None:
            self.ground: GroundContact | None = GroundContact(model.params, ground, screws.lead, model.coeff.m_T)
        else:
            self.ground = None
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
        # the console's inertia and each drive's about the origin per kg of its mass [m^2]
        # (the mounts' offsets from z_b add their parallel-axis terms; z_b's own is neglected, as in the paper)
        console_z, drive_z = (z - p.z_b for z in body_heights(p))
        hd_y = (3.0 * p.r_hd**2 + p.l_hd**2) / 12.0
        self.drive_inertia_per_kg = (
            p.r_hd**2 / 2.0 + p.d_hd**2 + drive_z**2,
            hd_y + drive_z**2,
            hd_y + p.d_hd**2,
        )
        self.console_inertia = np.array(
            [
                p.m_cc * 2.0 * p.b_cc**2 / 5.0 + p.m_cc * console_z**2,
                p.m_cc * (p.a_cc**2 + p.b_cc**2) / 5.0 + p.m_cc * console_z**2,
                p.m_cc * (p.a_cc**2 + p.b_cc**2) / 5.0,
            ]
        )
        for i, name in enumerate(("I_xx", "I_yy", "I_zz")):
            if name in p.coefficients:  # a calibrated total: the console has what the drives leave
                self.console_inertia[i] = p.coefficients[name] - 2.0 * p.m_hd * self.drive_inertia_per_kg[i]

    # --- mass properties ------------------------------------------------------------------------
    def excess_masses(self, fills: Array) -> Array:
        """dm_i = rho (V_i - V_cyl / 2) [kg] for fills [V_L, V_R] [m^3]."""
        return self.rho * (np.asarray(fills, dtype=float) - 0.5 * self.v_cyl)

    def mass_properties(self, fills: Array, x_s: float = 0.0) -> tuple[float, Array, Array]:
        """(m [kg], r_g [m] in base_link, I_o = diag(I_xx, I_yy, I_zz) about the origin [kg m^2]), for
        the fills [m^3] and the sliding mass at x_s [m] along body x (sliding_mass.py)."""
        p = self.model.params
        dm = self.excess_masses(fills)
        m = self.m_T + float(dm.sum())
        moment = dm[0] * self.drive_positions[0] + dm[1] * self.drive_positions[1] + np.array([p.m_s * x_s, 0.0, 0.0])
        inertia = self.console_inertia + float((p.m_hd + dm).sum()) * np.array(self.drive_inertia_per_kg)
        inertia += p.m_s * x_s**2 * np.array([0.0, 1.0, 1.0])
        return m, moment / m, np.diag(inertia)

    def rigid_body_mass(self, fills: Array, x_s: float = 0.0) -> Array:
        """M_RB, 6x6 (Fossen eq. 3.44)."""
        m, r_g, inertia = self.mass_properties(fills, x_s)
        m_rb = np.zeros((6, 6))
        m_rb[:3, :3] = m * np.eye(3)
        m_rb[:3, 3:] = -m * skew(r_g)
        m_rb[3:, :3] = m * skew(r_g)
        m_rb[3:, 3:] = inertia
        return m_rb

    def mass_matrix(self, fills: Array, x_s: float = 0.0) -> Array:
        """M = M_RB + M_A, 6x6, symmetric positive definite for every fill."""
        return self.rigid_body_mass(fills, x_s) + self.m_a

    # --- forces ---------------------------------------------------------------------------------
    def rigid_body_coriolis(self, fills: Array, nu: Array, x_s: float = 0.0) -> Array:
        """C_RB(nu), 6x6 (Fossen eq. 3.60), skew-symmetric."""
        m, r_g, inertia = self.mass_properties(fills, x_s)
        w = np.asarray(nu[3:], dtype=float)
        c = np.zeros((6, 6))
        c[:3, :3] = m * skew(w)
        c[:3, 3:] = -m * skew(w) @ skew(r_g)
        c[3:, :3] = m * skew(r_g) @ skew(w)
        c[3:, 3:] = -skew(inertia @ w)
        return c

    def added_mass_coriolis(self, nu_r: Array, m_a: Array | None = None) -> Array:
        """C_A(nu_r), 6x6 (paper eq. 7), skew-symmetric, for the added mass m_a (deep by default)."""
        m_a = self.m_a if m_a is None else m_a
        a1 = m_a[:3, :3] @ np.asarray(nu_r[:3], dtype=float)
        a2 = m_a[3:, 3:] @ np.asarray(nu_r[3:], dtype=float)
        c = np.zeros((6, 6))
        c[:3, 3:] = -skew(a1)
        c[3:, :3] = -skew(a1)
        c[3:, 3:] = -skew(a2)
        return c

    def restoring(self, up: Array, fills: Array, immersion: Immersion | None = None, x_s: float = 0.0) -> Array:
        """g(eta): minus the weight m g at r_g and the buoyancy B at r_b, for world up e in body
        axes; near the surface B times the immersed volume fraction, at the immersed centroid."""
        m, r_g, _ = self.mass_properties(fills, x_s)
        e = np.asarray(up, dtype=float)
        weight = m * self.g
        buoyancy, r_b = self.buoyancy, self.r_b
        if immersion is not None and immersion.fractions != SUBMERGED:
            buoyancy, r_b = buoyancy * immersion.volume_fraction, np.array(immersion.centre)
        force = (buoyancy - weight) * e
        moment = np.cross(r_g, -weight * e) + np.cross(r_b, buoyancy * e)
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

    def added_mass(self, immersion: Immersion | None = None) -> Array:
        """M_A, 6x6: near the surface each body's share scales with its immersed fraction."""
        if immersion is None or immersion.fractions == SUBMERGED:
            return self.m_a
        f_cc, f_l, f_r = immersion.fractions
        cc, hd = np.array(self.console_hydro.added_mass), np.array(self.drive_hydro.added_mass)
        return -np.diag(f_cc * cc + (f_l + f_r) * hd)

    def damping(self, nu_r: Array, immersion: Immersion | None = None) -> Array:
        """D(nu_r), 6x6, so that -D nu_r is the drag: the quadratic drag of each body scaled with its
        immersed fraction, the linear damping with the immersed volume's."""
        if immersion is None or immersion.fractions == SUBMERGED:
            return self.model.damping_matrix(nu_r)
        f_cc, f_l, f_r = immersion.fractions
        cc, hd = np.array(self.console_hydro.quadratic_drag), np.array(self.drive_hydro.quadratic_drag)
        quadratic = (f_cc * cc + (f_l + f_r) * hd) * np.abs(nu_r)
        return -np.diag(quadratic + immersion.volume_fraction * np.array(self.model.params.linear_damping))

    def acceleration(
        self,
        up: Array,
        nu: Array,
        fills: Array,
        fill_rates: Array,
        thrusts: Array,
        current_body: Array,
        ideal_ballast: Array | None = None,
        immersion: Immersion | None = None,
        contact: Wrench | None = None,
        screw_torque: float = 0.0,
        sliding: tuple[float, float, float] | None = None,
    ) -> Array:
        """nu_dot [m/s^2, rad/s^2] in base_link: the equation above solved for nu_dot, for world up
        e, nu, the fills [m^3] and their rates [m^3/s], thrusts [T_L, T_R] [N], the current's
        velocity in body axes [m/s] and, without water, the ideal ballast forces [b_L, b_R] [N].
        Near the surface, an `immersion` scales the added mass, the drag and the buoyancy (the
        thrusts come scaled); the floor's `contact` wrench [N, N m] and the screws' reaction
        torque about body x [N m] add to tau; `sliding` = (x_s [m], v_s [m/s], a_s [m/s^2]) of the
        sliding mass moves the CG and adds its reaction (sliding_mass.reaction)."""
        nu = np.asarray(nu, dtype=float)
        w = nu[3:]
        v_c = np.asarray(current_body, dtype=float)
        nu_c = np.concatenate([v_c, np.zeros(3)])
        nu_r = nu - nu_c
        nu_c_dot = np.concatenate([np.cross(v_c, w), np.zeros(3)])
        m_a = self.added_mass(immersion)
        t_l, t_r = thrusts
        tau = np.array([t_l + t_r, 0.0, 0.0, screw_torque, 0.0, self.d * (t_r - t_l)])
        if ideal_ballast is not None:
            tau += input_wrench((float(up[0]), float(up[1]), float(up[2])), self.d, [0.0, 0.0, *ideal_ballast])
        for position, rate in zip(self.drive_positions, fill_rates, strict=True):
            if rate > 0.0:  # intake: the water taken in is brought to the drive's speed
                force = -self.rho * rate * (nu_r[:3] + np.cross(w, position))
                tau += np.concatenate([force, np.cross(position, force)])
        if contact is not None:
            tau += np.array(contact)
        x_s = 0.0
        if sliding is not None:
            x_s, v_s, a_s = sliding
            tau += np.array(reaction(self.model.params.m_s, x_s, v_s, a_s, float(w[1]), float(w[2])))
        rhs = (
            tau
            - self.rigid_body_coriolis(fills, nu, x_s) @ nu
            - self.added_mass_coriolis(nu_r, m_a) @ nu_r
            - self.damping(nu_r, immersion) @ nu_r
            - self.restoring(up, fills, immersion, x_s)
            + m_a @ nu_c_dot
        )
        return np.linalg.solve(self.rigid_body_mass(fills, x_s) + m_a, rhs)

    def energy(self, height: float, up: Array, nu: Array, fills: Array, x_s: float = 0.0, v_s: float = 0.0) -> float:
        """Kinetic plus the potential of the weight and the buoyancy [J], for constant fills: height
        z [m] of the origin in odom, e = world up in body axes (the third row of R), the sliding
        mass at x_s [m] moving at v_s [m/s]. Kinetic: 1/2 nu^T M nu of the vehicle as a rigid body
        with the mass where it is, plus the mass's motion in it, m_s v_s u + 1/2 m_s v_s^2 (its
        rail through the origin: w x rho has no x part)."""
        m, r_g, _ = self.mass_properties(fills, x_s)
        e = np.asarray(up, dtype=float)
        m_s = self.model.params.m_s
        kinetic = 0.5 * float(nu @ self.mass_matrix(fills, x_s) @ nu) + m_s * v_s * float(nu[0]) + 0.5 * m_s * v_s**2
        return kinetic + m * self.g * (height + float(e @ r_g)) - self.buoyancy * (height + float(e @ self.r_b))


class ReferenceVehicle:
    """The slow reference of the compiled kernel (maarco_sim.model.batch_kernel, which the simulator
    and the batch run): the real vehicle's derivative and RK4 step built on the matrix form above,
    the hull's slices (hydrostatics), the screws (screw_drives) and the sea floor (sea_floor). The
    state is the kernel's, x = [p (3), q (4), nu (6), V_L, V_R, n_L, n_R, x_s, v_s, the ground's shear
    (ground_contact)]; tests hold the kernel to
    this to rounding. Faults as the kernel takes them: a stuck drum, a leak [m^3/s] into a drum and a
    stopped screw, [left, right]."""

    def __init__(self, plant: WaterBallastModel) -> None:
        self.plant = plant

    def derivative(
        self,
        x: list[float],
        u: list[float],
        current: tuple[float, float, float],
        stuck: tuple[bool, bool] = (False, False),
        leak: tuple[float, float] = (0.0, 0.0),
        mass_command: float = 0.0,
    ) -> list[float]:
        """d/dt of the state x (batch_kernel.STATE_ROWS) under the produced input u = [T_L, T_R, b_L, b_R] [N] (gains
        applied; b the commanded net buoyancy with water, else the ideal ballast force) and the
        world current [m/s]; the screws' rates x[15:17] are held (their rows 0), the sliding mass
        x[17:19] follows its servo toward `mass_command` [m]."""
        plant = self.plant
        rotation = np.array(rotation_from_quaternion(x[3:7]))
        up = rotation[2]  # e = R^T z
        fill_l, fill_r = x[13], x[14]
        immersion = self.immersion(x[2], up)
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
        current_body = rotation.T @ np.asarray(current, dtype=float)
        nu = np.array(x[7:13])
        scale = (1.0, 1.0) if immersion is None else immersion.fractions[1:]
        thrusts, screw_torque = (u[0] * scale[0], u[1] * scale[1]), 0.0
        if plant.screws is not None:  # thrust and reaction torque from the screws' rotation and slip
            n = (x[15], x[16])
            axial = self.axial_speeds(x, current)
            q_l, q_r = plant.screws.torques(n, axial)
            thrusts = (plant.screws.thrust(n[0], axial[0]) * scale[0], plant.screws.thrust(n[1], axial[1]) * scale[1])
            screw_torque = q_l * scale[0] + q_r * scale[1]
        contact = plant.floor.wrench(x[2], (up[0], up[1], up[2]), x[7:13]) if plant.floor is not None else None
        shear_rates = [0.0] * (len(x) - SHEAR_ROW)
        if plant.ground is not None:  # the ground's push and traction; the shear states' rates
            report = plant.ground.evaluate(x)
            wrench = report.wrench if contact is None else np.asarray(contact) + report.wrench
            contact = (wrench[0], wrench[1], wrench[2], wrench[3], wrench[4], wrench[5])
            shear_rates = report.rates.tolist()
        sliding, mass_rates = None, [0.0, 0.0]
        if plant.sliding_mass is not None:
            p = plant.model.params
            a_s = servo_acceleration(plant.sliding_mass, p.x_s_max, x[17], x[18], mass_command)
            sliding, mass_rates = (x[17], x[18], a_s), [x[18], a_s]
        nu_dot = plant.acceleration(
            up,
            nu,
            np.array([fill_l, fill_r]),
            np.array(rates),
            np.array(thrusts),
            current_body,
            None if plant.water else np.array(u[2:]),
            immersion,
            contact,
            screw_torque,
            sliding,
        )
        q_w, q_v, omega = x[3], np.array(x[4:7]), nu[3:]
        q_dot = 0.5 * np.concatenate([[-q_v @ omega], q_w * omega + np.cross(q_v, omega)])  # 1/2 q (x) [0, w]
        return [
            *(rotation @ nu[:3]).tolist(),
            *q_dot.tolist(),
            *nu_dot.tolist(),
            *rates,
            0.0,
            0.0,
            *mass_rates,
            *shear_rates,
        ]

    def immersion(self, z: float, up: Array) -> Immersion | None:
        """The hull's immersion at height z [m] with world up `up` in body axes (None without the
        surface: deep)."""
        plant = self.plant
        if plant.hull is None or plant.surface is None:
            return None
        return plant.hull.immersion(z, (up[0], up[1], up[2]), plant.surface.surface_z)

    def axial_speeds(self, x: list[float], current: tuple[float, float, float]) -> tuple[float, float]:
        """Each drive centre's surge through the water [m/s], [left, right], at the state x."""
        rotation = np.array(rotation_from_quaternion(x[3:7]))
        surge = x[7] - float(rotation[:, 0] @ np.asarray(current, dtype=float))  # less the current's body x
        d = self.plant.d
        return (surge - x[12] * d, surge + x[12] * d)

    def step(
        self,
        x: list[float],
        u: list[float],
        h: float,
        current: tuple[float, float, float],
        stuck: tuple[bool, bool] = (False, False),
        leak: tuple[float, float] = (0.0, 0.0),
        stopped: tuple[bool, bool] = (False, False),
        mass_command: float = 0.0,
        rate_commands: tuple[float | None, float | None] = (None, None),
    ) -> list[float]:
        """One RK4 step of h [s] of the state under the commands u [N] (integrator.rk4_step,
        the gains applied), the current and the sliding mass's set-point [m] held, the fills kept
        within the drums, then the screws' motors stepped toward the set-points of the commanded
        thrusts, or a drive's rate command [rev/s] where given, exactly (ScrewDrives.next_rates)."""
        plant = self.plant
        produced = plant.model.produced(u)
        y = rk4_step(lambda s: self.derivative(s, produced, current, stuck, leak, mass_command), x, h, u)
        y[13:15] = [min(max(v, 0.0), plant.v_cyl) for v in y[13:15]]
        if plant.screws is not None:
            rates = (x[15], x[16])
            loads = self.motor_loads(x, current) if math.isfinite(plant.screws.torque_max) else (0.0, 0.0)
            y[15:17] = plant.screws.next_rates(
                h, rates, (u[0], u[1]), self.axial_speeds(x, current), stopped, rate_commands, loads
            )
        return y

    def motor_loads(self, x: list[float], current: tuple[float, float, float]) -> tuple[float, float]:
        """screw_drives.motor_loads at the state x [N m]: the water's torques on the drums (scaled
        by their immersion, as in derivative) and the ground's."""
        plant = self.plant
        assert plant.screws is not None
        water = plant.screws.torques((x[15], x[16]), self.axial_speeds(x, current))
        immersion = self.immersion(x[2], np.array(rotation_from_quaternion(x[3:7]))[2])
        if immersion is not None:
            scale = immersion.fractions[1:]
            water = (water[0] * scale[0], water[1] * scale[1])
        ground = (0.0, 0.0)
        if plant.ground is not None:
            drives = plant.ground.evaluate(x).drives
            ground = (drives[0].torque, drives[1].torque)
        return motor_loads(water, ground)
