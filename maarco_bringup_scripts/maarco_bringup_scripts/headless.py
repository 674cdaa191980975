"""`maarco run --headless`: the same model, controller and reference in one process without DDS,
as fast as the CPU allows, writing the same bag as a run through the nodes (the same serialized
messages, `maarco_ros.wire`). It reads the nodes' parameter tables, resolved from the same params
file, so every parameter (vehicle, gains, control period, integrator step, actuator dynamics,
command timeout) means what it means to the nodes."""

from __future__ import annotations

import time

from rclpy.serialization import serialize_message
from std_msgs.msg import String

from maarco_bringup_scripts.bag_writer import BagWriter
from maarco_bringup_scripts.orchestrator import (
    LATCHED_TOPICS,
    RECORDED_TOPICS,
    START_TIME,
    RunTiming,
    TwinConfig,
    node_parameters,
    scenario_path,
)
from maarco_control.closed_loop import run_closed_loop
from maarco_control.conversions import marker_points, reference_from_path_bytes, serialized_outputs
from maarco_control.health import ControllerHealth
from maarco_control.parameters import CONTROLLER_NODE_PARAMETERS
from maarco_control.tracker import ControlStep, Tracker
from maarco_ros import names
from maarco_ros.diagnostics import diagnostic_array
from maarco_ros.names import absolute
from maarco_ros.ros_time import seconds_to_ns, to_ros_time
from maarco_sim.conversions import serialized_readings, serialized_state, serialized_static_tf
from maarco_sim.frames import SENSORS, FrameNames
from maarco_sim.health import SimulatorHealth
from maarco_sim.markers import MARKER_PERIOD_NS, reference_marker, vehicle_markers
from maarco_sim.model import ActuatorDynamics, VehicleModel, VehicleParams
from maarco_sim.parameters import ACTUATOR_DYNAMICS_KEYS, SIM_NODE_PARAMETERS
from maarco_sim.sensors import SensorConfig, SensorSuite
from maarco_sim.simulator import Simulator
from maarco_sim.urdf import robot_description


def run_headless(config: TwinConfig) -> RunTiming:
    """Run the scenario in-process and write the bag; the bag is finalised whatever happens."""
    assert config.scenario is not None and config.bag is not None
    launch = time.monotonic()
    parameters = node_parameters(config)
    sim_params = SIM_NODE_PARAMETERS.resolve(parameters[f"/**/{SIM_NODE_PARAMETERS.node}"]["ros__parameters"])
    ctrl_params = CONTROLLER_NODE_PARAMETERS.resolve(
        parameters[f"/**/{CONTROLLER_NODE_PARAMETERS.node}"]["ros__parameters"]
    )
    plant = VehicleModel(VehicleParams.from_mapping(sim_params))
    tracker = Tracker(
        VehicleModel(VehicleParams.from_mapping(ctrl_params)), ctrl_params["lambda_gain"], ctrl_params["k_gain"]
    )
    dynamics = ActuatorDynamics(**{key: sim_params[key] for key in ACTUATOR_DYNAMICS_KEYS})
    writer = BagWriter(config.bag, config.storage)
    try:
        for topic, msgtype in RECORDED_TOPICS.items():
            writer.add_topic(topic, msgtype, topic in LATCHED_TOPICS)
        path = scenario_path(config.scenario)
        start_ns = seconds_to_ns(START_TIME)
        path_bytes = serialize_message(path)
        writer.write(absolute(names.REFERENCE), start_ns, path_bytes)
        # The reference from the Path's bytes, as the controller node builds it: the same floats.
        reference, poses = reference_from_path_bytes(path_bytes)
        frames = FrameNames(sim_params["world_frame"], sim_params["body_frame"])
        mounts = {sensor: sim_params[f"{sensor}_mount"] for sensor in SENSORS}
        static_tf = serialized_static_tf(to_ros_time(start_ns), plant.params.d_hd, mounts, frames)
        writer.write(names.TF_STATIC, start_ns, static_tf)
        urdf = String(data=robot_description(plant.params, mounts, frames))
        writer.write(absolute(names.ROBOT_DESCRIPTION), start_ns, serialize_message(urdf))
        markers_topic = absolute(names.MARKERS)
        line = reference_marker(to_ros_time(start_ns), poses.frame_id, marker_points(poses.positions))
        writer.write(absolute(names.REFERENCE_MARKER), start_ns, serialize_message(line))
        next_markers_ns = [start_ns]
        publish_tf = sim_params["publish_tf"]
        sensors = SensorSuite(plant, SensorConfig.from_parameters(sim_params), start_ns)

        odom_topic, drive_state_topic = absolute(names.ODOM), absolute(names.DRIVE_STATE)
        drive_cmd_topic, tracking_topic = absolute(names.DRIVE_CMD), absolute(names.TRACKING)

        controller_health = ControllerHealth(tracker, ctrl_params["position_error_warn"])
        simulator_health: list[SimulatorHealth] = []  # made with the Simulator, at the first step

        def record_step(sim: Simulator, step: ControlStep) -> None:
            if not simulator_health:
                simulator_health.append(SimulatorHealth(sim, "headless", time.monotonic()))
            else:  # as sim_node counts: after each step it advanced
                simulator_health[0].stepped()
            messages = serialized_state(sim, frames, publish_tf)
            t = sim.time_ns
            command, status = serialized_outputs(to_ros_time(t), step, tracker)
            writer.write(odom_topic, t, messages.odom)
            writer.write(drive_state_topic, t, messages.drive_state)
            if messages.tf is not None:
                writer.write(names.TF, t, messages.tf)
            for topic, stamp_ns, data in serialized_readings(sensors.take(), frames):
                writer.write(absolute(topic), stamp_ns, data)
            if t >= next_markers_ns[0]:  # as sim_node: 10 Hz of sim time
                next_markers_ns[0] += MARKER_PERIOD_NS * ((t - next_markers_ns[0]) // MARKER_PERIOD_NS + 1)
                markers = vehicle_markers(to_ros_time(t), sim, sim_params["surface_z"], frames)
                writer.write(markers_topic, t, serialize_message(markers))
            health = simulator_health[0]
            if health.due():
                statuses = health.report(time.monotonic(), paused=False)
                writer.write(names.DIAGNOSTICS, t, serialize_message(diagnostic_array(to_ros_time(t), statuses)))
            writer.write(names.CLOCK, t, messages.clock)
            writer.write(drive_cmd_topic, t, command)
            writer.write(tracking_topic, t, status)
            controller_status = controller_health.update(t, step)
            if controller_status is not None:
                array = diagnostic_array(to_ros_time(t), [controller_status])
                writer.write(names.DIAGNOSTICS, t, serialize_message(array))

        started = time.monotonic()
        run_closed_loop(
            config.scenario,
            plant,
            tracker,
            control_rate=1.0 / sim_params["control_period"],  # the lockstep period
            integrator_dt=sim_params["integrator_dt"],
            start_time=START_TIME,
            on_step=record_step,
            reference=reference,
            actuator_dynamics=dynamics,
            cmd_timeout=sim_params["cmd_timeout"],
            observers=[sensors.observe],
        )
        return RunTiming(startup_s=started - launch, loop_s=time.monotonic() - started)
    finally:
        writer.close()
