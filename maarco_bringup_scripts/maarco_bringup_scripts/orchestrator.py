"""The twin's orchestrator (ROS launch is not available): `maarco run` and `maarco up`.

`run`: the controller, the recorder and the simulator as OS processes started together (namespace
/maarco, a params file, use_sim_time for the controller, the simulator paused) on a ROS domain of
its own with localhost discovery; the recorder publishes the scenario as a latched nav_msgs/Path,
resumes the simulator once the controller and it have matched everything, and ends by itself once
the last step is in the bag (the simulator holds at the scenario's end); then every child is
stopped. `up`: the same nodes as a service for other ROS programs, in the user's ROS environment,
until Ctrl-C.

This process is not a ROS participant and imports no rclpy (about 65 MB less of a run's memory):
it writes the params file and the reference's bytes and plans the children (`plan_run`);
supervisor.py starts them and follows them through files the recorder writes (ready, started,
reached). `maarco run` does that after an exec into a process without numpy (`exec_run`).
"""

from __future__ import annotations

import dataclasses
import os
import shutil
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, Literal, NamedTuple, NoReturn

from maarco_bringup_scripts.live_view import ViewOptions
from maarco_bringup_scripts.processes import Children
from maarco_bringup_scripts.ros_env import reserve_domain_id, reserved_domain_id, ros_environment
from maarco_bringup_scripts.supervisor import (
    REACHED_FILE,
    READY_FILE,
    STARTED_FILE,
    ExecutedRun,
    RunPlan,
    exec_supervisor,
    start,
    supervise,
)
from maarco_control.controller_config import ControllerConfig
from maarco_control.parameters import CONTROLLER_NODE_PARAMETERS
from maarco_ros import names
from maarco_ros.health_status import REPORT_PERIOD_NS
from maarco_ros.names import NAMESPACE, absolute
from maarco_ros.parameter_table import (
    ParameterError,
    ParameterTable,
    dump_params_file,
    node_values,
    read_sections,
    unknown_keys,
)
from maarco_ros.ros_time import seconds_to_ns
from maarco_ros.signals import StopRequest
from maarco_ros.wire import PathPoses, encode_path
from maarco_sim.conversions import SENSOR_TOPICS
from maarco_sim.faults import parse_fault_schedule
from maarco_sim.model.kinematics import quaternion_from_euler
from maarco_sim.model.params import Preset
from maarco_sim.parameters import SIM_NODE_PARAMETERS, TimeMode
from maarco_sim.settings import ground_settings, realism_settings
from maarco_sim.sim_config import SimConfig
from maarco_twin.scenarios import PATH_RATE, Scenario
from maarco_twin.scoring import RunSeries

