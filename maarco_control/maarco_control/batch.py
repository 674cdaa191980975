"""Many closed loops at once (ROS-free): N vehicles on one scenario, advanced together as arrays.

    configs = [VehicleConfig(plant=VehicleParams(c_dn=1.0 + 0.1 * k)) for k in range(1000)]
    result = run_batch(SCENARIOS["sink-yaw-surge"], configs)
    result.scores["pos_max_m"]              # (N,) one score per vehicle

Each vehicle has its own plant and controller-model parameters, gains, actuator dynamics and
initial pose offset; they share the scenario's reference, which is sampled once per control cycle.
It is the same closed loop as `maarco_control.closed_loop.run_closed_loop` (a single headless
run): the tracker's body-form law, the allocation, the simulator's held and clipped commands, the
actuator dynamics and the RK4 integrator, written over (k, N) arrays (maarco_sim.model.batch).
A current per vehicle (its mean and Ornstein-Uhlenbeck fluctuation, seeded per vehicle) is the
real vehicle's model with its drums at half fill and the ideal drives (sim_node's current_*
alone). test_batch_loop.py holds it to single runs within 1e-9 m. What it does not have: the rest
of the real vehicle's effects (water ballast, surface, screws: docs/realism.md), faults, and
inputs other than the scenario's Path.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np

from maarco_control.allocation import DAMPING, SINGULAR_E3
from maarco_control.closed_loop import scenario_reference
from maarco_control.law import DEFAULT_K, DEFAULT_LAMBDA
from maarco_control.parameters import CONTROLLER_NODE_PARAMETERS
from maarco_control.scenarios import Scenario
from maarco_control.scoring import Envelope
from maarco_sim.model import ActuatorDynamics, VehicleModel, VehicleParams, input_matrix
from maarco_sim.model.batch import BatchModel
from maarco_sim.model.current import CurrentSettings
from maarco_sim.model.kinematics import Array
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
    current: CurrentSettings = dataclasses.field(default_factory=CurrentSettings)  # the water's, in odom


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
    """The tracker's PATH mode over N vehicles: the body-form law, then the allocation."""

    def __init__(self, models: Sequence[VehicleModel], lambdas: Array, ks: Array) -> None:
        self.model = BatchModel(models)
        self.lam, self.k = lambdas, ks  # (6, N)
        coeff = [m.coeff for m in models]
        self.limits = np.array([[c.thrust_max, c.thrust_max, c.ballast_max, c.ballast_max] for c in coeff]).T
        self.d = self.model.d
        self.gains = self.model.gains
        self.any_gains = any(m.gains is not None for m in models)

    def update(self, eta: Array, nu: Array, desired: tuple[Array, Array, Array]) -> tuple[Array, Array]:
        """(u (4, N) within the controller's limits, saturated (4, N)) for eta, nu (6, N)."""
        x, y, z, phi, theta, psi = eta
        uu, vv, ww, pp, qq, rr = nu
        cf, sf, ct, st = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta)
        cp, sp = np.cos(psi), np.sin(psi)
        tt = st / ct
        r00, r01, r02 = cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st
        r10, r11, r12 = sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf
        r20, r21, r22 = -st, ct * sf, ct * cf
        dphi = pp + sf * tt * qq + cf * tt * rr
        dtheta = cf * qq - sf * rr
        dpsi = (sf * qq + cf * rr) / ct
        eta_dot = np.array([r00 * uu + r01 * vv + r02 * ww, r10 * uu + r11 * vv + r12 * ww,
                            r20 * uu + r21 * vv + r22 * ww, dphi, dtheta, dpsi])  # fmt: skip
        d, d_dot, d_ddot = (np.asarray(v, dtype=float)[:, None] for v in desired)
        e = np.array([x - d[0], y - d[1], z - d[2], _wrap(phi - d[3]), theta - d[4], _wrap(psi - d[5])])
        e_dot = eta_dot - d_dot
        lam, k = self.lam, self.k
        s = e_dot + lam * e
        a = d_dot - lam * e
        b = d_ddot - lam * e_dot
        vr = np.array([r00 * a[0] + r10 * a[1] + r20 * a[2], r01 * a[0] + r11 * a[1] + r21 * a[2],
                       r02 * a[0] + r12 * a[1] + r22 * a[2]])  # fmt: skip
        wr = np.array([a[3] - st * a[5], cf * a[4] + ct * sf * a[5], -sf * a[4] + ct * cf * a[5]])
        sec2 = 1.0 / (ct * ct)
        t01 = cf * tt * dphi + sf * sec2 * dtheta
        t02 = -sf * tt * dphi + cf * sec2 * dtheta
        t21 = (cf * dphi + sf * tt * dtheta) / ct
        t22 = (-sf * dphi + cf * tt * dtheta) / ct
        ba3 = b[3] - (t01 * wr[1] + t02 * wr[2])
        ba4 = b[4] - (-sf * dphi * wr[1] - cf * dphi * wr[2])
        ba5 = b[5] - (t21 * wr[1] + t22 * wr[2])
        nu_r_dot = np.array([
            r00 * b[0] + r10 * b[1] + r20 * b[2] - (qq * vr[2] - rr * vr[1]),
            r01 * b[0] + r11 * b[1] + r21 * b[2] - (rr * vr[0] - pp * vr[2]),
            r02 * b[0] + r12 * b[1] + r22 * b[2] - (pp * vr[1] - qq * vr[0]),
            ba3 - st * ba5, cf * ba4 + ct * sf * ba5, -sf * ba4 + ct * cf * ba5,
        ])  # fmt: skip
        up = np.array([r20, r21, r22])
        tau = self.model.inverse_dynamics(up, nu, np.concatenate([vr, wr]), nu_r_dot)
        ks = k * s
        tau[0] -= r00 * ks[0] + r10 * ks[1] + r20 * ks[2]
        tau[1] -= r01 * ks[0] + r11 * ks[1] + r21 * ks[2]
        tau[2] -= r02 * ks[0] + r12 * ks[1] + r22 * ks[2]
        tau[3] -= ks[3]
        tau[4] -= sf * tt * ks[3] + cf * ks[4] + sf / ct * ks[5]
        tau[5] -= cf * tt * ks[3] - sf * ks[4] + cf / ct * ks[5]
        return self._allocate(tau, phi, theta)

    def _allocate(self, tau: Array, phi: Array, theta: Array) -> tuple[Array, Array]:
        """maarco_control.allocation.allocate over the columns."""
        ct = np.cos(theta)
        e1, e3 = -np.sin(theta), ct * np.cos(phi)
        d = self.d
        X, Z, K, N = tau[ACTUATED_ROWS]
        with np.errstate(divide="ignore", invalid="ignore"):
            ballast_sum = Z / e3
            ballast_diff = K / (d * e3)
        thrust_sum = X - e1 * ballast_sum
        thrust_diff = N / d + e1 * ballast_diff
        u = np.array([0.5 * (thrust_sum - thrust_diff), 0.5 * (thrust_sum + thrust_diff),
                      0.5 * (ballast_sum + ballast_diff), 0.5 * (ballast_sum - ballast_diff)])  # fmt: skip
        for j in np.flatnonzero(np.abs(e3) < SINGULAR_E3):  # near the singularity: damped least squares
            up = (float(e1[j]), float(ct[j] * np.sin(phi[j])), float(e3[j]))
            rows = input_matrix(up, float(d[j]))[ACTUATED_ROWS]
            u[:, j] = np.linalg.solve(rows.T @ rows + DAMPING**2 * np.eye(4), rows.T @ tau[ACTUATED_ROWS, j])
        if self.any_gains:
            u = u / self.gains
        clipped = np.clip(u, -self.limits, self.limits)
        return clipped, clipped != u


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
    plant = BatchModel(plants)
    limits = np.array([[m.coeff.thrust_max] * 2 + [m.coeff.ballast_max] * 2 for m in plants]).T
    dynamics = _ActuatorArrays([c.actuator_dynamics for c in configs])
    water = _CurrentArrays([c.current for c in configs])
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
        nu = x[7:13]
        desired = scenario.pose(t - start_time)
        stats.observe(eta, desired, applied)
        times.append(t - start_time)
        if keep_trajectories:
            etas.append(eta)
            applied_log.append(applied.copy())
        command, allocation_saturated = controller.update(eta, nu, reference.sample(t))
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
