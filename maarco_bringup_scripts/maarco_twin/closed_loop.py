"""Plant and controller in one process, no ROS: the libraries called directly (headless mode, and
a notebook's closed loop).

    sim, controller = scenario_configs(get_scenario("sink-yaw-surge"), preset="paper")
    log = run_closed_loop(get_scenario("sink-yaw-surge"), sim, controller)

The plant is the simulator node's own `Simulator` (held commands, limits, timeouts), stepped in
lockstep with the controller exactly as the two nodes do over DDS; the controller sees the
reference as a Path would carry it (the scenario sampled at 20 Hz).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from maarco_control.controller_config import ControllerConfig
from maarco_control.reference import Reference
from maarco_control.tracker import ControlStep, GroundInput, Tracker
from maarco_ros.ros_time import seconds_to_ns
from maarco_sim.model import VehicleState
from maarco_sim.model.kinematics import Array, quaternion_from_euler
from maarco_sim.sim_config import SimConfig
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


def scenario_configs(
    scenario: Scenario,
    preset: str | None = None,
    sim: Mapping[str, Any] | None = None,
    controller: Mapping[str, Any] | None = None,
) -> tuple[SimConfig, ControllerConfig]:
    """The two nodes' configs for a run of the scenario, as `maarco run` makes them: the preset
    (the scenario's unless given), the scenario's initial state, water, faults and node parameters,
    then the flat values `sim` and `controller` (ParameterError naming a bad one)."""
    chosen = preset or scenario.preset or "default"
    sim_config = SimConfig.from_values({"preset": chosen, **scenario.sim_parameters(), **(sim or {})})
    values = {"preset": chosen, **scenario.controller_parameters(), **(controller or {})}
    return sim_config, ControllerConfig.from_values(values)


def run_closed_loop(
    scenario: Scenario,
    sim: SimConfig,
    controller: ControllerConfig,
    *,
    tracker: Tracker | None = None,
    on_step: Callable[[Simulator, ControlStep], None] | None = None,
    reference: Reference | None = None,
) -> ClosedLoopLog:
    """Run the scenario to its end with `Simulator.from_config(sim)` and `Tracker.from_config(controller)`
    (or `tracker`, made by the caller), one control cycle per lockstep period (sim.control_period), as the
    nodes run it. The initial state, the water and the faults are the config's (`scenario_configs` gives
    the scenario's); the reference defaults to the scenario sampled at PATH_RATE from sim.start_time.
    `on_step` sees every control cycle (e.g. to write a bag) before its command is applied."""
    tracker = tracker or Tracker.from_config(controller)
    plant = Simulator.from_config(sim)
    tracker.set_reference(reference or scenario_reference(scenario, sim.start_time))
    period_ns = seconds_to_ns(sim.control_period)
    cycles = round(scenario.duration / sim.control_period)
    log = ClosedLoopLog()
    last_fills = plant.fills
    for k in range(cycles + 1):
        state = plant.state
        t = plant.time_ns * 1e-9
        if controller.water_ballast_mass:
            tracker.set_water_fill(0.5 * (last_fills[0] + last_fills[1]))
            last_fills = plant.fills
        ground = GroundInput(plant.medium(), (plant.screw_rates[0], plant.screw_rates[1])) if controller.land else None
        step = tracker.update(t, state.eta(), state.velocity, ground)
        log.times.append(t)
        log.states.append(state)
        log.steps.append(step)
        if on_step is not None:
            on_step(plant, step)
        if k == cycles:
            break
        rates = step.rate_command  # on the ground: the land law's (drive_rate_cmd)
        if rates is not None:
            plant.command_rates(list(rates))
        else:
            plant.command(step.u.tolist())
        if tracker.sliding_mass is not None:  # as controller_node sends it with the drive command
            plant.command_sliding_mass(step.mass_command)
        plant.advance(period_ns)
    return log
