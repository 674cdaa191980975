"""sim_node's parameters as one frozen, typed value: `SimConfig.from_values`.

Generated from SIM_NODE_PARAMETERS by tools/generate_configs.py: edit the table, then run
`make configs`. Do not edit by hand."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any, Literal

from maarco_sim.model.params import VehicleParams
from maarco_sim.parameters import SIM_NODE_PARAMETERS


@dataclasses.dataclass(frozen=True)
class SimConfig:
    """sim_node's parameters, typed and checked (docs/parameters.md)."""

    preset: Literal["default", "paper", "realistic"] = "default"
    """parameter set applied first; the keys below override it (default: z_b = 1 cm; paper: z_b = 0, the paper's
    assumption)"""
    vehicle: VehicleParams = dataclasses.field(default_factory=VehicleParams)
    """The vehicle: geometry, masses, coefficients and their overrides (VEHICLE_PARAMETERS)."""
    time_mode: Literal["lockstep", "realtime"] = "lockstep"
    """lockstep: step when the command answering the current odometry arrives (deterministic); realtime: paced by
    the wall clock"""
    control_period: float = 0.02
    """[s] lockstep: sim time advanced per answered command (> 0)"""
    integrator_dt: float = 0.005
    """[s] RK4 step (at most; a period is split into equal steps) (> 0)"""
    real_time_factor: float = 1.0
    """[-] realtime: sim seconds per wall second (> 0)"""
    publish_rate: float = 50.0
    """[Hz] realtime: odometry rate in sim time (> 0)"""
    cmd_timeout: float = 0.5
    """[s] no valid command for this long (sim time): thrust to zero, ballast held (> 0)"""
    lockstep_timeout: float = 1.0
    """[s] lockstep: re-publish the odometry after this wall time without a command, and step on at real-time pace
    once a controller has answered (> 0)"""
    start_time: float = 1.0
    """[s] sim time of the initial state (non-zero: docs/runtime.md, Sim time) (> 0)"""
    initial_pose: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    """6 values, [m, rad] initial [x, y, z, roll, pitch, yaw] in odom"""
    publish_clock: bool = True
    """publish /clock (the simulator owns sim time)"""
    thrust_time_constant: float = 0.0
    """[s] first-order lag of the thrust; 0 = ideal (>= 0)"""
    ballast_time_constant: float = 0.0
    """[s] first-order lag of the ballast; 0 = ideal (>= 0)"""
    thrust_rate_limit: float = 0.0
    """[N/s] |dT/dt| limit; 0 = none (>= 0)"""
    ballast_rate_limit: float = 0.0
    """[N/s] |db/dt| limit; 0 = none (>= 0)"""
    stop_time: float = 0.0
    """[s] stop stepping at this sim time; 0 = never (>= 0)"""
    wait_for_subscribers: int = 0
    """[-] publish the first odometry once odom has this many subscribers (the orchestrator's start gate) (>= 0)"""
    wait_for_recorder: bool = False
    """the start gate also waits until a recorder has matched every other per-step output (the bag misses no first
    message)"""
    recorder_wait_max: float = 10.0
    """[s] wait_for_recorder: give up waiting after this long (wall), with a WARN naming the unmatched topics (>=
    0)"""
    publish_tf: bool = True
    """publish odom -> base_link on /tf (ground truth); turn it off when your own estimator publishes that
    transform"""
    world_frame: str = "odom"
    """the world frame (ENU, z up): odometry pose and /tf parent"""
    body_frame: str = "base_link"
    """the body frame (FLU, at the CM): odometry child"""
    imu_mount: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    """6 values, [m, rad] imu_link in the body frame: [x, y, z, roll, pitch, yaw] (/tf_static)"""
    pressure_mount: tuple[float, ...] = (0.05, 0.0, 0.06, 0.0, 0.0, 0.0)
    """6 values, [m, rad] pressure_link in the body frame: [x, y, z, roll, pitch, yaw] (/tf_static)"""
    dvl_mount: tuple[float, ...] = (0.0, 0.0, -0.08, 0.0, 0.0, 0.0)
    """6 values, [m, rad] dvl_link in the body frame: [x, y, z, roll, pitch, yaw] (/tf_static)"""
    gps_mount: tuple[float, ...] = (0.0, 0.0, 0.2, 0.0, 0.0, 0.0)
    """6 values, [m, rad] gps_link in the body frame: [x, y, z, roll, pitch, yaw] (/tf_static)"""
    altimeter_mount: tuple[float, ...] = (0.03, 0.0, -0.08, 0.0, 1.5707963267948966, 0.0)
    """6 values, [m, rad] altimeter_link in the body frame: [x, y, z, roll, pitch, yaw] (/tf_static)"""
    ice_range_mount: tuple[float, ...] = (-0.05, 0.0, 0.06, 0.0, -1.5707963267948966, 0.0)
    """6 values, [m, rad] ice_range_link in the body frame: [x, y, z, roll, pitch, yaw] (/tf_static)"""
    surface_z: float = 2.0
    """[m] the water surface, the plane z = surface_z of the world frame (depth = surface_z - z) (>= 0)"""
    sensor_noise: bool = True
    """add the sensors' noise and biases (false: exact readings)"""
    sensor_seed: int = 0
    """[-] seed of the sensors' noise (a run repeats bit for bit) (>= 0)"""
    imu_rate: float = 100.0
    """[Hz] imu sample rate in sim time; 0 = off (sampled at the integrator steps: a divisor of 1/integrator_dt is
    exact) (>= 0)"""
    pressure_rate: float = 20.0
    """[Hz] pressure sample rate in sim time; 0 = off (sampled at the integrator steps: a divisor of
    1/integrator_dt is exact) (>= 0)"""
    depth_rate: float = 20.0
    """[Hz] depth sample rate in sim time; 0 = off (sampled at the integrator steps: a divisor of 1/integrator_dt
    is exact) (>= 0)"""
    dvl_rate: float = 8.0
    """[Hz] dvl sample rate in sim time; 0 = off (sampled at the integrator steps: a divisor of 1/integrator_dt is
    exact) (>= 0)"""
    gps_rate: float = 1.0
    """[Hz] gps sample rate in sim time; 0 = off (sampled at the integrator steps: a divisor of 1/integrator_dt is
    exact) (>= 0)"""
    altimeter_rate: float = 10.0
    """[Hz] altimeter sample rate in sim time; 0 = off (sampled at the integrator steps: a divisor of
    1/integrator_dt is exact) (>= 0)"""
    ice_range_rate: float = 10.0
    """[Hz] ice_range sample rate in sim time; 0 = off (sampled at the integrator steps: a divisor of
    1/integrator_dt is exact) (>= 0)"""
    atmospheric_pressure: float = 101325.0
    """[Pa] air pressure on the surface (> 0)"""
    orientation_sigma: float = 0.01
    """[rad] IMU orientation noise, per axis (>= 0)"""
    gyro_noise_density: float = 0.00034
    """[rad/s/sqrt(Hz)] gyro white noise density (>= 0)"""
    gyro_bias_sigma: float = 3.9e-05
    """[rad/s] gyro bias, first-order Gauss-Markov sigma (>= 0)"""
    gyro_bias_tau: float = 1000.0
    """[s] gyro bias time constant (> 0)"""
    gyro_turn_on_sigma: float = 0.0087
    """[rad/s] gyro turn-on bias sigma (constant over a run) (>= 0)"""
    accel_noise_density: float = 0.004
    """[m/s^2/sqrt(Hz)] accelerometer white noise density (>= 0)"""
    accel_bias_sigma: float = 0.006
    """[m/s^2] accelerometer bias, Gauss-Markov sigma (>= 0)"""
    accel_bias_tau: float = 300.0
    """[s] accelerometer bias time constant (> 0)"""
    accel_turn_on_sigma: float = 0.196
    """[m/s^2] accelerometer turn-on bias sigma (>= 0)"""
    pressure_sigma: float = 20.0
    """[Pa] pressure noise (the depth reading's, through rho g) (>= 0)"""
    dvl_sigma: float = 0.005
    """[m/s] DVL velocity noise, per axis (>= 0)"""
    dvl_min_range: float = 0.3
    """[m] DVL: no bottom lock (no message) nearer the ground below than this (>= 0)"""
    dvl_max_range: float = 80.0
    """[m] DVL: no bottom lock (no message) further than this from the ground below (a world's, the sea floor);
    without one it is taken to be in range (> 0)"""
    gps_sigma: float = 1.5
    """[m] GPS horizontal noise, per axis (>= 0)"""
    altimeter_sigma: float = 0.01
    """[m] altimeter range noise (>= 0)"""
    altimeter_min_range: float = 0.05
    """[m] altimeter: nearer than this reads -inf (REP-117) (>= 0)"""
    altimeter_max_range: float = 30.0
    """[m] altimeter: no ground within this reads +inf (REP-117) (> 0)"""
    altimeter_field_of_view: float = 0.17
    """[rad] altimeter beam width (reported; the range is along its axis) (>= 0)"""
    ice_range_sigma: float = 0.01
    """[m] ice range (the upward sonar) noise (>= 0)"""
    ice_range_min_range: float = 0.05
    """[m] ice range: nearer than this reads -inf (REP-117) (>= 0)"""
    ice_range_max_range: float = 30.0
    """[m] ice range: no ice within this reads +inf (REP-117) (> 0)"""
    ice_range_field_of_view: float = 0.17
    """[rad] ice range beam width (reported; the range is along its axis) (>= 0)"""
    gps_datum_latitude: float = 78.92
    """[deg] latitude of the world origin (local tangent plane) (>= -90 and <= 90)"""
    gps_datum_longitude: float = 11.93
    """[deg] longitude of the world origin (>= -180 and <= 180)"""
    initial_velocity: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    """6 values, [m/s, rad/s] initial nu = [u, v, w, p, q, r] in the body frame"""
    fault_schedule: str = ""
    """drive faults at sim times after start_time, JSON: [[seconds, {"thrust_efficiency": [0.5, 1.0]}], ...] (a
    scenario file's faults; maarco_sim.faults)"""
    water_ballast: bool = False
    """ballast as water in the drums: its mass, CG shift and inertia, and pumps of finite flow (docs/realism.md);
    false: the paper's ideal ballast force"""
    fill_time_constant: float = 0.5
    """[s] water_ballast: the pump's time constant toward the target fill (assumed) (> 0)"""
    pump_flow_max: float = 5e-05
    """[m^3/s] water_ballast: the pump's largest flow, in or out (3 L/min; assumed) (> 0)"""
    initial_fill: tuple[float, ...] = (0.5, 0.5)
    """2 values, [-] water_ballast: each drum's fill at the start, [left, right], 0 empty to 1 full (0.5 neutral)
    (each >= 0 and <= 1)"""
    surface: bool = False
    """the water surface at surface_z: sliced hydrostatics, added mass, drag and thrust scaled with each body's
    immersion, drives flood only under water (docs/realism.md); false: always deep"""
    hydrostatic_slices: int = 24
    """[-] surface: discs per body of the sliced hydrostatics (>= 1)"""
    sea_floor_depth: float = 0.0
    """[m] the sea floor, a plane this far below surface_z that the vehicle rests on (docs/realism.md); 0 = none
    (>= 0)"""
    floor_stiffness: float = 5000.0
    """[N/m] sea floor: the contact's stiffness, per body (assumed) (> 0)"""
    floor_damping: float = 200.0
    """[N s/m] sea floor: the contact's damping, per body (assumed) (>= 0)"""
    screw_drives: bool = False
    """thrust from the screws' rotation and slip, with motor lag and reaction torque (docs/realism.md); false:
    ideal force drives"""
    screw_n_max: float = 5.0
    """[rev/s] screw_drives: largest rotation rate (> 0)"""
    screw_motor_time_constant: float = 0.15
    """[s] screw_drives: the motor's time constant (assumed) (> 0)"""
    screw_lead: float = 0.1
    """[m] screw_drives: the screw's advance per revolution (assumed) (> 0)"""
    screw_efficiency: float = 0.4
    """[-] screw_drives: efficiency, for the reaction torque (assumed) (> 0 and <= 1)"""
    screw_torque_max: float | None = None
    """[N m] screw_drives: a motor's largest torque against the water's and the ground's load on its drum (unset:
    no limit; the motors' measured stall torque belongs here, docs/terrain.md) (> 0)"""
    sliding_mass: bool = False
    """the paper's pitch actuator: the vehicle's m_s sliding along body x in the console, within +-x_s_max, on a
    position servo, commanded on sliding_mass_cmd (docs/realism.md); false: none"""
    wait_for_mass_command: bool = False
    """lockstep: a step also waits for the sliding mass's command stamped with it (set by maarco run when the
    controller drives the mass: controller_node's sliding_mass)"""
    sliding_mass_time_constant: float = 0.2
    """[s] sliding_mass: the position servo's time constant (assumed) (> 0)"""
    sliding_mass_rate_max: float = 0.05
    """[m/s] sliding_mass: the servo's rate limit (assumed) (> 0)"""
    sliding_mass_velocity_time_constant: float = 0.02
    """[s] sliding_mass: the carriage's speed loop, under a quarter of the servo's time constant (assumed) (> 0)"""
    world: str = ""
    """a world file (YAML): the ground the screws drive on, a plane of a material (docs/terrain.md); needs
    screw_drives; empty = none"""
    world_material: str = ""
    """world: the ground's material by name (an ice sheet's top's), in place of the world file's: one of the built-
    ins or of the file's materials (for sweeps); empty = the file's"""
    world_tilt: tuple[float, ...] = (0.0, 0.0)
    """2 values, [-] world: [s_x, s_y] added to the world plane's slope, about odom's origin (for sweeps; a plane
    only)"""
    tow_force: float = 0.0
    """[N] world: a load towed behind on the ground, its sliding friction: a level pull against the vehicle's
    motion along its heading (docs/terrain.md); 0 = none (>= 0)"""
    ground_normal_damping: float = 10.0
    """[s/m] world: Hunt and Crossley's damping of the ground's push, N (1 + lambda dz/dt) (assumed) (> 0)"""
    ground_ice_stiffness: float = 20000.0
    """[N/m] world: a drive's penalty stiffness on ice (assumed) (> 0)"""
    ground_friction_displacement: float = 0.005
    """[m] world: Dahl's creep before the blades' friction slides (assumed) (> 0)"""
    ground_shear_damping_ratio: float = 0.5
    """[-] world: the damping ratio of the soil's shear and the friction's creep (assumed) (> 0)"""
    ground_slip_speed: float = 0.01
    """[m/s] world: the speed over which the ruts' compaction resistance comes in (assumed) (> 0)"""
    ground_lift_time_constant: float = 0.05
    """[s] world: a patch lifted off the ground forgets its shear in this (assumed) (> 0)"""
    current_mean: tuple[float, ...] = (0.0, 0.0, 0.0)
    """3 values, [m/s] the water current's mean velocity in the world frame [x, y, z]; settable at run time"""
    current_sigma: tuple[float, ...] = (0.0, 0.0, 0.0)
    """3 values, [m/s] standard deviation of the current's Ornstein-Uhlenbeck fluctuation per axis (0: constant)
    (each >= 0)"""
    current_time_constant: float = 10.0
    """[s] time constant of the current's fluctuation (> 0)"""
    current_seed: int = 0
    """[-] seed of the current's fluctuation (>= 0)"""
    paused: bool = False
    """hold sim time: nothing is stepped or published until false again (maarco pause / maarco resume); settable at
    run time"""

    def __post_init__(self) -> None:
        for name in OWN_FIELDS:  # each value checked and in its declared type
            object.__setattr__(self, name, SIM_NODE_PARAMETERS[name].coerce(getattr(self, name)))

    @classmethod
    def from_values(cls, values: Mapping[str, Any] | None = None) -> SimConfig:
        """From flat values (a params file's ros__parameters): the table's defaults, those of the
        preset given where it changes them, overlaid with `values`; ParameterError naming a bad one."""
        resolved = SIM_NODE_PARAMETERS.resolve(values or {})
        vehicle = VehicleParams.from_mapping(resolved)
        return cls(vehicle=vehicle, **{name: resolved[name] for name in OWN_FIELDS})

    def values(self) -> dict[str, Any]:
        """The flat values `from_values` reads back to this config."""
        own = {name: getattr(self, name) for name in OWN_FIELDS}
        return {**own, **self.vehicle.as_mapping()}


OWN_FIELDS = tuple(f.name for f in dataclasses.fields(SimConfig) if f.name != "vehicle")
"""The parameters SimConfig holds as fields of their own (the rest are in `vehicle`)."""