Storage = Literal["mcap", "sqlite3"]
NODE_TABLES: tuple[ParameterTable, ...] = (SIM_NODE_PARAMETERS, CONTROLLER_NODE_PARAMETERS)
RECORDED_TOPICS = {
    absolute(names.ODOM): "nav_msgs/msg/Odometry",
    absolute(names.REFERENCE): "nav_msgs/msg/Path",
    absolute(names.DRIVE_CMD): "maarco_msgs/msg/DriveCommand",
    absolute(names.DRIVE_RATE_CMD): "maarco_msgs/msg/DriveRateCommand",
    absolute(names.DRIVE_STATE): "maarco_msgs/msg/DriveState",
    absolute(names.TRACKING): "maarco_msgs/msg/TrackingStatus",
    names.TF: "tf2_msgs/msg/TFMessage",
    names.TF_STATIC: "tf2_msgs/msg/TFMessage",
    names.DIAGNOSTICS: "diagnostic_msgs/msg/DiagnosticArray",
    absolute(names.MARKERS): "visualization_msgs/msg/MarkerArray",
    absolute(names.REFERENCE_MARKER): "visualization_msgs/msg/MarkerArray",
    absolute(names.ROBOT_DESCRIPTION): "std_msgs/msg/String",
    absolute(names.GOAL_POSE): "geometry_msgs/msg/PoseStamped",
    absolute(names.CMD_VEL): "geometry_msgs/msg/Twist",
    absolute(names.CMD_WRENCH): "geometry_msgs/msg/WrenchStamped",
    absolute(names.FAULTS): "maarco_msgs/msg/DriveFaults",
    absolute(names.SLIDING_MASS_CMD): "maarco_msgs/msg/SlidingMassCommand",
    absolute(names.SLIDING_MASS_STATE): "maarco_msgs/msg/SlidingMassState",
    absolute(names.WATER_CURRENT): "geometry_msgs/msg/Vector3Stamped",
    absolute(names.WATER_CURRENT_MEAN): "geometry_msgs/msg/Vector3Stamped",
    **{absolute(topic): msgtype for topic, msgtype, _ in SENSOR_TOPICS.values()},
    names.CLOCK: "rosgraph_msgs/msg/Clock",
}
LATCHED_TOPICS = {
    absolute(names.REFERENCE),
    names.TF_STATIC,
    absolute(names.ROBOT_DESCRIPTION),
    absolute(names.REFERENCE_MARKER),
    absolute(names.FAULTS),
    absolute(names.WATER_CURRENT_MEAN),
}
CONTROLLER_TOPICS = (absolute(names.DRIVE_CMD), absolute(names.TRACKING))
STEERING_TOPICS = (absolute(names.GOAL_POSE), absolute(names.CMD_VEL), absolute(names.CMD_WRENCH))  # a viewer's
# A run ends once each of these has its last step in the bag (the sensors, at their own rates, need
# not have a sample at the very end; they are in before the step's /clock and the recorder's drain).
STEP_TOPICS = (absolute(names.ODOM), absolute(names.DRIVE_STATE), *CONTROLLER_TOPICS, names.CLOCK)  # and /tf
START_TIME: float = SIM_NODE_PARAMETERS.default("start_time")  # sim time of the scenario start [s]
# wall [s]: a run whose recorder saw no step topic advance for this long ends with an error naming
# the topics and their last stamps (a lockstep step takes milliseconds, and the simulator steps on
# by itself after lockstep_timeout once the controller has answered; only a dead link stalls it)
STALL_TIMEOUT = 60.0
REFERENCE_FILE = "reference.cdr"  # the scenario's nav_msgs/Path, serialized, that the recorder publishes
REPORT_FILE = "report.pickle"  # `maarco run`'s report context, for the process it execs (exec_run)
HANDOVER_FILE = "run.json"  # ... and what that process runs


@dataclasses.dataclass
class TwinConfig:
    """What `run` and `up` share; `scenario` is None for `up` (the Path comes from outside)."""

    bag: Path | None
    scenario: Scenario | None = None
    storage: Storage = "mcap"
    mode: TimeMode = "lockstep"
    preset: Preset = "default"
    params_file: Path | None = None
    verbose: bool = False  # the children's INFO lines on the console too, not only WARN and ERROR
    sliding_mass: bool = False  # both nodes' sliding_mass on (the pitch actuator), whatever else sets it
    view: ViewOptions | None = None  # the recorder serves the topics live to Foxglove (live_view)
    world: Path | None = None  # sim_node's world file (docs/terrain.md), over the scenario's


@dataclasses.dataclass
class RunTiming:
    startup_s: float  # wall time from the launch to the first sim step [s]
    loop_s: float  # wall time of the scenario loop, from the first step until the last is recorded [s]
    series: RunSeries | None = None  # the recorded series where the run collected them (headless)


def params_file_warnings(config: TwinConfig) -> list[str]:
    """What in the user's params file no MAARCO node would read (misspelt keys, unknown sections)."""
    if config.params_file is None:
        return []
    return unknown_keys(read_sections(config.params_file), NODE_TABLES, config.params_file)


