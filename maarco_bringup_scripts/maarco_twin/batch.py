"""Many closed loops at once (ROS-free): N vehicles on one scenario, advanced together as arrays.

    sim, controller = scenario_configs(get_scenario("sink-yaw-surge"))
    configs = [VehicleConfig(replace(sim, vehicle=VehicleParams(c_dn=1.0 + 0.1 * k)), controller)
               for k in range(1000)]
    result = run_batch(get_scenario("sink-yaw-surge"), configs)
    result.scores["pos_max_m"]              # (N,) one score per vehicle

Each vehicle is a pair of the nodes' configs: its own plant and controller-model parameters, gains,
actuator dynamics, initial pose and what of the real vehicle it runs (water ballast and its pumps,
the surface, the current with its seeded fluctuation, the screws, the sea floor); they share the scenario's
reference, sampled once per control cycle, and the timing (control period, integrator step,
start time). It is the same closed loop as
`maarco_twin.closed_loop.run_closed_loop` (a single headless run): the tracker's body-form law
and allocation (batch_kernel here), the simulator's held and clipped commands, the actuator
dynamics, and the plant's RK4 (maarco_sim.model.batch), each vehicle's step compiled with Numba
and the columns shared over the cores. test_batch_loop.py holds it to single runs within 1e-9 m.
It has the sliding mass (the plant's, and the controller's pitch channel) and, on a world, the
land law: the switch by the medium each cycle, the law, and its rates held by the plant as a
DriveRateCommand. What it does not have: faults, the controller's water_ballast_mass, and inputs
other than the scenario's Path.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numba
import numpy as np
from numpy.typing import NDArray

from maarco_control.controller_config import ControllerConfig
from maarco_control.land_law import LandMode
from maarco_control.tracker import land_law
from maarco_ros.ros_time import seconds_to_ns
from maarco_sim.model import ActuatorDynamics, VehicleModel
from maarco_sim.model.batch import BatchModel, warm_up_vehicle
from maarco_sim.model.compiled import compile_in_turn
from maarco_sim.model.kinematics import Array
from maarco_sim.model.realism import RealismSettings
from maarco_sim.settings import actuator_dynamics, realism_settings
from maarco_sim.sim_config import SimConfig
from maarco_twin import batch_kernel as kernel
from maarco_twin.batch_kernel import Col, Stat
from maarco_twin.closed_loop import scenario_reference
from maarco_twin.scenarios import Scenario
from maarco_twin.scoring import Envelope


@dataclasses.dataclass(frozen=True)
class VehicleConfig:
    """One vehicle of a batch: the two nodes' configs of a single run of it."""

    sim: SimConfig = dataclasses.field(default_factory=SimConfig)
    controller: ControllerConfig = dataclasses.field(default_factory=ControllerConfig)

    @property
    def realism(self) -> RealismSettings:
        return realism_settings(self.sim)

    @property
    def actuator_dynamics(self) -> ActuatorDynamics:
        return actuator_dynamics(self.sim)


def check_batchable(scenario: Scenario, configs: Sequence[VehicleConfig]) -> None:
    """ValueError for what the batch does not run (see the module's docstring)."""
    if scenario.inputs is not None or scenario.faults:
        raise ValueError(f"{scenario.name}: the batch runs tracked scenarios without faults (not open-loop inputs)")
    if not configs:
        raise ValueError("a batch needs at least one vehicle")
    timing = {(c.sim.control_period, c.sim.integrator_dt, c.sim.start_time) for c in configs}
    if len(timing) > 1:
        raise ValueError("the vehicles of a batch share control_period, integrator_dt and start_time")
    for c in configs:
        if c.controller.water_ballast_mass:
            raise ValueError("the batch's controller has no water_ballast_mass")
        if c.sim.fault_schedule.strip() or c.controller.input_schedule:
            raise ValueError("the batch runs no fault_schedule and no input_schedule")


@dataclasses.dataclass(frozen=True)
class BatchResult:
    """Per-vehicle scores (arrays of N), and the trajectories if they were kept."""

    scores: dict[str, Array]
    times: Array  # the control cycles' times [s from the scenario start]
    etas: Array | None  # (cycles, 6, N) [m, rad] at the cycles, with keep_trajectories
    applied: Array | None  # (cycles, 4, N) [N], what the drives apply at each cycle (Simulator.applied)


