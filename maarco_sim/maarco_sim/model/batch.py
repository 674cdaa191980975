"""Many vehicles at once: the real vehicle's equation of motion and RK4 over the columns of arrays.

    batch = BatchModel([VehicleModel(p) for p in parameter_sets])       # the paper's model
    batch = BatchModel(models, [RealismSettings(water_ballast=True)] * n)  # or the real vehicle's
    x = batch.initial_state(etas, nus)          # (37, N): [p, q, nu, V_L, V_R, n_L, n_R, x_s, v_s, shear] per column
    x = batch.step(x, u, h)                     # u (4, N) [N], one RK4 step of h [s]

Vehicle j is column j, with its own coefficients and realism switches. The equations are those
of the slow reference `water_ballast.ReferenceVehicle` (the drums' water, the current, the surface's
sliced hydrostatics, the screws, the sea floor), which with the switches off, at half fill and in
still water are the paper's `VehicleModel.body_acceleration`; each vehicle's step runs as compiled
scalar code (maarco_sim.model.batch_kernel, Numba), held to the reference to rounding by
test_batch_model.py. The simulator runs one real vehicle on the same kernel (`CompiledVehicle`);
the batch closed loop (maarco_twin.batch) and identification (every window and parameter
perturbation at once) run many.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from typing import NamedTuple

import numba
import numpy as np
from numpy.typing import NDArray

from maarco_sim.model import batch_kernel as kernel
from maarco_sim.model.batch_kernel import Col
from maarco_sim.model.compiled import compile_in_turn
from maarco_sim.model.derivation import body_heights
from maarco_sim.model.dynamics import VehicleModel
from maarco_sim.model.ground_contact import MaterialTerms
from maarco_sim.model.ground_layout import MAX_REGION_VERTICES
from maarco_sim.model.hydrostatics import SlicedHull
from maarco_sim.model.integrator import NonFiniteStateError
from maarco_sim.model.kinematics import Array, quaternion_from_euler
from maarco_sim.model.realism import RealismSettings
from maarco_sim.model.water_ballast import SurfaceSettings, WaterBallastModel


class BatchModel:
    """The dynamics of N vehicles (one column each): a parameter set and what of the real vehicle
    it runs (`realism`, default none: the paper's model). The current is given per step (its
    fluctuation is stepped by the caller)."""

    def __init__(self, models: Sequence[VehicleModel], realism: Sequence[RealismSettings] | None = None) -> None:
        if not models:
            raise ValueError("a batch needs at least one model")
        self.models = list(models)
        self.realism = list(realism) if realism is not None else [RealismSettings()] * len(self.models)
        if len(self.realism) != len(self.models):
            raise ValueError(f"{len(self.realism)} realism settings for {len(self.models)} models")
        plants = [
            WaterBallastModel(m, r.pumps, r.water_ballast, r.surface, r.screws, r.floor, r.sliding_mass, r.ground)
            for m, r in zip(self.models, self.realism, strict=True)
        ]
        self.table = np.array([_row(plant, r) for plant, r in zip(plants, self.realism, strict=True)])
        self.discs = Discs.of([plant.hull for plant in plants])

    def __len__(self) -> int:
        return len(self.models)

    def initial_state(self, etas: Array, nus: Array) -> Array:
        """(STATE_ROWS, N) states from eta (N, 6) [m, rad] and nu (N, 6) [m/s, rad/s]: the drums at their
        initial fill (half without water ballast), the screws and the sliding mass at rest (x_s 0)."""
        etas, nus = np.atleast_2d(etas), np.atleast_2d(nus)
        quaternions = np.array([quaternion_from_euler(*eta[3:]) for eta in etas])
        v_cyl = self.table[:, Col.V_CYL]
        fills = np.array([r.initial_fill if r.water_ballast else (0.5, 0.5) for r in self.realism]).T * v_cyl
        rest = np.zeros((kernel.STATE_ROWS - 15, len(self)))  # the screws, the sliding mass, the ground's shear
        return np.concatenate([etas[:, :3].T, quaternions.T, nus.T, fills, rest])

    def derivative(self, x: Array, u: Array, current: Array | None = None) -> Array:
        """(STATE_ROWS, N) d/dt of the states x (STATE_ROWS, N) under the commands u (4, N) [N] and the world
        current (3, N) [m/s] in odom (none if not given)."""
        _check_states(x)
        derivatives: Array = kernel.derivatives(
            self.table, *self.discs.arrays(), _float(x), _float(u), self._current(current)
        )
        return derivatives

    def step(self, x: Array, u: Array, h: float | Array, current: Array | None = None) -> Array:
        """One classic RK4 step of h [s] (a number, or one per vehicle) under u (4, N) [N] and the
        world current (3, N) [m/s] held, the quaternions normalised and the fills kept in the
        drums; NonFiniteStateError naming the vehicles whose state is not finite."""
        _check_states(x)
        steps = np.full(len(self), h) if np.ndim(h) == 0 else np.array(h, dtype=float)
        y, bad = kernel.rk4_steps(
            self.table,
            *self.discs.arrays(),
            _float(x),
            _float(u),
            steps,
            self._current(current),
            numba.get_num_threads(),
        )
        if bad.any():
            raise NonFiniteStateError(
                f"integration step of {h} s gave a non-finite state for vehicles {np.flatnonzero(bad).tolist()}"
            )
        states: Array = y
        return states

    def _current(self, current: Array | None) -> Array:
        return np.zeros((3, len(self))) if current is None else _float(current)

    @staticmethod
    def etas(x: Array) -> Array:
        """(6, N) [x, y, z, roll, pitch, yaw] of the states x (13 or STATE_ROWS, N) (ZYX Euler, as
        kinematics.euler_from_quaternion)."""
        return np.concatenate([x[:3], euler_angles(x[3:7])])


def euler_angles(q: Array) -> Array:
    """(3, N) ZYX Euler angles [phi, theta, psi] of unit quaternions q (4, N) = [w, x, y, z]."""
    w, x, y, z = q
    return np.array(
        [
            np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y)),
            np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0)),
            np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)),
        ]
    )


def _float(a: Array) -> Array:
    return np.ascontiguousarray(a, dtype=float)


def _row(plant: WaterBallastModel, realism: RealismSettings) -> Array:
    """One vehicle's row of the kernel's table (batch_kernel.Col), every figure from the scalar
    model's own derivation (WaterBallastModel, its SlicedHull and ScrewDrives)."""
    model = plant.model
    p, c = model.params, model.coeff
    row = np.zeros(Col.COUNT)
    row[Col.M_T], row[Col.BUOYANCY], row[Col.RHO], row[Col.G], row[Col.D] = c.m_T, c.weight, p.rho, p.g, p.d_hd
    # the paper's hull is neutral as given; the real vehicle's weight is its mass's
    row[Col.WEIGHT] = c.m_T * p.g if realism.active else c.weight
    row[Col.Z_B], row[Col.V_CYL], row[Col.DRIVES_MASS] = p.z_b, plant.v_cyl, 2.0 * p.m_hd
    row[Col.CONSOLE_IXX : Col.CONSOLE_IZZ + 1] = plant.console_inertia
    row[Col.DRIVE_IX_PER_KG : Col.DRIVE_IZ_PER_KG + 1] = plant.drive_inertia_per_kg
    row[Col.ADDED : Col.ADDED + 6] = [-c.X_udot, -c.Y_vdot, -c.Z_wdot, -c.K_pdot, -c.M_qdot, -c.N_rdot]
    row[Col.QUADRATIC : Col.QUADRATIC + 6] = [c.X_uu, c.Y_vv, c.Z_ww, c.K_pp, c.M_qq, c.N_rr]
    row[Col.LINEAR : Col.LINEAR + 6] = p.linear_damping
    row[Col.CONSOLE_ADDED : Col.CONSOLE_ADDED + 6] = plant.console_hydro.added_mass
    row[Col.DRIVE_ADDED : Col.DRIVE_ADDED + 6] = plant.drive_hydro.added_mass
    row[Col.CONSOLE_QUADRATIC : Col.CONSOLE_QUADRATIC + 6] = plant.console_hydro.quadratic_drag
    row[Col.DRIVE_QUADRATIC : Col.DRIVE_QUADRATIC + 6] = plant.drive_hydro.quadratic_drag
    row[Col.GAINS : Col.GAINS + 4] = model.gains or (1.0, 1.0, 1.0, 1.0)
    row[Col.WATER] = realism.water_ballast
    row[Col.FILL_TIME_CONSTANT], row[Col.PUMP_FLOW_MAX] = realism.pumps.fill_time_constant, realism.pumps.pump_flow_max
    hull = plant.hull
    if hull is not None and realism.surface is not None:
        row[Col.SURFACE], row[Col.SURFACE_Z], row[Col.REACH] = 1.0, realism.surface.surface_z, hull.reach
        row[Col.CONSOLE_VOLUME : Col.DRIVE_RIGHT_VOLUME + 1] = hull.body_volumes
        row[Col.HULL_VOLUME] = hull.total_volume
    if plant.screws is not None:
        screws = plant.screws
        row[Col.SCREWS], row[Col.K_T], row[Col.K_Q] = 1.0, screws.k_t, screws.k_q
        row[Col.LEAD], row[Col.N_MAX] = screws.settings.lead, screws.settings.n_max
        row[Col.MOTOR_TIME_CONSTANT] = screws.settings.motor_time_constant
        row[Col.TORQUE_MAX], row[Col.SPIN_INERTIA] = screws.torque_max, screws.spin_inertia
    row[Col.A_CC], row[Col.B_CC], row[Col.R_HD], row[Col.L_HD] = p.a_cc, p.b_cc, p.r_hd, p.l_hd
    row[Col.M_S], row[Col.X_S_MAX] = p.m_s, p.x_s_max
    if realism.sliding_mass is not None:
        servo = realism.sliding_mass
        row[Col.SLIDING_MASS], row[Col.SERVO_TIME_CONSTANT] = 1.0, servo.time_constant
        row[Col.SERVO_RATE_MAX], row[Col.SERVO_VELOCITY_TIME_CONSTANT] = servo.rate_max, servo.velocity_time_constant
    row[Col.CONSOLE_Z], row[Col.DRIVE_Z] = body_heights(p)
    row[Col.BLADE_RADIUS], row[Col.BLADE_HEIGHT] = p.r_hd + p.blade_height, p.blade_height
    if plant.ground is not None:
        ground = plant.ground
        settings, contact = ground.settings, ground.settings.contact
        row[Col.GROUND], row[Col.GROUND_Z0] = 1.0, settings.plane.z0
        row[Col.GROUND_NORMAL : Col.GROUND_NORMAL + 3] = settings.plane.normal()
        _material_columns(row, 0, ground.top)
        _material_columns(row, Col.UNDERSIDE_MATERIAL - Col.SOIL_N, ground.underside)
        row[Col.NORMAL_DAMPING], row[Col.ICE_STIFFNESS] = contact.normal_damping, contact.ice_stiffness
        row[Col.FRICTION_DISPLACEMENT], row[Col.SLIP_SPEED] = contact.friction_displacement, contact.slip_speed
        row[Col.LIFT_TIME_CONSTANT] = contact.lift_time_constant
        row[Col.TOW_FORCE] = settings.tow_force
        row[Col.SHEAR_DAMPING] = ground.damping
        row[Col.REGION_COUNT] = len(settings.regions)
        for k, (region, terms) in enumerate(zip(settings.regions, ground.regions, strict=True)):
            first = Col.REGION_POLYGONS + 2 * MAX_REGION_VERTICES * k
            row[Col.REGION_SIZES + k] = len(region.polygon)
            row[first : first + 2 * len(region.polygon)] = [c for vertex in region.polygon for c in vertex]
            _material_columns(row, Col.REGION_MATERIALS + kernel.MATERIAL_WIDTH * k - Col.SOIL_N, terms)
        heightmap = settings.heightmap
        if heightmap is not None:
            (nx, ny), samples = heightmap.shape, [h for row in heightmap.heights for h in row]
            row[Col.HEIGHTMAP], row[Col.HEIGHTMAP_SPACING] = 1.0, heightmap.spacing
            row[Col.HEIGHTMAP_ORIGIN : Col.HEIGHTMAP_ORIGIN + 2] = heightmap.origin
            row[Col.HEIGHTMAP_SHAPE], row[Col.HEIGHTMAP_SHAPE + 1] = nx, ny
            row[Col.HEIGHTS : Col.HEIGHTS + len(samples)] = samples
        sheet = settings.sheet
        if sheet is not None:
            row[Col.ICE], row[Col.ICE_TOP], row[Col.ICE_UNDERSIDE] = 1.0, sheet.top, sheet.underside
            row[Col.LEAD_COUNT], row[Col.ICE_EDGE] = len(sheet.leads), sheet.edge_width
            for k, lead in enumerate(sheet.leads):
                row[Col.LEADS + 3 * k : Col.LEADS + 3 * k + 3] = (*lead.centre, lead.radius)
    if plant.floor is not None:
        floor = plant.floor.settings
        row[Col.FLOOR], row[Col.FLOOR_Z], row[Col.FLOOR_REACH] = 1.0, floor.floor_z, plant.floor.reach
        row[Col.FLOOR_STIFFNESS], row[Col.FLOOR_DAMPING] = floor.stiffness, floor.damping
    return row


