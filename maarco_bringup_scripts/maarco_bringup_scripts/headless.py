"""`maarco run --headless`: the same model, controller and reference in one process without DDS,
as fast as the CPU allows, writing the same bag as a run through the nodes (the same message
serialized messages, maarco_sim.wire). It reads the same parameters as the nodes: vehicle, gains,
control period, integrator step, actuator dynamics and command timeout."""

from __future__ import annotations

import dataclasses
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
from maarco_control.controller_node import reference_from_path, serialized_outputs
from maarco_control.law import DEFAULT_K, DEFAULT_LAMBDA
from maarco_control.tracker import ControlStep, Tracker
from maarco_sim.model import ActuatorDynamics, VehicleModel, VehicleParams
from maarco_sim.ros_params import to_ros_time
from maarco_sim.sim_node import serialized_state
from maarco_sim.simulator import Simulator

ACTUATOR_KEYS = {f.name for f in dataclasses.fields(ActuatorDynamics)}


def run_headless(config: TwinConfig) -> RunTiming:
    """Run the scenario in-process and write the bag; the bag is finalised whatever happens."""
    assert config.scenario is not None and config.bag is not None
    launch = time.monotonic()
    parameters = node_parameters(config)
    sim_params = parameters["/**/sim_node"]["ros__parameters"]
    ctrl_params = parameters["/**/controller_node"]["ros__parameters"]
    plant = VehicleModel(VehicleParams.from_mapping(sim_params))
    tracker = Tracker(
        VehicleModel(VehicleParams.from_mapping(ctrl_params)),
        ctrl_params.get("lambda_gain", DEFAULT_LAMBDA),
        ctrl_params.get("k_gain", DEFAULT_K),
    )
    dynamics = ActuatorDynamics(**{k: v for k, v in sim_params.items() if k in ACTUATOR_KEYS})
    writer = BagWriter(config.bag, config.storage)
    try:
        for topic, msgtype in RECORDED_TOPICS.items():
            writer.add_topic(topic, msgtype, topic in LATCHED_TOPICS)
        start_ns = round(START_TIME * 1e9)
        path = scenario_path(config.scenario)
        writer.write(f"{NAMESPACE}/reference", start_ns, serialize_message(path))

        def record_step(sim: Simulator, step: ControlStep) -> None:
            odom, drive, clock = serialized_state(sim)
            t = sim.time_ns
            command, status = serialized_outputs(to_ros_time(t), step, tracker)
            writer.write(f"{NAMESPACE}/odom", t, odom)
            writer.write(f"{NAMESPACE}/drive_state", t, drive)
            writer.write("/clock", t, clock)
            writer.write(f"{NAMESPACE}/drive_cmd", t, command)
            writer.write(f"{NAMESPACE}/tracking", t, status)

        started = time.monotonic()
        # The reference from the Path itself, as the controller node builds it: the same floats.
        reference = reference_from_path(path)
        run_closed_loop(
            config.scenario,
            plant,
            tracker,
            control_rate=1.0 / sim_params.get("control_period", 0.02),  # the lockstep period
            integrator_dt=sim_params.get("integrator_dt", 0.005),
            start_time=START_TIME,
            on_step=record_step,
            reference=reference,
            actuator_dynamics=dynamics,
            cmd_timeout=sim_params.get("cmd_timeout", 0.5),
        )
        return RunTiming(startup_s=started - launch, wall_time_s=time.monotonic() - started)
    finally:
        writer.close()