BLOCK_CYCLES = 64  # control cycles per call of the kernel (the current's draws are made per block)


def run_batch(
    scenario: Scenario,
    configs: Sequence[VehicleConfig],
    *,
    keep_trajectories: bool = False,
    envelope: Envelope | None = None,
) -> BatchResult:
    """Run every configuration on the scenario to its end, as run_closed_loop runs one; `envelope`
    (default scoring.Envelope()) says when a run counts as diverged. A vehicle whose step is not
    finite (a single run's NonFiniteStateError) stops there, scored `non_finite` and diverged."""
    check_batchable(scenario, configs)
    n = len(configs)
    timing = configs[0].sim
    plants = [VehicleModel(c.sim.vehicle) for c in configs]
    plant = BatchModel(plants, [c.realism for c in configs])
    ctrl = np.array([_controller_row(c.controller) for c in configs])
    land = kernel.land_state(n)
    limits = np.array([[m.coeff.thrust_max] * 2 + [m.coeff.ballast_max] * 2 for m in plants])
    actuators = np.array(
        [
            [d.thrust_time_constant] * 2
            + [d.ballast_time_constant] * 2
            + [d.thrust_rate_limit] * 2
            + [d.ballast_rate_limit] * 2
            for d in (c.actuator_dynamics for c in configs)
        ]
    )
    currents = [c.realism.current for c in configs]
    fluctuating = [j for j, w in enumerate(currents) if any(sigma > 0.0 for sigma in w.sigma)]
    slots = dict(zip(fluctuating, range(len(fluctuating)), strict=True))
    water = np.array([[*w.mean, *w.sigma, w.time_constant, slots.get(j, -1)] for j, w in enumerate(currents)])
    streams = [np.random.default_rng(currents[j].seed) for j in fluctuating]  # each run's own, as Current's
    start_time = timing.start_time
    reference = scenario_reference(scenario, start_time)
    period_ns = seconds_to_ns(timing.control_period)
    substeps = max(1, math.ceil(period_ns * 1e-9 / timing.integrator_dt - 1e-9))
    h = period_ns * 1e-9 / substeps
    start = np.array([c.sim.initial_pose for c in configs], dtype=float)
    x = plant.initial_state(start, np.array([c.sim.initial_velocity for c in configs], dtype=float))
    applied = np.zeros((4, n))
    current = np.ascontiguousarray(water[:, :3].T)
    cycles = round(scenario.duration / timing.control_period)
    times = np.array([(seconds_to_ns(start_time) + k * period_ns) * 1e-9 for k in range(cycles + 1)])
    stats = np.zeros((n, Stat.COUNT))
    stopped = np.zeros(n, dtype=bool)  # a step was not finite: scored as diverged from there
    etas, drives = [], []
    for first in range(0, cycles + 1, BLOCK_CYCLES):
        block = times[first : first + BLOCK_CYCLES]
        last = first + len(block) > cycles  # the scenario's last cycle is observed, not stepped
        steps = (len(block) - last) * substeps
        draws = np.zeros((steps, 3, len(streams)))
        for slot, stream in enumerate(streams):
            draws[:, :, slot] = stream.standard_normal((steps, 3))
        desired = np.array([reference.sample(t) for t in block], dtype=float)
        poses = np.array([scenario.pose(t - start_time) for t in block], dtype=float)
        block_times = np.ascontiguousarray(block)
        kept = len(block) if keep_trajectories else 0
        block_etas, block_drives = np.zeros((kept, 6, n)), np.zeros((kept, 4, n))
        kernel.run_cycles(
            plant.table,
            *plant.discs.arrays(),
            ctrl,
            limits,
            actuators,
            water,
            x,
            applied,
            current,
            draws,
            desired,
            poses,
            block_times,
            land,
            scenario.world is not None,
            float(scenario.initial_pose[3]),
            not last,
            substeps,
            h,
            stats,
            block_etas,
            block_drives,
            stopped,
            numba.get_num_threads(),
        )
        etas.append(block_etas)
        drives.append(block_drives)
    return BatchResult(
        _scores(stats, cycles + 1, stopped, envelope or Envelope()),
        times - start_time,
        np.concatenate(etas) if keep_trajectories else None,
        np.concatenate(drives) if keep_trajectories else None,
    )


