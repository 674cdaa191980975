"""Plant and controller in one process, no ROS: the libraries called directly (headless mode, and
a notebook's closed loop).

The plant is the simulator node's own `Simulator` (held commands, limits, timeouts), stepped in
lockstep with the controller exactly as the two nodes do over DDS; the controller sees the
reference as a Path would carry it (the scenario sampled at 20 Hz).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from maarco_control.parameters import CONTROLLER_NODE_PARAMETERS
from maarco_control.reference import Reference
from maarco_control.tracker import ControlStep, Tracker
from maarco_sim.faults import DriveFaults
from maarco_sim.model import ActuatorDynamics, VehicleModel, VehicleState
from maarco_sim.model.kinematics import Array, quaternion_from_euler
from maarco_sim.model.realism import RealismSettings
from maarco_sim.parameters import SIM_NODE_PARAMETERS
from maarco_sim.simulator import Simulator
from maarco_twin.scenarios import PATH_RATE, Scenario


@dataclasses.dataclass
class ClosedLoopLog:
    """One sample per control cycle, at the times the controller ran."""

    times: list[float] = dataclasses.field(default_factory=list)  # [s]
    states: list[VehicleState] = dataclasses.field(default_factory=list)
    steps: list[ControlStep] = dataclasses.field(default_factory=list)

    def etas(self) -> Array:
        return np.array([s.eta() for s in self.states])


def scenario_reference(scenario: Scenario, start_time: float, rate: float = PATH_RATE) -> Reference:
    """The scenario as the controller gets it from a Path: sampled at `rate` Hz from start_time."""
    times, poses = scenario.samples(rate)
    quaternions = np.array([quaternion_from_euler(*pose[3:]) for pose in poses])
    return Reference.from_poses(times + start_time, poses[:, :3], quaternions)


def run_closed_loop(
    scenario: Scenario,
    plant: VehicleModel,
    tracker: Tracker,
    control_rate: float = CONTROLLER_NODE_PARAMETERS.default("control_rate"),
    integrator_dt: float = SIM_NODE_PARAMETERS.default("integrator_dt"),
    start_time: float = SIM_NODE_PARAMETERS.default("start_time"),
    on_step: Callable[[Simulator, ControlStep], None] | None = None,
    reference: Reference | None = None,
    actuator_dynamics: ActuatorDynamics | None = None,
    cmd_timeout: float = SIM_NODE_PARAMETERS.default("cmd_timeout"),
    realism: RealismSettings | None = None,
    initial_pose: Array | list[float] | None = None,
    initial_velocity: Array | list[float] | None = None,
    fault_events: list[tuple[float, DriveFaults]] | None = None,
    water_ballast_mass: bool = False,
) -> ClosedLoopLog:
    """Run the scenario to its end; `on_step` sees every control cycle (e.g. to write a bag)
    before its command is applied. The reference defaults to the scenario sampled at PATH_RATE;
    `realism` switches on the real vehicle's effects in the plant (docs/realism.md). The initial
    state and the fault events ([s] after start_time) default to the scenario's."""
    tracker.set_reference(reference or scenario_reference(scenario, start_time))
    period_ns = round(1e9 / control_rate)
    pose = scenario.initial_pose if initial_pose is None else initial_pose
    velocity = scenario.initial_velocity if initial_velocity is None else initial_velocity
    sim = Simulator(plant, list(pose), round(start_time * 1e9), integrator_dt, cmd_timeout, actuator_dynamics, realism,
                    list(velocity))  # fmt: skip
    events = [(e.time, e.faults) for e in scenario.faults] if fault_events is None else fault_events
    sim.schedule_faults(events, sim.time_ns)
    cycles = round(scenario.duration * control_rate)
    log = ClosedLoopLog()
    last_fills = sim.fills
    for k in range(cycles + 1):
        state = sim.state
        t = sim.time_ns * 1e-9
        if water_ballast_mass:
            tracker.set_water_fill(0.5 * (last_fills[0] + last_fills[1]))
            last_fills = sim.fills
        step = tracker.update(t, state.eta(), state.velocity)
        log.times.append(t)
        log.states.append(state)
        log.steps.append(step)
        if on_step is not None:
            on_step(sim, step)
        if k == cycles:
            break
        sim.command(step.u.tolist())
        sim.advance(period_ns)
    return log
