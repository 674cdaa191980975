"""`maarco run --headless`: the same model, controller and reference in one process without DDS,
as fast as the CPU allows, writing the same bag as a run through the nodes (the same serialized
messages, `maarco_ros.wire`). It reads the nodes' parameter tables, resolved from the same params
file, so every parameter (vehicle, gains, control period, integrator step, actuator dynamics,
command timeout) means what it means to the nodes."""

from __future__ import annotations

import time
from pathlib import Path

from rclpy.serialization import serialize_message

from maarco_bringup_scripts.bag_reader import RunCollector
from maarco_bringup_scripts.bag_writer import BagWriter
from maarco_bringup_scripts.orchestrator import (
    LATCHED_TOPICS,
    RECORDED_TOPICS,
    START_TIME,
    RunTiming,
    TwinConfig,
    node_parameters,
    prepare_vehicle_kernels,
    scenario_path,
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
from maarco_sim.outputs import SimulatorOutputs
from maarco_sim.parameters import SIM_NODE_PARAMETERS
from maarco_sim.settings import realism_settings
from maarco_sim.sim_config import SimConfig
from maarco_sim.simulator import Simulator
from maarco_twin.closed_loop import run_closed_loop
from maarco_twin.scoring import RunSeries


class _Recorded:
    """The bag being written, and the serialized messages the summary needs kept beside it: the
    run's series are decoded from them after the loop (`series`), so that the bag is not read back."""

    def __init__(self, writer: BagWriter) -> None:
        self.writer = writer
        self.collector = RunCollector()
        self.kept: list[tuple[str, str, bytes]] = []  # (topic, type, message) in the order written

    def write(self, topic: str, timestamp_ns: int, data: bytes) -> None:
        self.writer.write(topic, timestamp_ns, data)
        msgtype = RECORDED_TOPICS.get(topic)
        if msgtype is not None and self.collector.wants(topic, msgtype):
            self.kept.append((topic, msgtype, data))

    def series(self, source: Path) -> RunSeries:
        for topic, msgtype, data in self.kept:
            self.collector.add(topic, msgtype, data)
        return self.collector.series(dict(self.writer.counts), source)


def run_headless(config: TwinConfig) -> RunTiming:
    """Run the scenario in-process and write the bag (finalised whatever happens); the timing
    carries the run's series."""
    assert config.scenario is not None and config.bag is not None
    launch = time.monotonic()
    parameters = node_parameters(config)
    sim_config = SimConfig.from_values(parameters[f"/**/{SIM_NODE_PARAMETERS.node}"]["ros__parameters"])
    controller_config = ControllerConfig.from_values(
        parameters[f"/**/{CONTROLLER_NODE_PARAMETERS.node}"]["ros__parameters"]
    )
    if realism_settings(sim_config).active:
        prepare_vehicle_kernels()
    tracker = Tracker.from_config(controller_config)
    if config.scenario.inputs is not None:  # open loop, as controller_node plays input_schedule
        tracker.play_schedule(config.scenario.inputs)
    writer = BagWriter(config.bag, config.storage)
    recorded = _Recorded(writer)
    try:
        for topic, msgtype in RECORDED_TOPICS.items():
            writer.add_topic(topic, msgtype, topic in LATCHED_TOPICS)
        path = scenario_path(config.scenario)
        start_ns = seconds_to_ns(START_TIME)
        path_bytes = serialize_message(path)
        recorded.write(absolute(names.REFERENCE), start_ns, path_bytes)
        # The reference from the Path's bytes, as the controller node builds it: the same floats.
        reference, poses = reference_from_path_bytes(path_bytes)
        line = reference_marker(to_ros_time(start_ns), poses.frame_id, marker_points(poses.positions))
        recorded.write(absolute(names.REFERENCE_MARKER), start_ns, serialize_message(line))
        drive_cmd_topic, tracking_topic = absolute(names.DRIVE_CMD), absolute(names.TRACKING)
        drive_rate_cmd_topic = absolute(names.DRIVE_RATE_CMD)
        mass_cmd_topic = absolute(names.SLIDING_MASS_CMD)
        controller_health = ControllerHealth(tracker, controller_config.position_error_warn)
        outputs: list[SimulatorOutputs] = []  # made with the Simulator, at the first step

        def record_step(sim: Simulator, step: ControlStep) -> None:
            if not outputs:  # before the first step: the static messages, and the sensors attached
                outputs.append(SimulatorOutputs(sim, sim_config, "headless", time.monotonic()))
                for topic, stamp_ns, data in outputs[0].static():
                    recorded.write(absolute(topic), stamp_ns, data)
            else:  # as sim_node counts: after each step it advanced
                outputs[0].stepped()
            t = sim.time_ns
            for topic, stamp_ns, data in outputs[0].step(time.monotonic(), paused=False):  # as sim_node publishes
                recorded.write(absolute(topic), stamp_ns, data)
            stamp = to_ros_time(t)
            if tracker.sliding_mass is not None:  # as controller_node sends it, before the drive command
                recorded.write(mass_cmd_topic, t, serialized_mass_command(stamp, step))
            command = serialized_command(stamp, step)
            recorded.write(drive_cmd_topic if step.rate_command is None else drive_rate_cmd_topic, t, command)
            recorded.write(tracking_topic, t, serialized_status(stamp, step, tracker))
            controller_status = controller_health.update(t, step)
            if controller_status is not None:
                array = diagnostic_array(stamp, [controller_status])
                recorded.write(names.DIAGNOSTICS, t, serialize_message(array))
            writer.flush_if_due()  # as the recorder does: a killed run keeps all but the last second

        started = time.monotonic()
        run_closed_loop(
            config.scenario, sim_config, controller_config, tracker=tracker, on_step=record_step, reference=reference
        )
        loop_s = time.monotonic() - started
        return RunTiming(startup_s=started - launch, loop_s=loop_s, series=recorded.series(config.bag))
    finally:
        writer.close()
