"""Many closed loops at once (ROS-free): N vehicles on one scenario, advanced together as arrays.

    configs = [VehicleConfig(plant=VehicleParams(c_dn=1.0 + 0.1 * k)) for k in range(1000)]
    result = run_batch(SCENARIOS["sink-yaw-surge"], configs)
    result.scores["pos_max_m"]              # (N,) one score per vehicle

Each vehicle has its own plant and controller-model parameters, gains, actuator dynamics, initial
pose offset and what of the real vehicle it runs (`realism`: water ballast and its pumps, the
surface, the current with its seeded fluctuation, the screws); they share the scenario's
reference, sampled once per control cycle. It is the same closed loop as
`maarco_control.closed_loop.run_closed_loop` (a single headless run): the tracker's body-form law
and allocation (batch_kernel here), the simulator's held and clipped commands, the actuator
dynamics, and the plant's RK4 (maarco_sim.model.batch), each vehicle's step compiled with Numba
and the columns shared over the cores. test_batch_loop.py holds it to single runs within 1e-9 m.
What it does not have: faults, the sea floor, the controller's water_ballast_mass, and inputs
other than the scenario's Path.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numba
import numpy as np

from maarco_control import batch_kernel as kernel
from maarco_control.allocation import DAMPING, SINGULAR_E3
from maarco_control.batch_kernel import Col
from maarco_control.closed_loop import scenario_reference
from maarco_control.law import DEFAULT_K, DEFAULT_LAMBDA
from maarco_control.parameters import CONTROLLER_NODE_PARAMETERS
from maarco_control.scenarios import Scenario
from maarco_control.scoring import Envelope
from maarco_sim.model import ActuatorDynamics, VehicleModel, VehicleParams, input_matrix
from maarco_sim.model.batch import BatchModel, euler_angles
from maarco_sim.model.current import CurrentSettings
from maarco_sim.model.kinematics import Array
from maarco_sim.model.realism import RealismSettings
from maarco_sim.parameters import SIM_NODE_PARAMETERS

ACTUATED_ROWS = [0, 2, 3, 5]  # X, Z, K, N


@dataclasses.dataclass(frozen=True)
class VehicleConfig:
    """One vehicle of a batch: what differs from its neighbours."""

    plant: VehicleParams = dataclasses.field(default_factory=VehicleParams)
    controller: VehicleParams | None = None  # the controller's model; None: the plant's
    lambda_gain: tuple[float, ...] = DEFAULT_LAMBDA  # [1/s]
    k_gain: tuple[float, ...] = DEFAULT_K  # [N s/m, N m s/rad]
    actuator_dynamics: ActuatorDynamics = dataclasses.field(default_factory=ActuatorDynamics)
    initial_offset: tuple[float, ...] = (0.0,) * 6  # added to the scenario's initial pose [m, rad]
    realism: RealismSettings = dataclasses.field(default_factory=RealismSettings)  # the real vehicle's effects


@dataclasses.dataclass(frozen=True)
class BatchResult:
    """Per-vehicle scores (arrays of N), and the trajectories if they were kept."""

    scores: dict[str, Array]
    times: Array  # the control cycles' times [s from the scenario start]
    etas: Array | None  # (cycles, 6, N) [m, rad] at the cycles, with keep_trajectories
    applied: Array | None  # (cycles, 4, N) [N], the inputs applied over the step ending at each cycle


def _wrap(angle: Array) -> Array:
    """Angles wrapped to (-pi, pi], as kinematics.wrap_angle (math.remainder) does."""
    wrapped = angle - 2.0 * math.pi * np.round(angle / (2.0 * math.pi))
    return np.where(wrapped == -math.pi, math.pi, wrapped)


class _BatchController:
    """The tracker's PATH mode over N vehicles: the body-form law, then the allocation
    (maarco_control.batch_kernel), with the damped least squares near the singularity here."""

    def __init__(self, models: Sequence[VehicleModel], lambdas: Array, ks: Array) -> None:
        self.table = np.array([_controller_row(m, lam, k) for m, lam, k in zip(models, lambdas.T, ks.T, strict=True)])
        self.d = self.table[:, Col.D]
        self.gains = self.table[:, Col.GAINS : Col.GAINS + 4].T
        self.limits = self.table[:, Col.LIMITS : Col.LIMITS + 4].T
        self.any_gains = any(m.gains is not None for m in models)

    def update(self, x: Array, desired: tuple[Array, Array, Array]) -> tuple[Array, Array]:
        """(u (4, N) within the controller's limits, saturated (4, N)) for the states x (17, N)."""
        wanted, near = kernel.control(self.table, x, np.array(desired, dtype=float), SINGULAR_E3,
                                      numba.get_num_threads())  # fmt: skip
        u = wanted[:4]
        for j in np.flatnonzero(near):  # near the singularity: damped least squares
            phi, theta = euler_angles(x[3:7, j : j + 1])[:2, 0]
            up = (-math.sin(theta), math.cos(theta) * math.sin(phi), math.cos(theta) * math.cos(phi))
            rows = input_matrix(up, float(self.d[j]))[ACTUATED_ROWS]
            u[:, j] = np.linalg.solve(rows.T @ rows + DAMPING**2 * np.eye(4), rows.T @ wanted[4:, j])
        if self.any_gains:
            u = u / self.gains
        clipped = np.clip(u, -self.limits, self.limits)
        return clipped, clipped != u


def _controller_row(model: VehicleModel, lambda_gain: Array, k_gain: Array) -> Array:
    """One vehicle's row of the controller kernel's table (batch_kernel.Col)."""
    c = model.coeff
    row = np.zeros(Col.COUNT)
    row[Col.M] = c.m_T
    row[Col.ADDED : Col.ADDED + 6] = [c.X_udot, c.Y_vdot, c.Z_wdot, c.K_pdot, c.M_qdot, c.N_rdot]
    row[Col.INERTIA : Col.INERTIA + 3] = [c.I_xx, c.I_yy, c.I_zz]
    row[Col.MASS_DIAG : Col.MASS_DIAG + 6] = np.diag(model.mass_matrix())
    row[Col.QUADRATIC : Col.QUADRATIC + 6] = [c.X_uu, c.Y_vv, c.Z_ww, c.K_pp, c.M_qq, c.N_rr]
    row[Col.LINEAR : Col.LINEAR + 6] = model.params.linear_damping
    row[Col.BZ], row[Col.D] = c.weight * model.params.z_b, model.params.d_hd
    row[Col.GAINS : Col.GAINS + 4] = model.gains or (1.0, 1.0, 1.0, 1.0)
    row[Col.LIMITS : Col.LIMITS + 4] = [c.thrust_max, c.thrust_max, c.ballast_max, c.ballast_max]
    row[Col.LAMBDA : Col.LAMBDA + 6] = lambda_gain
    row[Col.K : Col.K + 6] = k_gain
    return row


def run_batch(
    scenario: Scenario,
    configs: Sequence[VehicleConfig],
    control_rate: float = CONTROLLER_NODE_PARAMETERS.default("control_rate"),
    integrator_dt: float = SIM_NODE_PARAMETERS.default("integrator_dt"),
    start_time: float = SIM_NODE_PARAMETERS.default("start_time"),
    keep_trajectories: bool = False,
    envelope: Envelope | None = None,
) -> BatchResult:
    """Run every configuration on the scenario to its end, as run_closed_loop runs one; `envelope`
    (default scoring.Envelope()) says when a run counts as diverged."""
    if scenario.inputs is not None or scenario.faults:
        raise ValueError(f"{scenario.name}: the batch runs tracked scenarios without faults (not open-loop inputs)")
    if not configs:
        raise ValueError("a batch needs at least one vehicle")
    n = len(configs)
    plants = [VehicleModel(c.plant) for c in configs]
    controller = _BatchController([VehicleModel(c.controller or c.plant) for c in configs],
                                  np.array([c.lambda_gain for c in configs], dtype=float).T,
                                  np.array([c.k_gain for c in configs], dtype=float).T)  # fmt: skip
    plant = BatchModel(plants, [c.realism for c in configs])
    limits = np.array([[m.coeff.thrust_max] * 2 + [m.coeff.ballast_max] * 2 for m in plants]).T
    dynamics = _ActuatorArrays([c.actuator_dynamics for c in configs])
    water = _CurrentArrays([c.realism.current for c in configs])
    reference = scenario_reference(scenario, start_time)
    period_ns = round(1e9 / control_rate)
    period = period_ns * 1e-9
    substeps = max(1, math.ceil(period / integrator_dt - 1e-9))
    h = period / substeps
    start = np.array([np.asarray(scenario.initial_pose, dtype=float) + c.initial_offset for c in configs])
    x = plant.initial_state(start, np.tile(np.asarray(scenario.initial_velocity, dtype=float), (n, 1)))
    cycles = round(scenario.duration * control_rate)
    start_ns = round(start_time * 1e9)
    applied = np.zeros((4, n))
    stats = _Scores(n, envelope or Envelope())
    etas, applied_log, times = [], [], []
    for k in range(cycles + 1):
        t = (start_ns + k * period_ns) * 1e-9
        eta = plant.etas(x)
        desired = scenario.pose(t - start_time)
        drives = plant.applied(x, applied, water.velocity if water.active else None)
        stats.observe(eta, desired, drives)
        times.append(t - start_time)
        if keep_trajectories:
            etas.append(eta)
            applied_log.append(drives)
        command, allocation_saturated = controller.update(x, reference.sample(t))
        clipped = np.clip(command, -limits, limits)
        stats.saturation(allocation_saturated, clipped != command)  # (the last cycle's too, as a run records it)
        if k == cycles:
            break
        for _ in range(substeps):
            applied = dynamics.update(applied, clipped, h)
            x = plant.step(x, applied, h, water.velocity if water.active else None)
            water.step(h)
    return BatchResult(stats.scores(), np.array(times), np.array(etas) if keep_trajectories else None,
                       np.array(applied_log) if keep_trajectories else None)  # fmt: skip


def compile_kernels() -> None:
    """Compile the batch kernels (maarco_sim.model.batch_kernel, batch_kernel here) into Numba's
    on-disk cache, or load them from it (a second or two): set-up and `maarco sweep` call it once,
    so that worker processes load them rather than each compiling them at once."""
    plant = BatchModel([VehicleModel()])
    x = plant.initial_state(np.zeros((1, 6)), np.zeros((1, 6)))
    u = np.zeros((4, 1))
    plant.derivative(x, u)
    plant.applied(x, u)
    plant.step(x, u, 0.005)
    controller = _BatchController([VehicleModel()], np.ones((6, 1)), np.ones((6, 1)))
    controller.update(x, (np.zeros(6), np.zeros(6), np.zeros(6)))


class _CurrentArrays:
    """maarco_sim.model.current.Current over the columns: each vehicle's mean and fluctuation, its
    own seeded stream (drawn in blocks: the same numbers as one draw of 3 per step)."""

    BLOCK = 256  # steps of normal draws made at once per fluctuating vehicle

    def __init__(self, settings: Sequence[CurrentSettings]) -> None:
        self.mean = np.array([s.mean for s in settings], dtype=float).T  # (3, N) [m/s]
        self.sigma = np.array([s.sigma for s in settings], dtype=float).T
        self.tau = np.array([s.time_constant for s in settings], dtype=float)
        self.velocity = self.mean.copy()
        self.active = any(s.active for s in settings)
        self.fluctuating = np.flatnonzero((self.sigma > 0.0).any(axis=0))
        self.streams = [np.random.default_rng(settings[int(j)].seed) for j in self.fluctuating]
        self.draws = np.zeros((0, 3, len(self.fluctuating)))
        self.next = 0

    def step(self, h: float) -> None:
        """Advance h [s] (the exact discretisation of Current.step)."""
        if not len(self.fluctuating):
            return
        if self.next == len(self.draws):
            self.draws = np.stack([s.standard_normal((self.BLOCK, 3)) for s in self.streams], axis=2)
            self.next = 0
        xi = self.draws[self.next]
        self.next += 1
        f = self.fluctuating
        decay = np.exp(-h / self.tau[f])
        spread = self.sigma[:, f] * np.sqrt(1.0 - decay * decay)
        mean = self.mean[:, f]
        self.velocity[:, f] = mean + (self.velocity[:, f] - mean) * decay + spread * xi


class _ActuatorArrays:
    """maarco_sim.model.Actuators over the columns: the first-order lag and rate limit."""

    def __init__(self, dynamics: Sequence[ActuatorDynamics]) -> None:
        self.tau = np.array([[d.thrust_time_constant] * 2 + [d.ballast_time_constant] * 2 for d in dynamics]).T
        self.rate = np.array([[d.thrust_rate_limit] * 2 + [d.ballast_rate_limit] * 2 for d in dynamics]).T
        self.ideal = not (self.tau.any() or self.rate.any())

    def update(self, current: Array, target: Array, dt: float) -> Array:
        if self.ideal:
            return target
        with np.errstate(divide="ignore"):
            lagged = current + (target - current) * (1.0 - np.exp(-dt / self.tau))
        goal = np.where(self.tau == 0.0, target, lagged)
        limited = current + np.clip(goal - current, -self.rate * dt, self.rate * dt)
        return np.where(self.rate > 0.0, limited, goal)


class _Scores:
    """maarco_control.scoring.score's figures, accumulated per vehicle at each control cycle."""

    def __init__(self, n: int, envelope: Envelope) -> None:
        self.envelope = envelope
        self.count = 0
        self.sum_sq = np.zeros(n)
        self.pos_max = np.zeros(n)
        self.heading_max = np.zeros(n)
        self.peak = np.zeros((4, n))
        self.tilt = np.zeros((2, n))  # max |roll|, |pitch|
        self.controller_saturated = np.zeros((4, n), dtype=int)
        self.simulator_clipped = np.zeros((4, n), dtype=int)

    def observe(self, eta: Array, desired: Array, applied: Array) -> None:
        position = np.sqrt(((eta[:3] - desired[:3, None]) ** 2).sum(axis=0))
        self.count += 1
        self.sum_sq += position**2
        self.pos_max = np.maximum(self.pos_max, position)
        self.heading_max = np.maximum(self.heading_max, np.abs(_wrap(eta[5] - desired[5])))
        self.peak = np.maximum(self.peak, np.abs(applied))
        self.tilt = np.maximum(self.tilt, np.abs(eta[3:5]))

    def saturation(self, controller: Array, simulator: Array) -> None:
        self.controller_saturated += controller
        self.simulator_clipped += simulator

    def scores(self) -> dict[str, Array]:
        e = self.envelope
        flipped = (self.tilt > e.max_tilt_rad).any(axis=0)
        diverged = flipped | (self.pos_max > e.max_position_error_m) | (self.heading_max > e.max_heading_error_rad)
        return {
            "pos_rms_m": np.sqrt(self.sum_sq / self.count),
            "pos_max_m": self.pos_max,
            "heading_max_rad": self.heading_max,
            "peak_thrust_left_n": self.peak[0], "peak_thrust_right_n": self.peak[1],
            "peak_ballast_left_n": self.peak[2], "peak_ballast_right_n": self.peak[3],
            "roll_max_rad": self.tilt[0], "pitch_max_rad": self.tilt[1],
            "saturated_steps": self.controller_saturated.sum(axis=0),
            "clipped_steps": self.simulator_clipped.sum(axis=0),
            "flipped": flipped,
            "diverged": diverged,
        }  # fmt: skip
