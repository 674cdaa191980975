"""`maarco run --headless`: the same model, controller and reference in one process without DDS,
as fast as the CPU allows, writing the same bag as a run through the nodes (the same message
builders, serialized to CDR by rclpy)."""

from __future__ import annotations

import time

from rclpy.serialization import serialize_message

from maarco_bringup_scripts.bag_writer import BagWriter
from maarco_bringup_scripts.closed_loop import run_closed_loop
from maarco_bringup_scripts.orchestrator import (
    LATCHED_TOPICS,
    NAMESPACE,
    RECORDED_TOPICS,
    START_TIME,
    RunTiming,
    TwinConfig,
    node_parameters,
    scenario_path,
)
from maarco_control.controller_node import drive_command, reference_from_path, tracking_status
from maarco_control.tracker import ControlStep, Tracker
from maarco_sim.model import VehicleModel, VehicleParams
from maarco_sim.sim_node import state_messages
from maarco_sim.simulator import Simulator


def run_headless(config: TwinConfig) -> RunTiming:
    """Run the scenario in-process and write the bag; the bag is finalised whatever happens."""
    assert config.scenario is not None and config.bag is not None
    launch = time.monotonic()
    parameters = node_parameters(config)
    plant = VehicleModel(VehicleParams.from_mapping(parameters["/**/sim_node"]["ros__parameters"]))
    controller_model = VehicleModel(VehicleParams.from_mapping(parameters["/**/controller_node"]["ros__parameters"]))
    tracker = Tracker(controller_model)
    writer = BagWriter(config.bag, config.storage)
    try:
        for topic, msgtype in RECORDED_TOPICS.items():
            writer.add_topic(topic, msgtype, topic in LATCHED_TOPICS)
        start_ns = round(START_TIME * 1e9)
        path = scenario_path(config.scenario)
        writer.write(f"{NAMESPACE}/reference", start_ns, serialize_message(path))

        def record_step(sim: Simulator, step: ControlStep) -> None:
            odom, drive, clock = state_messages(sim)
            t = sim.time_ns
            writer.write(f"{NAMESPACE}/odom", t, serialize_message(odom))
            writer.write(f"{NAMESPACE}/drive_state", t, serialize_message(drive))
            writer.write("/clock", t, serialize_message(clock))
            writer.write(f"{NAMESPACE}/drive_cmd", t, serialize_message(drive_command(odom.header.stamp, step)))
            writer.write(
                f"{NAMESPACE}/tracking", t, serialize_message(tracking_status(odom.header.stamp, step, tracker))
            )

        started = time.monotonic()
        # The reference from the Path itself, as the controller node builds it: the same floats.
        reference = reference_from_path(path)
        run_closed_loop(
            config.scenario, plant, tracker, start_time=START_TIME, on_step=record_step, reference=reference
        )
        return RunTiming(startup_s=started - launch, wall_time_s=time.monotonic() - started)
    finally:
        writer.close()
