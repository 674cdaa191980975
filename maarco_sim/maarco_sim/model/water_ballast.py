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

import numpy as np

from maarco_sim.model.dynamics import VehicleModel, input_wrench
from maarco_sim.model.integrator import NonFiniteStateError
from maarco_sim.model.kinematics import Array, skew


@dataclasses.dataclass(frozen=True)
class PumpSettings:
    """The ballast pumps (sim_node's fill_time_constant and pump_flow_max)."""

    fill_time_constant: float = 0.5  # tau_fill [s]
    pump_flow_max: float = 5e-5  # Q_max [m^3/s] (3 L/min)


class WaterBallastModel:
    """The equation of motion of one parameter set with variable fills and a current. With
    `water=False` the fills stay at half and the ballast is the paper's ideal force (a current
    without water ballast)."""

    def __init__(self, model: VehicleModel, pumps: PumpSettings, water: bool = True) -> None:
        self.model = model
        self.pumps = pumps
        self.water = water
        p, c = model.params, model.coeff
        self.v_cyl = math.pi * p.r_hd**2 * p.l_hd  # [m^3]
        self.rho, self.g, self.d = p.rho, p.g, p.d_hd
        self.m_T = c.m_T
        self.buoyancy = c.weight  # B = m_T g [N]
        self.r_b = np.array([0.0, 0.0, p.z_b])
        self.drive_positions = (np.array([0.0, p.d_hd, 0.0]), np.array([0.0, -p.d_hd, 0.0]))
        self.console_inertia = np.array([p.m_cc * 2.0 * p.b_cc**2 / 5.0, p.m_cc * (p.a_cc**2 + p.b_cc**2) / 5.0,
                                         p.m_cc * (p.a_cc**2 + p.b_cc**2) / 5.0])  # fmt: skip
        self.m_a = -np.diag([c.X_udot, c.Y_vdot, c.Z_wdot, c.K_pdot, c.M_qdot, c.N_rdot])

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
        inertia = self.console_inertia.copy()
        for drive_mass in p.m_hd + dm:
            inertia += [drive_mass * (p.r_hd**2 / 2.0 + p.d_hd**2),
                        drive_mass * (3.0 * p.r_hd**2 + p.l_hd**2) / 12.0,
                        drive_mass * ((3.0 * p.r_hd**2 + p.l_hd**2) / 12.0 + p.d_hd**2)]  # fmt: skip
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

    def target_fills(self, ballast: Array) -> Array:
        """V_i* [m^3] for commanded net buoyancies b_i [N] (positive lighter)."""
        target = 0.5 * self.v_cyl - np.asarray(ballast, dtype=float) / (self.rho * self.g)
        return np.clip(target, 0.0, self.v_cyl)

    def fill_rates(self, fills: Array, targets: Array) -> Array:
        """V_i_dot [m^3/s]: first order toward the target, limited by the pump."""
        q = self.pumps.pump_flow_max
        rates: Array = np.clip((targets - np.asarray(fills, dtype=float)) / self.pumps.fill_time_constant, -q, q)
        return rates

    def ballast_forces(self, fills: Array) -> Array:
        """The static net buoyancy of each drive, -rho g (V_i - V_cyl / 2) [N] (what DriveState reports)."""
        return -self.g * self.excess_masses(fills)

    def acceleration(self, up: Array, nu: Array, fills: Array, fill_rates: Array, thrusts: Array,
                     current_body: Array, ideal_ballast: Array | None = None) -> Array:  # fmt: skip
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

    def derivative(self, x: Array, u: list[float], current: Array, stuck: tuple[bool, bool] = (False, False),
                   leak: tuple[float, float] = (0.0, 0.0)) -> Array:  # fmt: skip
        """d/dt of the 15-element state under u [N] and the world current [m/s]; a stuck drum's fill
        does not move, a leak [m^3/s] adds to the pump's flow."""
        plant = self.plant
        qw, qx, qy, qz = x[3:7]
        rotation = np.array([
            [1.0 - 2.0 * (qy * qy + qz * qz), 2.0 * (qx * qy - qw * qz), 2.0 * (qx * qz + qw * qy)],
            [2.0 * (qx * qy + qw * qz), 1.0 - 2.0 * (qx * qx + qz * qz), 2.0 * (qy * qz - qw * qx)],
            [2.0 * (qx * qz - qw * qy), 2.0 * (qy * qz + qw * qx), 1.0 - 2.0 * (qx * qx + qy * qy)],
        ])  # fmt: skip
        nu, fills = x[7:13], x[13:15]
        wp, wq, wr = nu[3:]
        if plant.water:
            rates = plant.fill_rates(fills, plant.target_fills(np.asarray(u[2:])))
            rates = np.where(stuck, 0.0, rates) + np.asarray(leak)
            rates = np.where((fills <= 0.0) & (rates < 0.0) | (fills >= plant.v_cyl) & (rates > 0.0), 0.0, rates)
            ideal = None
        else:
            rates, ideal = np.zeros(2), np.asarray(u[2:])
        nu_dot = plant.acceleration(rotation[2], nu, fills, rates, np.asarray(u[:2]), rotation.T @ current, ideal)
        quaternion_dot = 0.5 * np.array([-qx * wp - qy * wq - qz * wr, qw * wp + qy * wr - qz * wq,
                                         qw * wq - qx * wr + qz * wp, qw * wr + qx * wq - qy * wp])  # fmt: skip
        return np.concatenate([rotation @ nu[:3], quaternion_dot, nu_dot, rates])

    def step_list(
        self,
        x: list[float],
        u: list[float],
        h: float,
        current: Array,
        stuck: tuple[bool, bool] = (False, False),
        leak: tuple[float, float] = (0.0, 0.0),
    ) -> list[float]:
        """One RK4 step of h [s]; raises NonFiniteStateError on a non-finite result."""
        f = self.derivative
        y0 = np.array(x)
        k1 = f(y0, u, current, stuck, leak)
        k2 = f(y0 + 0.5 * h * k1, u, current, stuck, leak)
        k3 = f(y0 + 0.5 * h * k2, u, current, stuck, leak)
        k4 = f(y0 + h * k3, u, current, stuck, leak)
        y = y0 + h / 6.0 * (k1 + 2.0 * (k2 + k3) + k4)
        norm = float(np.linalg.norm(y[3:7]))
        if not (np.all(np.isfinite(y)) and norm > 0.0):
            raise NonFiniteStateError(f"integration step of {h} s gave a non-finite state from x={x} under u={u}")
        y[3:7] /= norm
        y[13:15] = np.clip(y[13:15], 0.0, self.plant.v_cyl)
        return y.tolist()  # type: ignore[no-any-return]