def node_parameters(config: TwinConfig) -> dict[str, dict[str, Any]]:
    """The parameters of both nodes: what the scenario sets (its initial state, environment, faults
    and parameters), then what the user's file gives each (only keys the node knows), then what the
    run sets; checked against the nodes' tables.

    Raises ParameterError for an unreadable file or a bad value, before anything starts.
    """
    sections = read_sections(config.params_file) if config.params_file is not None else []
    user_sim, user_ctrl = (
        {k: v for k, v in node_values(sections, table.node).items() if not table.unknown([k])} for table in NODE_TABLES
    )
    recorder = config.bag is not None or config.view is not None
    subscribers = 1 + recorder  # of odom: the controller and the recorder
    scenario = config.scenario
    scenario_sim = scenario.sim_parameters() if scenario is not None else {}
    scenario_ctrl = scenario.controller_parameters() if scenario is not None else {}
    sim = {
        **scenario_sim,
        **user_sim,
        "preset": config.preset,
        "time_mode": config.mode,
        "start_time": START_TIME,
        "wait_for_subscribers": subscribers,
        "wait_for_recorder": recorder,
        "publish_clock": True,
        "paused": recorder,  # the recorder resumes it once everything has matched (plan_run)
    }
    if config.scenario is not None:
        sim["stop_time"] = START_TIME + config.scenario.duration
    ctrl = {
        "preset": config.preset,
        **scenario_ctrl,
        **user_ctrl,
        "use_sim_time": True,
        "wait_for_recorder": recorder,
    }
    if config.sliding_mass:
        sim["sliding_mass"] = ctrl["sliding_mass"] = True
    if config.world is not None:
        sim["world"] = str(config.world.resolve())
    if sim.get("world") and "land" not in user_ctrl:  # the land law on the ground, by the simulator's medium
        ctrl["land"] = True
    if config.scenario is not None:  # a run answers its first step with the scenario's reference
        ctrl["wait_for_reference"] = True
    if ctrl.get("sliding_mass") and config.mode == "lockstep":  # each step waits for both of its commands
        sim["wait_for_mass_command"] = True
    sim, ctrl = (table.typed(values) for table, values in zip(NODE_TABLES, (sim, ctrl), strict=True))
    ControllerConfig.from_values(ctrl)  # checked as the nodes will check them
    try:
        parse_fault_schedule(SimConfig.from_values(sim).fault_schedule)
    except ValueError as error:
        raise ParameterError(str(error)) from None
    # "/**/name" matches the node in any namespace (a bare "name" only matches it at the root).
    return {
        f"/**/{SIM_NODE_PARAMETERS.node}": {"ros__parameters": sim},
        f"/**/{CONTROLLER_NODE_PARAMETERS.node}": {"ros__parameters": ctrl},
    }


def step_topics(sim: SimConfig) -> list[str]:
    """The topics every step publishes under sim_node's config (/tf only while it publishes it):
    what the recorder waits for at the run's last stamp. On a world the controller answers with
    drive_cmd or drive_rate_cmd, by the medium: its tracking stands for both."""
    return [
        *(topic for topic in STEP_TOPICS if not (sim.world and topic == absolute(names.DRIVE_CMD))),
        *([names.TF] if sim.publish_tf else []),
        *([absolute(names.SLIDING_MASS_STATE)] if sim.sliding_mass else []),
    ]


def last_sensor_samples(sim: SimConfig, duration: float) -> list[str]:
    """TOPIC=SECONDS of each sensor's last sample in a run of `duration` [s] under sim_node's config
    (they sample on their own grids, from the start, every period_ns), and of /diagnostics (1 Hz
    from the start): what the recorder waits for besides the last step. Not the DVL's where it has a
    ground to lose its bottom lock over (a world, the sea floor): then it may have none."""
    start_ns, duration_ns = seconds_to_ns(START_TIME), seconds_to_ns(duration)
    may_lose_lock = {"dvl"} if sim.world or sim.sea_floor_depth > 0 else set()
    periodic = [
        (absolute(topic), getattr(sim, f"{sensor}_rate"))
        for sensor, (topic, _, _) in SENSOR_TOPICS.items()
        if sensor not in may_lose_lock
    ]
    periodic.append((names.DIAGNOSTICS, 1e9 / REPORT_PERIOD_NS))
    entries = []
    for topic, rate in periodic:
        if rate > 0:
            period_ns = round(1e9 / rate)
            if period_ns <= duration_ns:
                entries.append(f"{topic}={(start_ns + duration_ns // period_ns * period_ns) * 1e-9!r}")
    return entries


def published_topics(sim: SimConfig) -> list[str]:
    """TOPIC or TOPIC=N for each topic the nodes publish from the start of a run under sim_node's
    config, with how many publishers: what the recorder matches before the
    simulation starts, so that the bag holds every stream from its first message (a writer matched
    late loses what it sent before)."""
    topics = [
        *CONTROLLER_TOPICS,
        absolute(names.ODOM),
        absolute(names.DRIVE_STATE),
        names.CLOCK,
        absolute(names.MARKERS),
        f"{names.DIAGNOSTICS}=2",  # the simulator's and the controller's
    ]
    if sim.publish_tf:
        topics.append(names.TF)
    if sim.sliding_mass:
        topics.append(absolute(names.SLIDING_MASS_STATE))
    topics += [absolute(topic) for sensor, (topic, _, _) in SENSOR_TOPICS.items() if getattr(sim, f"{sensor}_rate") > 0]
    return topics


