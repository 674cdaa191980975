"""controller_node's parameters as one frozen, typed value: `ControllerConfig.from_values`.

Generated from CONTROLLER_NODE_PARAMETERS by tools/generate_configs.py: edit the table, then run
`make configs`. Do not edit by hand."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any, Literal

from maarco_control.parameters import CONTROLLER_NODE_PARAMETERS
from maarco_sim.model.params import VehicleParams


@dataclasses.dataclass(frozen=True)
class ControllerConfig:
    """controller_node's parameters, typed and checked (docs/parameters.md)."""

    preset: Literal["default", "paper", "realistic"] = "default"
    """parameter set applied first; the keys below override it (default: z_b = 1 cm; paper: z_b = 0, the paper's
    assumption)"""
    vehicle: VehicleParams = dataclasses.field(default_factory=VehicleParams)
    """The vehicle: geometry, masses, coefficients and their overrides (VEHICLE_PARAMETERS)."""
    control_rate: float = 50.0
    """[Hz] control cycles per second of sim time (docs/control.md) (> 0)"""
    lambda_gain: tuple[float, ...] = (1.0, 1.0, 1.0, 1.0, 1.0, 1.0)
    """6 values, [1/s] diagonal of Lambda, [x, y, z, roll, pitch, yaw] (paper eq. 18) (each > 0)"""
    k_gain: tuple[float, ...] = (10.0, 10.0, 10.0, 1.0, 1.0, 1.0)
    """6 values, [N s/m, N m s/rad] diagonal of K, [x, y, z, roll, pitch, yaw] (paper eq. 18) (each > 0)"""
    odom_timeout: float = 1.0
    """[s] no odometry for this long (wall): stop commanding and warn (> 0)"""
    position_error_warn: float = 0.1
    """[m] /diagnostics warns when the position error exceeds this (> 0)"""
    max_speed: float = 0.2
    """[m/s] peak speed of a goal_pose plan; cmd_vel surge and heave are clipped to it (> 0)"""
    max_angular_rate: float = 0.2
    """[rad/s] peak roll, pitch and yaw rate of a goal_pose plan; cmd_vel yaw rate is clipped to it (> 0)"""
    goal_min_duration: float = 1.0
    """[s] shortest leg of a goal_pose plan (> 0)"""
    goal_turn_distance: float = 0.05
    """[m] a goal further than this horizontally is reached by turning to face it, going, and turning to its
    heading (sway is not actuated); nearer, in one straight leg (>= 0)"""
    goal_sample_period: float = 0.1
    """[s] spacing of the poses of the Path a goal_pose plan is published as (>= 0.001)"""
    input_timeout: float = 0.5
    """[s] sim time a cmd_vel or cmd_wrench stays in force; then cmd_vel holds its reached pose and cmd_wrench
    holds the vehicle where it is (> 0)"""
    water_ballast_mass: bool = False
    """the controller's model carries the water its drums hold (drive_state's ballast_fill, the mean of the two),
    in its mass and inertia; false: the paper's trimmed mass (docs/realism.md)"""
    sliding_mass: bool = False
    """the pitch channel: the law's pitch moment realised by the vehicle's sliding mass, its set-point sent on
    sliding_mass_cmd with every drive command (sim_node's sliding_mass; docs/control.md); false: pitch is not
    actuated, as in the paper"""
    land: bool = False
    """the land law drives the screws' rates on drive_rate_cmd while the simulator's DriveState says ground or ice
    (a world; docs/control.md, On the ground); each odometry is answered with the DriveState of its stamp"""
    land_mode: Literal["auto", "steer", "crab"] = "auto"
    """the land law's mode: auto (crab where the path moves sideways to its heading, else steer), steer (forward
    and steer) or crab (sideways by co-rotation)"""
    land_hold_time: float = 0.5
    """[s] land: how long the medium must be off the ground before the water law takes back over (a vehicle
    touching down bobs on and off the ground) (>= 0)"""
    land_leave_distance: float = 0.3
    """[m] land: the water law takes back over while the reference is this far off the face the vehicle is on, away
    from it (below it under ice, above it on the ground): how a path leaves an ice sheet's underside or the sea
    floor (>= 0)"""
    screw_lead: float = 0.1
    """[m] land: the screws' advance per revolution p (sim_node's screw_lead) (> 0)"""
    land_k_along: float = 1.0
    """[1/s] land: along-track position error to forward speed (> 0)"""
    land_k_lateral: float = 4.0
    """[1/m^2] land, steer: lateral error times the path's speed to yaw rate (> 0)"""
    land_k_heading: float = 2.0
    """[1/s] land, steer: sin(heading error) to yaw rate (> 0)"""
    land_k_crab: float = 1.0
    """[1/s] land, crab: lateral position error to sideways speed (> 0)"""
    land_rate_max: float = 5.0
    """[rev/s] land: largest screw rate commanded (sim_node's screw_n_max) (> 0)"""
    land_rate_slew: float = 10.0
    """[rev/s^2] land: largest change of a commanded rate per second (> 0)"""
    land_estimate_time: float = 1.0
    """[s] land: memory of the ground's measured response (slip, turn) (> 0)"""
    land_prior_weight: float = 0.5
    """[rev^2/s] land: weight of the no-slip prior in the ground's response (as 1 rev/s driven for 0.5 s) (> 0)"""
    land_turn_min: float = 0.25
    """[-] land, auto: a turn response measured while steering below this fraction of the blades' no-slip p/d_hd:
    the ground rolls the drums instead, and the law crabs (x, y held, the heading let go) until it next takes
    over (>= 0 and <= 1)"""
    wait_for_reference: bool = False
    """true: answer no odometry before the first input (a Path, goal_pose, cmd_vel or cmd_wrench); false: hold
    station until then"""
    wait_for_recorder: bool = False
    """answer the first odometry once a recorder has matched every output, and the simulator drive_cmd (the
    orchestrator's start gate: the bag misses no first message)"""
    recorder_wait_max: float = 10.0
    """[s] wait_for_recorder: give up waiting after this long (wall), with a WARN naming the unmatched topics (>=
    0)"""
    input_schedule: str = ""
    """a CSV file of drive commands (time,T_L,T_R,b_L,b_R; docs/identification.md) played open loop from the first
    odometry on, instead of the tracking law; every other input is then ignored. Empty: off"""

    def __post_init__(self) -> None:
        for name in OWN_FIELDS:  # each value checked and in its declared type
            object.__setattr__(self, name, CONTROLLER_NODE_PARAMETERS[name].coerce(getattr(self, name)))

    @classmethod
    def from_values(cls, values: Mapping[str, Any] | None = None) -> ControllerConfig:
        """From flat values (a params file's ros__parameters): the table's defaults, those of the
        preset given where it changes them, overlaid with `values`; ParameterError naming a bad one."""
        resolved = CONTROLLER_NODE_PARAMETERS.resolve(values or {})
        vehicle = VehicleParams.from_mapping(resolved)
        return cls(vehicle=vehicle, **{name: resolved[name] for name in OWN_FIELDS})

    def values(self) -> dict[str, Any]:
        """The flat values `from_values` reads back to this config."""
        own = {name: getattr(self, name) for name in OWN_FIELDS}
        return {**own, **self.vehicle.as_mapping()}


OWN_FIELDS = tuple(f.name for f in dataclasses.fields(ControllerConfig) if f.name != "vehicle")
"""The parameters ControllerConfig holds as fields of their own (the rest are in `vehicle`)."""
