"""The parameter table of `sim_node` (ROS-free): the vehicle's keys, then the simulator's.

`sim_node` declares exactly these (`maarco_ros.parameters`); `--headless`, the ROS-free closed loop
and the shipped `config/sim.yaml` read the same table (a test checks the YAML against it).
"""

from __future__ import annotations

from typing import Literal, get_args

from maarco_sim.frames import SENSORS
from maarco_sim.model.integrator import DEFAULT_STEP
from maarco_sim.model.params import VEHICLE_PARAMETERS
from maarco_sim.parameter_table import ParameterSpec, ParameterTable

TimeMode = Literal["lockstep", "realtime"]
# Default sensor mounts [x, y, z, roll, pitch, yaw] in base_link: the IMU at the CM, the pressure port
# on top of the console, the DVL below it looking down along -z, the GPS antenna on a 20 cm mast.
SENSOR_MOUNTS = ((0.0,) * 6, (0.05, 0.0, 0.06, 0.0, 0.0, 0.0), (0.0, 0.0, -0.08, 0.0, 0.0, 0.0),
                 (0.0, 0.0, 0.2, 0.0, 0.0, 0.0))  # fmt: skip


def _seconds(name: str, default: float, description: str, runtime: bool = False) -> ParameterSpec:
    return ParameterSpec(name, "double", default, "s", description, minimum=0.0, minimum_exclusive=True,
                         runtime=runtime)  # fmt: skip


def _lag(name: str, unit: str, description: str) -> ParameterSpec:
    return ParameterSpec(name, "double", 0.0, unit, description, minimum=0.0)


SIM_NODE_PARAMETERS = ParameterTable(
    "sim_node",
    [
        *VEHICLE_PARAMETERS,
        ParameterSpec(
            "time_mode",
            "string",
            "lockstep",
            "",
            "lockstep: step when the command answering the "
            "current odometry arrives (deterministic); realtime: paced by the wall clock",
            choices=get_args(TimeMode),
        ),
        _seconds("control_period", 0.02, "lockstep: sim time advanced per answered command"),
        _seconds("integrator_dt", DEFAULT_STEP, "RK4 step (at most; a period is split into equal steps)"),
        ParameterSpec(
            "real_time_factor",
            "double",
            1.0,
            "-",
            "realtime: sim seconds per wall second",
            minimum=0.0,
            minimum_exclusive=True,
        ),
        ParameterSpec(
            "publish_rate",
            "double",
            50.0,
            "Hz",
            "realtime: odometry rate in sim time",
            minimum=0.0,
            minimum_exclusive=True,
        ),
        _seconds("cmd_timeout", 0.5, "no valid command for this long (sim time): thrust to zero, ballast held"),
        _seconds(
            "lockstep_timeout",
            1.0,
            "lockstep: re-publish the odometry after this wall time without a "
            "command, and step on at real-time pace once a controller has answered",
        ),
        _seconds("start_time", 1.0, "sim time of the initial state (non-zero: docs/runtime.md, Sim time)"),
        ParameterSpec(
            "initial_pose",
            "double_array",
            (0.0,) * 6,
            "m, rad",
            "initial [x, y, z, roll, pitch, yaw] in odom",
            length=6,
        ),
        ParameterSpec("publish_clock", "bool", True, "", "publish /clock (the simulator owns sim time)"),
        _lag("thrust_time_constant", "s", "first-order lag of the thrust; 0 = ideal"),
        _lag("ballast_time_constant", "s", "first-order lag of the ballast; 0 = ideal"),
        _lag("thrust_rate_limit", "N/s", "|dT/dt| limit; 0 = none"),
        _lag("ballast_rate_limit", "N/s", "|db/dt| limit; 0 = none"),
        ParameterSpec("stop_time", "double", 0.0, "s", "stop stepping at this sim time; 0 = never", minimum=0.0),
        ParameterSpec(
            "wait_for_subscribers",
            "integer",
            0,
            "-",
            "publish the first odometry once odom has this many subscribers (the orchestrator's start gate)",
            minimum=0,
        ),
        ParameterSpec(
            "publish_tf",
            "bool",
            True,
            "",
            "publish odom -> base_link on /tf (ground truth); turn it off "
            "when your own estimator publishes that transform",
        ),
        ParameterSpec("world_frame", "string", "odom", "", "the world frame (ENU, z up): odometry pose and /tf parent"),
        ParameterSpec("body_frame", "string", "base_link", "", "the body frame (FLU, at the CM): odometry child"),
        *(
            ParameterSpec(
                f"{sensor}_mount",
                "double_array",
                mount,
                "m, rad",
                f"{sensor}_link in the body frame: [x, y, z, roll, pitch, yaw] (/tf_static)",
                length=6,
            )
            for sensor, mount in zip(SENSORS, SENSOR_MOUNTS, strict=True)
        ),
        ParameterSpec(
            "paused",
            "bool",
            False,
            "",
            "hold sim time: nothing is stepped or published until false again (maarco pause / maarco resume)",
            runtime=True,
        ),
    ],
    VEHICLE_PARAMETERS.presets,
)
"""Every parameter of sim_node."""

ACTUATOR_DYNAMICS_KEYS = ("thrust_time_constant", "ballast_time_constant", "thrust_rate_limit", "ballast_rate_limit")