def logs_dir(bag: Path) -> Path:
    """Where the children's full logs of a run are kept: a folder beside its bag."""
    return bag.parent / f"{bag.name}-logs"


def sim_config(config: TwinConfig) -> SimConfig:
    """sim_node's config for this run (ParameterError if invalid, its world file included)."""
    sim = SimConfig.from_values(node_parameters(config)[f"/**/{SIM_NODE_PARAMETERS.node}"]["ros__parameters"])
    ground_settings(sim)  # a bad world file, or one without the screws, before anything starts
    return sim


def surface_z(sim: SimConfig) -> float | None:
    """The water surface in odom [m] when the run models it, else None."""
    return sim.surface_z if sim.surface else None


def scenario_path_bytes(scenario: Scenario) -> bytes:
    """The scenario as a serialized nav_msgs/Path sampled at PATH_RATE, the first pose (and the
    header) stamped at START_TIME of sim time."""
    times, poses = scenario.samples(PATH_RATE)
    return encode_path(
        PathPoses(
            names.WORLD_FRAME,
            [seconds_to_ns(START_TIME + float(t)) for t in times],
            [(float(pose[0]), float(pose[1]), float(pose[2])) for pose in poses],
            [tuple(quaternion_from_euler(*pose[3:]).tolist()) for pose in poses],
        )
    )


def plan_run(config: TwinConfig, params: NodeParams, env: dict[str, str], work: Path) -> RunPlan:
    """The run's children, to start all at once: the controller, the simulator (paused) and, with
    a bag or a view, the recorder. The recorder publishes a run's reference, and once it has
    matched the nodes' publishers (and the controller the reference) it resumes the simulator.
    Without a recorder the simulator starts unpaused (node_parameters). Compiles or loads the real
    vehicle's kernels first when the run needs them, so that the start-up's deadline does not
    count them."""
    py = sys.executable
    sim = params.sim
    if realism_settings(sim).active:
        prepare_vehicle_kernels()
    ros_args = ["--ros-args", "-r", f"__ns:={NAMESPACE}", "--params-file", str(params.file)]
    children = [
        ("controller_node", [py, "-m", "maarco_control.controller_node", *ros_args]),
        ("sim_node", [py, "-m", "maarco_sim.sim_node", *ros_args]),
    ]
    kept_logs = logs_dir(config.bag) if config.bag is not None else None
    plan = RunPlan(env, work, children, kept_logs, config.verbose, config.scenario is not None, config.bag)
    if config.bag is None and config.view is None:
        return plan
    topics = [f"{topic}:{msgtype}" for topic, msgtype in RECORDED_TOPICS.items()]
    recorder = [
        py,
        "-m",
        "maarco_bringup_scripts.cli",
        "record",
        *topics,
        *(["--bag", str(config.bag)] if config.bag is not None else []),
        "--storage",
        config.storage,
        "--use-sim-time",
        "--stamp-from-header",
        "--latched",
        *LATCHED_TOPICS,
        "--ready-file",
        str(work / READY_FILE),
        "--ready-when-matched",
        *published_topics(sim),
        "--resume",
        f"{NAMESPACE}/{SIM_NODE_PARAMETERS.node}",
        "--started-file",
        str(work / STARTED_FILE),
    ]
    if config.scenario is not None:  # a run: its reference, and it ends when the last step is recorded
        reference = work / REFERENCE_FILE
        reference.write_bytes(scenario_path_bytes(config.scenario))
        duration = config.scenario.duration
        recorder += [
            "--publish-latched",
            f"{absolute(names.REFERENCE)}:{RECORDED_TOPICS[absolute(names.REFERENCE)]}={reference}",
            "--published-readers",
            "2",  # the controller and the recorder itself
            "--until-stamp",
            str(START_TIME + duration),
            "--until-topics",
            *step_topics(sim),
            *last_sensor_samples(sim, duration),
            "--reached-file",
            str(work / REACHED_FILE),
            "--stall-timeout",
            str(STALL_TIMEOUT),
        ]
    if config.view is not None:
        recorder += ["--view", "--view-host", config.view.host, "--view-port", str(config.view.port)]
        if config.view.read_only:
            recorder.append("--view-read-only")
        recorder += ["--view-steer", *(f"{topic}:{RECORDED_TOPICS[topic]}" for topic in STEERING_TOPICS)]
    plan.children.append(("recorder", recorder))
    return plan