class CompiledVehicle:
    """One vehicle on the batch's compiled kernel, called straight from Python without the batch's
    threads: the simulator's real vehicle. Its state is a batch column, x (STATE_ROWS,) =
    [p, q, nu, V_L, V_R, n_L, n_R, x_s, v_s, the ground's shear]; the inputs u (4,) [N] are as
    commanded (the gains applied here) and the current (3,) [m/s] is in odom."""

    def __init__(self, model: VehicleModel, realism: RealismSettings) -> None:
        self._batch = BatchModel([model], [realism])
        self.row = self._batch.table[0]  # the kernel's figures of this vehicle (batch_kernel.Col)
        self.v_cyl = float(self.row[Col.V_CYL])  # a drum's volume [m^3]
        discs = self._batch.discs
        self._hull = (discs.centres[0], discs.radii[0], discs.lengths[0], discs.bodies[0])
        self._scratch = np.empty((kernel.SCRATCH_ROWS, kernel.STATE_ROWS))

    def initial_state(self, eta: Array, nu: Array) -> Array:
        """x (STATE_ROWS,) from eta [m, rad] and nu [m/s, rad/s]: the drums at the initial fill, the
        screws, the sliding mass and the ground's shear at rest."""
        state: Array = self._batch.initial_state(np.asarray(eta)[None], np.asarray(nu)[None])[:, 0]
        return state

    def step(self, x: Array, u: Array, h: float, current: Array) -> Array:
        """One RK4 step of h [s] (batch_kernel.rk4_column): the new state, or NonFiniteStateError
        (x is left as it was)."""
        _check_state(x)
        out = np.empty(kernel.STATE_ROWS)
        c0, c1, c2 = current
        if not kernel.rk4_column(self.row, *self._hull, x, u, h, c0, c1, c2, out, self._scratch):
            raise NonFiniteStateError(f"integration step of {h} s gave a non-finite state")
        return out

    def derivative(self, x: Array, u: Array, current: Array) -> Array:
        """d/dt of the state x under u and the current (what the IMU senses)."""
        _check_state(x)
        out = np.empty(kernel.DERIVATIVE_ROWS)
        produced = u * self.row[Col.GAINS : Col.GAINS + 4]
        c0, c1, c2 = current
        kernel.column_derivative(self.row, *self._hull, x, produced, c0, c1, c2, out, self._scratch[1])
        return out

    def applied(self, x: Array, u: Array, current: Array) -> list[float]:
        """What the drives apply [N] (batch_kernel.drive_applied): u but for the screws' thrusts at
        their rates and the drums' static net buoyancy, where those are on."""
        out = np.empty(4)
        kernel.drive_applied(self.row, x, current, np.asarray(u, dtype=float), out)
        return out.tolist()

    def set_mass_command(self, position: float) -> None:
        """The sliding mass's set-point [m] along body x (the servo clips it to +-x_s_max)."""
        self.row[Col.MASS_COMMAND] = position

    def set_rate_commands(self, rates: tuple[float | None, float | None]) -> None:
        """Each drive's motor set-point [rev/s] (within +-n_max), or None: the set-point of its
        thrust command, as before."""
        for i, rate in enumerate(rates):
            self.row[Col.RATE_MODE + i] = rate is not None
            self.row[Col.RATE_COMMAND + i] = 0.0 if rate is None else rate

    def ground_report(self, x: Array) -> Array:
        """The ground's contact at the state x (batch_kernel.GROUND_REPORT values): per drive
        [in contact (1), load [N], sinkage [m], slip [-], the ground's torque on the drum [N m]],
        then the belly's load [N]; zeros without a ground."""
        out, scratch = np.empty(kernel.DERIVATIVE_ROWS), np.empty(kernel.STATE_ROWS)
        kernel.column_derivative(self.row, *self._hull, x, np.zeros(4), 0.0, 0.0, 0.0, out, scratch)
        report: Array = scratch[kernel.REPORT : kernel.REPORT + kernel.GROUND_REPORT].copy()
        if self.row[Col.GROUND] == 0.0:
            report[:] = 0.0
        return report

    def immersed_fraction(self, x: Array) -> float:
        """The hull's volume under water [-] at the state x (1 without the surface: always deep)."""
        if self.row[Col.SURFACE] == 0.0:
            return 1.0
        qw, qx, qy, qz = x[3:7]
        up = (2.0 * (qx * qz - qw * qy), 2.0 * (qy * qz + qw * qx), 1.0 - 2.0 * (qx * qx + qy * qy))
        immersion = kernel.immersion(self.row, *self._hull, float(x[2]), *up)
        return float(immersion[3])

    def set_faults(self, stuck: tuple[bool, bool], leak: tuple[float, float], stopped: tuple[bool, bool]) -> None:
        """The faults that act in the kernel: a stuck drum, a leak [m^3/s], a stopped screw, [left, right]."""
        self.row[Col.STUCK : Col.STUCK + 2] = stuck
        self.row[Col.LEAK : Col.LEAK + 2] = leak
        self.row[Col.STOPPED : Col.STOPPED + 2] = stopped