def _controller_row(config: ControllerConfig) -> Array:
    """One vehicle's row of the controller kernel's table (batch_kernel.Col)."""
    model = VehicleModel(config.vehicle)
    lambda_gain, k_gain, sliding_mass = config.lambda_gain, config.k_gain, config.sliding_mass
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
    p = model.params
    row[Col.SLIDING_MASS], row[Col.M_S], row[Col.X_S_MAX], row[Col.G] = sliding_mass, p.m_s, p.x_s_max, p.g
    law = land_law(config)  # Tracker.from_config's
    if law is not None:
        modes = {"auto": 0.0, "steer": float(LandMode.STEER), "crab": float(LandMode.CRAB)}
        row[Col.LAND], row[Col.LAND_MODE] = 1.0, modes[config.land_mode]
        row[Col.LAND_HOLD_TIME], row[Col.LAND_LEAVE_DISTANCE] = config.land_hold_time, config.land_leave_distance
        row[Col.LAND_K_ALONG : Col.LAND_TURN_MIN + 1] = dataclasses.astuple(law.gains)
        row[Col.LAND_LEAD], row[Col.LAND_BLADE_RADIUS], row[Col.LAND_HALF_TRACK] = (
            law.lead,
            law.blade_radius,
            law.half_track,
        )
    return row


def _scores(stats: Array, count: int, stopped: NDArray[np.bool_], envelope: Envelope) -> dict[str, Array]:
    """scoring.score's figures of each vehicle from the kernel's accumulators over `count` cycles
    (a vehicle that was stopped: its peaks over the cycles it ran, its RMS over all `count`)."""
    s = stats.T
    tilt = s[Stat.TILT : Stat.TILT + 2]
    flipped = (tilt > envelope.max_tilt_rad).any(axis=0)
    pos_max, heading_max = s[Stat.POS_MAX], s[Stat.HEADING_MAX]
    diverged = (
        flipped | stopped | (pos_max > envelope.max_position_error_m) | (heading_max > envelope.max_heading_error_rad)
    )
    peak = s[Stat.PEAK : Stat.PEAK + 4]
    return {
        "pos_rms_m": np.sqrt(s[Stat.SUM_SQ] / count),
        "pos_max_m": pos_max,
        "heading_max_rad": heading_max,
        "peak_thrust_left_n": peak[0],
        "peak_thrust_right_n": peak[1],
        "peak_ballast_left_n": peak[2],
        "peak_ballast_right_n": peak[3],
        "roll_max_rad": tilt[0],
        "pitch_max_rad": tilt[1],
        "pitch_error_max_rad": s[Stat.PITCH_ERROR_MAX],
        "mass_saturated_steps": s[Stat.MASS_SATURATED].astype(int),
        "saturated_steps": s[Stat.SATURATED : Stat.SATURATED + 4].sum(axis=0).astype(int),
        "clipped_steps": s[Stat.CLIPPED : Stat.CLIPPED + 4].sum(axis=0).astype(int),
        "flipped": flipped,
        "non_finite": stopped.copy(),
        "diverged": diverged,
    }


def compile_kernels() -> None:
    """Compile every kernel (the real vehicle's, maarco_sim.model.batch_kernel, and the batch
    closed loop's here) into Numba's on-disk cache, or load them from it (a second or two), in turn
    with other callers (compiled.compile_in_turn). `make test` (its `kernels` step) and `maarco
    sweep` call it first, so that test and worker processes load them rather than compile them."""
    compile_in_turn(_warm_up)


def _warm_up() -> None:
    """One call of every kernel (what compiles them, or loads them from the cache)."""
    from maarco_twin.scenarios import get_scenario

    warm_up_vehicle()
    plant = BatchModel([VehicleModel()])
    x = plant.initial_state(np.zeros((1, 6)), np.zeros((1, 6)))
    u = np.zeros((4, 1))
    plant.derivative(x, u)
    plant.step(x, u, 0.005)
    surge = get_scenario("surge")
    run_batch(surge, [VehicleConfig(SimConfig(control_period=surge.duration))])  # one cycle