def prepare_vehicle_kernels() -> None:
    """Compile the real vehicle's kernels into the cache before a realistic sim_node starts (or
    load them: well under a second), so that its start-up is not a first compile inside the
    start-up timeout; says so when it is the first compile (about 20 s, once per machine)."""
    from maarco_sim.model.batch import compile_vehicle_kernels

    note = threading.Timer(2.0, lambda: print("compiling the real vehicle's kernels, once per machine (about 20 s)"))
    note.start()
    try:
        compile_vehicle_kernels()
    finally:
        note.cancel()


class NodeParams(NamedTuple):
    """The nodes' params file of a run, and sim_node's config as it reads it."""

    file: Path
    sim: SimConfig


def _write_params(config: TwinConfig, work: Path) -> NodeParams:
    """The nodes' params file in `work`; an open-loop scenario's schedule beside it, for the controller."""
    parameters = node_parameters(config)
    if config.scenario is not None and config.scenario.inputs is not None:
        schedule = work / "input_schedule.csv"
        config.scenario.inputs.write_csv(schedule)
        parameters[f"/**/{CONTROLLER_NODE_PARAMETERS.node}"]["ros__parameters"]["input_schedule"] = str(schedule)
    params_file = work / "params.yaml"
    params_file.write_text(dump_params_file(parameters))
    return NodeParams(
        params_file, SimConfig.from_values(parameters[f"/**/{SIM_NODE_PARAMETERS.node}"]["ros__parameters"])
    )


def run(config: TwinConfig) -> RunTiming:
    """Run the scenario in this process (supervisor.supervise); the bag is finalised whatever
    happens. Raises RunError or ParameterError."""
    assert config.scenario is not None and config.bag is not None
    launch = time.monotonic()
    stop = StopRequest()
    with reserved_domain_id() as domain, tempfile.TemporaryDirectory(prefix="maarco-run-") as tmp, stop.catching():
        work = Path(tmp)
        plan = plan_run(config, _write_params(config, work), ros_environment(domain, work), work)
        return RunTiming(*supervise(plan, stop, launch))


def exec_run(config: TwinConfig, write_report: Callable[[Path], object]) -> NoReturn:
    """`maarco run` through the nodes: prepare the run here, then replace this process by the run's
    own (supervised_run.main, which imports no numpy: about 25 MB less beside the nodes), which runs it
    and reports from the context `write_report` writes into the file it is given. Raises
    ParameterError only before the exec; the run's folder and its reserved domain pass to the new
    process, which removes and releases them."""
    assert config.scenario is not None and config.bag is not None
    launch = time.monotonic()
    domain, holder = reserve_domain_id()
    work = Path(tempfile.mkdtemp(prefix="maarco-run-"))
    try:
        plan = plan_run(config, _write_params(config, work), ros_environment(domain, work), work)
        write_report(work / REPORT_FILE)
        exec_supervisor(ExecutedRun(plan, launch, holder.fileno(), work / REPORT_FILE), work / HANDOVER_FILE)
    finally:  # (reached only when the exec did not happen)
        holder.close()
        shutil.rmtree(work, ignore_errors=True)


def up(config: TwinConfig) -> float:
    """The twin as a service in the user's ROS environment until Ctrl-C (RunError if a child dies);
    returns how long it ran [wall s]."""
    stop = StopRequest()
    with tempfile.TemporaryDirectory(prefix="maarco-up-") as tmp, stop.catching():
        work = Path(tmp)
        # ROS's own logs: the user's
        plan = plan_run(config, _write_params(config, work), ros_environment(None), work)
        with Children(plan.env, work, stop, verbose=plan.verbose, kept_logs=plan.kept_logs) as children:
            start(children, plan)
            print(
                f"maarco up: {config.mode} twin on {NAMESPACE}/* (ROS_DOMAIN_ID="
                f"{os.environ.get('ROS_DOMAIN_ID', '0')}); publish a nav_msgs/Path on {NAMESPACE}/reference."
                " Ctrl-C stops.",
                flush=True,
            )
            serving = time.monotonic()
            while not stop.requested:  # Ctrl-C is the normal end of a service
                children.check(stop_is_error=False)
                time.sleep(0.1)
            return time.monotonic() - serving
