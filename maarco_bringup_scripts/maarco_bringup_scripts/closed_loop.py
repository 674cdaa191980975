"""Plant and controller in one process, no DDS: the libraries called directly (headless mode).

The plant integrates with the drive commands held between control updates (zero-order hold of u),
the controller sees the reference as a Path would carry it (the scenario sampled at 20 Hz).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from maarco_bringup_scripts.scenarios import Array, Scenario
from maarco_control.reference import Reference
from maarco_control.tracker import ControlStep, Tracker
from maarco_sim.model import Integrator, VehicleModel, VehicleState, clip_command
from maarco_sim.model.kinematics import quaternion_from_euler


@dataclasses.dataclass
class ClosedLoopLog:
    """One sample per control cycle, at the times the controller ran."""

    times: list[float] = dataclasses.field(default_factory=list)  # [s]
    states: list[VehicleState] = dataclasses.field(default_factory=list)
    steps: list[ControlStep] = dataclasses.field(default_factory=list)

    def etas(self) -> Array:
        return np.array([s.eta() for s in self.states])


def scenario_reference(scenario: Scenario, start_time: float, rate: float = 20.0) -> Reference:
    """The scenario as the controller gets it from a Path: sampled at `rate` Hz from start_time."""
    times, poses = scenario.samples(rate)
    quaternions = np.array([quaternion_from_euler(*pose[3:]) for pose in poses])
    return Reference.from_poses(times + start_time, poses[:, :3], quaternions)


def run_closed_loop(
    scenario: Scenario,
    plant: VehicleModel,
    tracker: Tracker,
    control_rate: float = 50.0,
    integrator_dt: float = 0.005,
    start_time: float = 1.0,
    on_step: Callable[[float, VehicleState, ControlStep], None] | None = None,
) -> ClosedLoopLog:
    """Run the scenario to its end; `on_step` sees every control cycle (e.g. to write a bag)."""
    tracker.set_reference(scenario_reference(scenario, start_time))
    integrator = Integrator(plant, integrator_dt)
    state = VehicleState.from_pose(np.zeros(6))
    period = 1.0 / control_rate
    cycles = round(scenario.duration * control_rate)
    coeff = plant.coeff
    log = ClosedLoopLog()
    x = state.as_list()
    for k in range(cycles + 1):
        t = start_time + k * period
        state = VehicleState.from_list(x)
        step = tracker.update(t, state.eta(), state.velocity)
        log.times.append(t)
        log.states.append(state)
        log.steps.append(step)
        if on_step is not None:
            on_step(t, state, step)
        if k == cycles:
            break
        u, _ = clip_command(step.u.tolist(), coeff)
        for _ in range(max(1, round(period / integrator_dt))):
            x = integrator.step_list(x, u, period / max(1, round(period / integrator_dt)))
    return log
