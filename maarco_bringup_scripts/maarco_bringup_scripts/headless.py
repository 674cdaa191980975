"""`maarco run --headless`: the same model, controller and reference in one process without DDS,
as fast as the CPU allows, writing the same bag as a run through the nodes (the same serialized
messages, `maarco_ros.wire`), from a second process (maarco_bringup_scripts.headless_writer). It
reads the nodes' parameter tables, resolved from the same params file, so every parameter
(vehicle, gains, control period, integrator step, actuator dynamics, command timeout) means what
it means to the nodes."""

from __future__ import annotations

import multiprocessing
import os
import time

from rclpy.serialization import serialize_message

from maarco_bringup_scripts.headless_writer import HeadlessWriter, StepFrame
from maarco_bringup_scripts.orchestrator import (
    START_TIME,
    RunTiming,
    TwinConfig,
    node_parameters,
    prepare_vehicle_kernels,
    scenario_path_bytes,
)
from maarco_control.controller_config import ControllerConfig
from maarco_control.conversions import (
    marker_points,
    reference_from_path_bytes,
    serialized_command,
    serialized_mass_command,
    serialized_status,
)
from maarco_control.health import ControllerHealth
from maarco_control.parameters import CONTROLLER_NODE_PARAMETERS
from maarco_control.tracker import ControlStep, Tracker
from maarco_ros import names
from maarco_ros.diagnostics import diagnostic_array
from maarco_ros.names import absolute
from maarco_ros.ros_time import seconds_to_ns, to_ros_time
from maarco_sim.markers import reference_marker
from maarco_sim.outputs import sample_schedule
from maarco_sim.parameters import SIM_NODE_PARAMETERS
from maarco_sim.sensors import SampleSchedule
from maarco_sim.settings import realism_settings
from maarco_sim.sim_config import SimConfig
from maarco_sim.simulator import Simulator
from maarco_twin.closed_loop import run_closed_loop


def run_headless(config: TwinConfig, writer_process: bool | None = None) -> RunTiming:
    """Run the scenario in-process and write the bag (finalised whatever happens); the timing
    carries the run's series. `writer_process`: write the bag from a second process (by default
    where there is a second CPU and this process may have children: not in a Dask worker)."""
    assert config.scenario is not None and config.bag is not None
    launch = time.monotonic()
    parameters = node_parameters(config)
    sim_config = SimConfig.from_values(parameters[f"/**/{SIM_NODE_PARAMETERS.node}"]["ros__parameters"])
    controller_config = ControllerConfig.from_values(
        parameters[f"/**/{CONTROLLER_NODE_PARAMETERS.node}"]["ros__parameters"]
    )
    if realism_settings(sim_config).active:
        prepare_vehicle_kernels()  # before the writer is forked: it inherits them
    if writer_process is None:
        writer_process = len(os.sched_getaffinity(0)) >= 2 and not multiprocessing.current_process().daemon
    writer = HeadlessWriter(sim_config, config.bag, config.storage, writer_process)
    try:
        tracker = Tracker.from_config(controller_config)
        if config.scenario.inputs is not None:  # open loop, as controller_node plays input_schedule
            tracker.play_schedule(config.scenario.inputs)
        start_ns = seconds_to_ns(START_TIME)
        path_bytes = scenario_path_bytes(config.scenario)
        # The reference from the Path's bytes, as the controller node builds it: the same floats.
        reference, poses = reference_from_path_bytes(path_bytes)
        line = reference_marker(to_ros_time(start_ns), poses.frame_id, marker_points(poses.positions))
        reference_messages = [
            (absolute(names.REFERENCE), start_ns, path_bytes),
            (absolute(names.REFERENCE_MARKER), start_ns, serialize_message(line)),
        ]
        drive_cmd_topic, tracking_topic = absolute(names.DRIVE_CMD), absolute(names.TRACKING)
        drive_rate_cmd_topic = absolute(names.DRIVE_RATE_CMD)
        mass_cmd_topic = absolute(names.SLIDING_MASS_CMD)
        controller_health = ControllerHealth(tracker, controller_config.position_error_warn)
        schedule: list[SampleSchedule] = []  # the sensors' sampling, attached at the first step

        def record_step(sim: Simulator, step: ControlStep) -> None:
            if not schedule:  # before the first step: the reference, and the sensors' sampling attached
                writer.send(StepFrame(None, [], 0.0, reference_messages))
                schedule.append(sample_schedule(sim, sim_config))
                sim.observers.append(schedule[0].observe)
            t = sim.time_ns
            stamp = to_ros_time(t)
            messages = []
            if tracker.sliding_mass is not None:  # as controller_node sends it, before the drive command
                messages.append((mass_cmd_topic, t, serialized_mass_command(stamp, step)))
            command = serialized_command(stamp, step)
            messages.append((drive_cmd_topic if step.rate_command is None else drive_rate_cmd_topic, t, command))
            messages.append((tracking_topic, t, serialized_status(stamp, step, tracker)))
            controller_status = controller_health.update(t, step)
            if controller_status is not None:
                array = diagnostic_array(stamp, [controller_status])
                messages.append((names.DIAGNOSTICS, t, serialize_message(array)))
            writer.send(StepFrame(sim.snapshot(), schedule[0].drain(), time.monotonic(), messages))

        writer.ready()
        started = time.monotonic()
        run_closed_loop(
            config.scenario, sim_config, controller_config, tracker=tracker, on_step=record_step, reference=reference
        )
        series = writer.finish()  # the loop ends when its last step is in the bag
        return RunTiming(startup_s=started - launch, loop_s=time.monotonic() - started, series=series)
    finally:
        writer.close()