def _material_columns(row: Array, offset: int, terms: MaterialTerms) -> None:
    """A material's columns SOIL_N ... BLADE_BITE, `offset` on (0: the top's or the ground's)."""
    m = terms.material
    row[Col.SOIL_N + offset], row[Col.BELLY_MODULUS + offset] = m.n, terms.belly_modulus
    row[Col.ARC_TABLE + offset : Col.ARC_TABLE + offset + len(terms.arc_table)] = terms.arc_table
    row[Col.SPRING_SCALE + offset], row[Col.RUT_SCALE + offset] = terms.spring_scale, terms.rut_scale
    row[Col.COHESION + offset], row[Col.TAN_PHI + offset] = m.cohesion, math.tan(m.friction_angle)
    row[Col.SHEAR_MODULUS + offset], row[Col.SLIDING_FRICTION + offset] = m.shear_modulus, m.sliding_friction
    row[Col.RIGID + offset], row[Col.BLADE_BITE + offset] = m.rigid, m.blade_bite


def _check_states(x: Array) -> None:
    """ValueError unless x holds a vehicle's state in each column (the kernel reads STATE_ROWS rows)."""
    if np.ndim(x) != 2 or np.shape(x)[0] != kernel.STATE_ROWS:
        raise ValueError(f"states are (STATE_ROWS = {kernel.STATE_ROWS}, N), got {np.shape(x)}")


