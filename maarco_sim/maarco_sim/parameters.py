"""The parameter table of `sim_node` (ROS-free): the vehicle's keys, then the simulator's.

`sim_node` declares exactly these (`maarco_ros.parameters`); `--headless`, the ROS-free closed loop
and the shipped `config/sim.yaml` read the same table (a test checks the YAML against it).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Literal, get_args

from maarco_ros.common_parameters import RECORDER_WAIT_MAX
from maarco_ros.parameter_table import ParameterSpec, ParameterTable
from maarco_sim.frames import SENSORS
from maarco_sim.model.integrator import DEFAULT_STEP
from maarco_sim.model.params import VEHICLE_PARAMETERS
from maarco_sim.model.terrain import ContactSettings
from maarco_sim.sensors import STREAMS, SensorConfig

CONTACT = ContactSettings()  # the ground contact's defaults

TimeMode = Literal["lockstep", "realtime"]
# What each preset switches on of the real vehicle (docs/realism.md); off in default and paper.
REALISM_PRESETS: dict[str, dict[str, Any]] = {
    "realistic": {"water_ballast": True, "surface": True, "screw_drives": True}
}
# Default sensor mounts [x, y, z, roll, pitch, yaw] in base_link: the IMU at the CM, the pressure port
# on top of the console, the DVL below it looking down along -z, the GPS antenna on a 20 cm mast,
# the altimeter beside the DVL, its beam (its frame's x, REP-117) pitched down along -z, and the ice
# range's sonar on top of the console behind the pressure port, its beam pitched up along +z.
SENSOR_MOUNTS = (
    (0.0,) * 6,
    (0.05, 0.0, 0.06, 0.0, 0.0, 0.0),
    (0.0, 0.0, -0.08, 0.0, 0.0, 0.0),
    (0.0, 0.0, 0.2, 0.0, 0.0, 0.0),
    (0.03, 0.0, -0.08, 0.0, math.pi / 2, 0.0),
    (-0.05, 0.0, 0.06, 0.0, -math.pi / 2, 0.0),
)


def _seconds(name: str, default: float, description: str, runtime: bool = False) -> ParameterSpec:
    return ParameterSpec(
        name, "double", default, "s", description, minimum=0.0, minimum_exclusive=True, runtime=runtime
    )


def _positive(name: str, default: float, unit: str, description: str) -> ParameterSpec:
    return ParameterSpec(name, "double", default, unit, description, minimum=0.0, minimum_exclusive=True)


def _lag(name: str, unit: str, description: str) -> ParameterSpec:
    return ParameterSpec(name, "double", 0.0, unit, description, minimum=0.0)


_SENSOR_DEFAULTS: dict[str, Any] = {field.name: field.default for field in dataclasses.fields(SensorConfig)}
SENSOR_RATES = {
    "imu": 100.0,
    "pressure": 20.0,
    "depth": 20.0,
    "dvl": 8.0,
    "gps": 1.0,
    "altimeter": 10.0,
    "ice_range": 10.0,
}  # [Hz]


def _sensor(name: str, unit: str, description: str, positive: bool = False) -> ParameterSpec:
    """A noise figure of the sensors, its default that of SensorConfig."""
    return ParameterSpec(
        name, "double", _SENSOR_DEFAULTS[name], unit, description, minimum=0.0, minimum_exclusive=positive
    )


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
            "wait_for_recorder",
            "bool",
            False,
            "",
            "the start gate also waits until a recorder has matched every other per-step output "
            "(the bag misses no first message)",
        ),
        RECORDER_WAIT_MAX,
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
        _sensor(
            "surface_z", "m", "the water surface, the plane z = surface_z of the world frame (depth = surface_z - z)"
        ),
        ParameterSpec("sensor_noise", "bool", True, "", "add the sensors' noise and biases (false: exact readings)"),
        ParameterSpec(
            "sensor_seed", "integer", 0, "-", "seed of the sensors' noise (a run repeats bit for bit)", minimum=0
        ),
        *(
            ParameterSpec(
                f"{sensor}_rate",
                "double",
                SENSOR_RATES[sensor],
                "Hz",
                f"{sensor} sample rate in sim time; "
                "0 = off (sampled at the integrator steps: a divisor of 1/integrator_dt is exact)",
                minimum=0.0,
            )
            for sensor in STREAMS
        ),
        _sensor("atmospheric_pressure", "Pa", "air pressure on the surface", positive=True),
        _sensor("orientation_sigma", "rad", "IMU orientation noise, per axis"),
        _sensor("gyro_noise_density", "rad/s/sqrt(Hz)", "gyro white noise density"),
        _sensor("gyro_bias_sigma", "rad/s", "gyro bias, first-order Gauss-Markov sigma"),
        _sensor("gyro_bias_tau", "s", "gyro bias time constant", positive=True),
        _sensor("gyro_turn_on_sigma", "rad/s", "gyro turn-on bias sigma (constant over a run)"),
        _sensor("accel_noise_density", "m/s^2/sqrt(Hz)", "accelerometer white noise density"),
        _sensor("accel_bias_sigma", "m/s^2", "accelerometer bias, Gauss-Markov sigma"),
        _sensor("accel_bias_tau", "s", "accelerometer bias time constant", positive=True),
        _sensor("accel_turn_on_sigma", "m/s^2", "accelerometer turn-on bias sigma"),
        _sensor("pressure_sigma", "Pa", "pressure noise (the depth reading's, through rho g)"),
        _sensor("dvl_sigma", "m/s", "DVL velocity noise, per axis"),
        _sensor("dvl_min_range", "m", "DVL: no bottom lock (no message) nearer the ground below than this"),
        _sensor(
            "dvl_max_range",
            "m",
            "DVL: no bottom lock (no message) further than this from the ground below (a world's, the sea "
            "floor); without one it is taken to be in range",
            positive=True,
        ),
        _sensor("gps_sigma", "m", "GPS horizontal noise, per axis"),
        _sensor("altimeter_sigma", "m", "altimeter range noise"),
        _sensor("altimeter_min_range", "m", "altimeter: nearer than this reads -inf (REP-117)"),
        _sensor("altimeter_max_range", "m", "altimeter: no ground within this reads +inf (REP-117)", positive=True),
        _sensor("altimeter_field_of_view", "rad", "altimeter beam width (reported; the range is along its axis)"),
        _sensor("ice_range_sigma", "m", "ice range (the upward sonar) noise"),
        _sensor("ice_range_min_range", "m", "ice range: nearer than this reads -inf (REP-117)"),
        _sensor("ice_range_max_range", "m", "ice range: no ice within this reads +inf (REP-117)", positive=True),
        _sensor("ice_range_field_of_view", "rad", "ice range beam width (reported; the range is along its axis)"),
        ParameterSpec(
            "gps_datum_latitude",
            "double",
            _SENSOR_DEFAULTS["gps_datum"][0],
            "deg",
            "latitude of the world origin (local tangent plane)",
            minimum=-90.0,
            maximum=90.0,
        ),
        ParameterSpec(
            "gps_datum_longitude",
            "double",
            _SENSOR_DEFAULTS["gps_datum"][1],
            "deg",
            "longitude of the world origin",
            minimum=-180.0,
            maximum=180.0,
        ),
        ParameterSpec(
            "initial_velocity",
            "double_array",
            (0.0,) * 6,
            "m/s, rad/s",
            "initial nu = [u, v, w, p, q, r] in the body frame",
            length=6,
        ),
        ParameterSpec(
            "fault_schedule",
            "string",
            "",
            "",
            'drive faults at sim times after start_time, JSON: [[seconds, {"thrust_efficiency": [0.5, 1.0]}], ...] '
            "(a scenario file's faults; maarco_sim.faults)",
        ),
        ParameterSpec(
            "water_ballast",
            "bool",
            False,
            "",
            "ballast as water in the drums: its mass, CG shift and inertia, and pumps of finite flow "
            "(docs/realism.md); false: the paper's ideal ballast force",
        ),
        _seconds("fill_time_constant", 0.5, "water_ballast: the pump's time constant toward the target fill (assumed)"),
        ParameterSpec(
            "pump_flow_max",
            "double",
            5e-5,
            "m^3/s",
            "water_ballast: the pump's largest flow, in or out (3 L/min; assumed)",
            minimum=0.0,
            minimum_exclusive=True,
        ),
        ParameterSpec(
            "initial_fill",
            "double_array",
            (0.5, 0.5),
            "-",
            "water_ballast: each drum's fill at the start, [left, right], 0 empty to 1 full (0.5 neutral)",
            minimum=0.0,
            maximum=1.0,
            length=2,
        ),
        ParameterSpec(
            "surface",
            "bool",
            False,
            "",
            "the water surface at surface_z: sliced hydrostatics, added mass, drag and thrust scaled with "
            "each body's immersion, drives flood only under water (docs/realism.md); false: always deep",
        ),
        ParameterSpec(
            "hydrostatic_slices", "integer", 24, "-", "surface: discs per body of the sliced hydrostatics", minimum=1
        ),
        ParameterSpec(
            "sea_floor_depth",
            "double",
            0.0,
            "m",
            "the sea floor, a plane this far below surface_z that the vehicle rests on (docs/realism.md); 0 = none",
            minimum=0.0,
        ),
        ParameterSpec(
            "floor_stiffness",
            "double",
            5000.0,
            "N/m",
            "sea floor: the contact's stiffness, per body (assumed)",
            minimum=0.0,
            minimum_exclusive=True,
        ),
        ParameterSpec(
            "floor_damping",
            "double",
            200.0,
            "N s/m",
            "sea floor: the contact's damping, per body (assumed)",
            minimum=0.0,
        ),
        ParameterSpec(
            "screw_drives",
            "bool",
            False,
            "",
            "thrust from the screws' rotation and slip, with motor lag and reaction torque "
            "(docs/realism.md); false: ideal force drives",
        ),
        ParameterSpec(
            "screw_n_max",
            "double",
            5.0,
            "rev/s",
            "screw_drives: largest rotation rate",
            minimum=0.0,
            minimum_exclusive=True,
        ),
        _seconds("screw_motor_time_constant", 0.15, "screw_drives: the motor's time constant (assumed)"),
        ParameterSpec(
            "screw_lead",
            "double",
            0.1,
            "m",
            "screw_drives: the screw's advance per revolution (assumed)",
            minimum=0.0,
            minimum_exclusive=True,
        ),
        ParameterSpec(
            "screw_efficiency",
            "double",
            0.4,
            "-",
            "screw_drives: efficiency, for the reaction torque (assumed)",
            minimum=0.0,
            maximum=1.0,
            minimum_exclusive=True,
        ),
        ParameterSpec(
            "screw_torque_max",
            "double",
            None,
            "N m",
            "screw_drives: a motor's largest torque against the water's and the ground's load on its drum "
            "(unset: no limit; the motors' measured stall torque belongs here, docs/terrain.md)",
            minimum=0.0,
            minimum_exclusive=True,
            optional=True,
        ),
        ParameterSpec(
            "sliding_mass",
            "bool",
            False,
            "",
            "the paper's pitch actuator: the vehicle's m_s sliding along body x in the console, within "
            "+-x_s_max, on a position servo, commanded on sliding_mass_cmd (docs/realism.md); false: none",
        ),
        ParameterSpec(
            "wait_for_mass_command",
            "bool",
            False,
            "",
            "lockstep: a step also waits for the sliding mass's command stamped with it (set by maarco run "
            "when the controller drives the mass: controller_node's sliding_mass)",
        ),
        _seconds("sliding_mass_time_constant", 0.2, "sliding_mass: the position servo's time constant (assumed)"),
        ParameterSpec(
            "sliding_mass_rate_max",
            "double",
            0.05,
            "m/s",
            "sliding_mass: the servo's rate limit (assumed)",
            minimum=0.0,
            minimum_exclusive=True,
        ),
        _seconds(
            "sliding_mass_velocity_time_constant",
            0.02,
            "sliding_mass: the carriage's speed loop, under a quarter of the servo's time constant (assumed)",
        ),
        ParameterSpec(
            "world",
            "string",
            "",
            "",
            "a world file (YAML): the ground the screws drive on, a plane of a material (docs/terrain.md); "
            "needs screw_drives; empty = none",
        ),
        ParameterSpec(
            "world_material",
            "string",
            "",
            "",
            "world: the ground's material by name (an ice sheet's top's), in place of the world file's: one "
            "of the built-ins or of the file's materials (for sweeps); empty = the file's",
        ),
        ParameterSpec(
            "world_tilt",
            "double_array",
            (0.0, 0.0),
            "-",
            "world: [s_x, s_y] added to the world plane's slope, about odom's origin (for sweeps; a plane only)",
            length=2,
        ),
        ParameterSpec(
            "tow_force",
            "double",
            0.0,
            "N",
            "world: a load towed behind on the ground, its sliding friction: a level pull against the "
            "vehicle's motion along its heading (docs/terrain.md); 0 = none",
            minimum=0.0,
        ),
        _positive(
            "ground_normal_damping",
            CONTACT.normal_damping,
            "s/m",
            "world: Hunt and Crossley's damping of the ground's push, N (1 + lambda dz/dt) (assumed)",
        ),
        _positive(
            "ground_ice_stiffness", CONTACT.ice_stiffness, "N/m", "world: a drive's penalty stiffness on ice (assumed)"
        ),
        _positive(
            "ground_friction_displacement",
            CONTACT.friction_displacement,
            "m",
            "world: Dahl's creep before the blades' friction slides (assumed)",
        ),
        _positive(
            "ground_shear_damping_ratio",
            CONTACT.shear_damping_ratio,
            "-",
            "world: the damping ratio of the soil's shear and the friction's creep (assumed)",
        ),
        _positive(
            "ground_slip_speed",
            CONTACT.slip_speed,
            "m/s",
            "world: the speed over which the ruts' compaction resistance comes in (assumed)",
        ),
        _seconds(
            "ground_lift_time_constant",
            CONTACT.lift_time_constant,
            "world: a patch lifted off the ground forgets its shear in this (assumed)",
        ),
        ParameterSpec(
            "current_mean",
            "double_array",
            (0.0, 0.0, 0.0),
            "m/s",
            "the water current's mean velocity in the world frame [x, y, z]; settable at run time",
            length=3,
            runtime=True,
        ),
        ParameterSpec(
            "current_sigma",
            "double_array",
            (0.0, 0.0, 0.0),
            "m/s",
            "standard deviation of the current's Ornstein-Uhlenbeck fluctuation per axis (0: constant)",
            minimum=0.0,
            length=3,
        ),
        _seconds("current_time_constant", 10.0, "time constant of the current's fluctuation"),
        ParameterSpec("current_seed", "integer", 0, "-", "seed of the current's fluctuation", minimum=0),
        ParameterSpec(
            "paused",
            "bool",
            False,
            "",
            "hold sim time: nothing is stepped or published until false again (maarco pause / maarco resume)",
            runtime=True,
        ),
    ],
    {name: {**overrides, **REALISM_PRESETS.get(name, {})} for name, overrides in VEHICLE_PARAMETERS.presets.items()},
)
"""Every parameter of sim_node."""