def _check_state(x: Array) -> None:
    """ValueError unless x is a vehicle's state (the kernel reads STATE_ROWS values, unchecked)."""
    if np.shape(x) != (kernel.STATE_ROWS,):
        raise ValueError(f"a vehicle's state has STATE_ROWS = {kernel.STATE_ROWS} rows, got {np.shape(x)}")


def warm_up_vehicle() -> None:
    """One call of each kernel a CompiledVehicle runs (what compiles them into the on-disk cache,
    about 20 s once per machine, or loads them from it, well under a second)."""
    vehicle = CompiledVehicle(VehicleModel(), RealismSettings(water_ballast=True, surface=SurfaceSettings()))
    x, u, still = vehicle.initial_state(np.zeros(6), np.zeros(6)), np.zeros(4), np.zeros(3)
    vehicle.applied(vehicle.step(x, u, 0.005, still), u, still)
    vehicle.derivative(x, u, still)
    vehicle.ground_report(x)
    vehicle.immersed_fraction(x)


@functools.cache
def compile_vehicle_kernels() -> None:
    """warm_up_vehicle in turn with other processes (compiled.compile_in_turn), once per process:
    what the Simulator of a real vehicle calls first, so that no two processes compile the same
    kernel at once."""
    compile_in_turn(warm_up_vehicle)


class Discs(NamedTuple):
    """Each vehicle's hydrostatic discs (SlicedHull), padded to the most with discs of no length."""

    centres: Array  # (N, D, 3) in base_link [m]
    radii: Array  # (N, D) [m]
    lengths: Array  # (N, D) [m]
    bodies: NDArray[np.int64]  # (N, D): 0 the console, 1 the left drive, 2 the right

    def arrays(self) -> tuple[Array, Array, Array, Array]:
        return self.centres, self.radii, self.lengths, self.bodies  # type: ignore[return-value]

    @classmethod
    def of(cls, hulls: Sequence[SlicedHull | None]) -> Discs:
        n, most = len(hulls), max((len(h.radii) for h in hulls if h is not None), default=0)
        discs = cls(
            np.zeros((n, most, 3)), np.ones((n, most)), np.zeros((n, most)), np.zeros((n, most), dtype=np.int64)
        )
        for j, hull in enumerate(hulls):
            if hull is not None:
                k = len(hull.radii)
                discs.centres[j, :k], discs.radii[j, :k] = hull.centres, hull.radii
                discs.lengths[j, :k], discs.bodies[j, :k] = hull.lengths, hull.bodies
        return discs
