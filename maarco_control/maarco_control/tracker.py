"""The tracking controller of one vehicle: its inputs, the law and the allocation, one call per
control cycle.

    from maarco_control.tracker import Tracker
    tracker = Tracker(VehicleModel())            # the controller's own model of the plant
    tracker.set_reference(Reference.from_poses(times, positions, quaternions))
    step = tracker.update(t, eta, nu)           # step.u = [T_L, T_R, b_L, b_R] [N]

What it follows is its `mode` (the same numbers as maarco_msgs/TrackingStatus.MODE_*):

- HOLD: station keeping on the first pose it is given, before any input, or where the vehicle was
  when a wrench command timed out;
- PATH, GOAL: a `Reference` (a Path it was sent, or the plan to a goal pose);
- VELOCITY: a `VelocityReference` moved by velocity commands (which holds its pose once they time out);
- WRENCH: a body wrench, only allocated (the law is bypassed), until it times out;
- OPEN_LOOP: an `InputSchedule` played as it is (no feedback, no law) to its end; while one plays,
  every other input is ignored.

On the ground (a `GroundInput` whose medium is GROUND, ICE or UNDER_ICE, with `land` on) the reference is
followed by the land law (maarco_control.land_law) with the screws' rates instead: the step's
`land` carries them, and its drive commands are the thrusts off and the drums emptied. A reference
that leaves the face (well below the vehicle under ice, above it on the sea floor) gives it back
to the water law, which floods the drums (or empties them) to follow it.
"""

from __future__ import annotations

import dataclasses
import enum
import math
from typing import NamedTuple

import numpy as np

from maarco_control.allocation import Allocation, SlidingMass, allocate
from maarco_control.controller_config import ControllerConfig
from maarco_control.input_schedule import InputSchedule, InputScheduleError, read_csv
from maarco_control.land_law import LandGains, LandLaw, LandMode, LandOutput, wrap
from maarco_control.law import DEFAULT_K, DEFAULT_LAMBDA, LawOutput, TrackingLaw
from maarco_control.parameters import CONTROLLER_NODE_PARAMETERS
from maarco_control.reference import Reference
from maarco_control.velocity_reference import BodyVelocity, VelocityReference
from maarco_sim.model import ParameterError, VehicleModel, input_wrench
from maarco_sim.model.kinematics import Array
from maarco_sim.model.terrain import Medium

DEFAULT_INPUT_TIMEOUT: float = CONTROLLER_NODE_PARAMETERS.default("input_timeout")  # [s]
DEFAULT_LAND_HOLD_TIME: float = CONTROLLER_NODE_PARAMETERS.default("land_hold_time")  # [s]
DEFAULT_LAND_LEAVE_DISTANCE: float = CONTROLLER_NODE_PARAMETERS.default("land_leave_distance")  # [m]


class Mode(enum.IntEnum):
    """What the tracker follows (maarco_msgs/TrackingStatus.MODE_*)."""

    HOLD = 0
    PATH = 1
    GOAL = 2
    VELOCITY = 3
    WRENCH = 4
    OPEN_LOOP = 5


LAND_MEDIA = (Medium.GROUND, Medium.ICE, Medium.UNDER_ICE)  # where the land law drives


class GroundInput(NamedTuple):
    """What the tracker reads of the simulator's DriveState for the odometry it answers."""

    medium: Medium
    rates: tuple[float, float]  # the screws' measured rates [rev/s], [left, right]


@dataclasses.dataclass(frozen=True)
class ControlStep:
    """Everything one control cycle computed (what TrackingStatus carries)."""

    time: float  # [s]
    desired: tuple[Array, Array, Array]  # eta_d, eta_d_dot, eta_d_ddot
    law: LawOutput  # in WRENCH mode: the commanded wrench, with zero errors
    allocation: Allocation
    has_reference: bool  # False until the first input (holding station on the first pose)
    mode: Mode
    medium: Medium = Medium.WATER  # of the GroundInput it answered (WATER without one)
    land: LandOutput | None = None  # the land law's rates, when it drives (on the ground)
    land_mode: LandMode = LandMode.OFF

    @property
    def rate_command(self) -> tuple[float, float, float, float] | None:
        """On the ground, [n_L, n_R] [rev/s] and [b_L, b_R] [N] for drive_rate_cmd; else None."""
        if self.land is None:
            return None
        u = self.allocation.u
        return (float(self.land.rates[0]), float(self.land.rates[1]), float(u[2]), float(u[3]))

    @property
    def u(self) -> Array:
        """Drive commands [T_L, T_R, b_L, b_R] [N], within limits."""
        return self.allocation.u

    @property
    def mass_command(self) -> float:
        """The sliding mass's set-point [m] (0 without it)."""
        return self.allocation.mass_command


def land_law(config: ControllerConfig) -> LandLaw | None:
    """controller_node's land law (None with `land` off): its land_* gains, the screws' lead, the
    blades' radius r_hd + h_b and the half track of the config's vehicle."""
    if not config.land:
        return None
    p = config.vehicle
    gains = LandGains(
        config.land_k_along,
        config.land_k_lateral,
        config.land_k_heading,
        config.land_k_crab,
        config.land_rate_max,
        config.land_rate_slew,
        config.land_estimate_time,
        config.land_prior_weight,
        config.land_turn_min,
    )
    return LandLaw(config.screw_lead, p.r_hd + p.blade_height, p.d_hd, gains)


class Tracker:
    """Stateful controller: keeps the current input (or the station-keeping pose)."""

    def __init__(
        self,
        model: VehicleModel,
        lambda_gain: float | tuple[float, ...] | Array = DEFAULT_LAMBDA,
        k_gain: float | tuple[float, ...] | Array = DEFAULT_K,
        input_timeout: float = DEFAULT_INPUT_TIMEOUT,
        sliding_mass: bool = False,
        land: LandLaw | None = None,
        land_mode: str = "auto",
        land_hold_time: float = DEFAULT_LAND_HOLD_TIME,
        land_leave_distance: float = DEFAULT_LAND_LEAVE_DISTANCE,
    ) -> None:
        """input_timeout [s] (sim time): how long a velocity or wrench command stays in force;
        `sliding_mass`: the model's m_s realises the law's pitch moment (allocation.SlidingMass);
        `land`: the law on the ground, in `land_mode` (auto, steer or crab; None: the water law
        everywhere), kept until the medium has been off the ground for land_hold_time [s], or while
        the reference is more than land_leave_distance [m] off the face it is on, away from it."""
        self.model = model
        p = model.params
        self.land = land
        self.land_mode = land_mode
        self.on_land = False  # the land law drove the last cycle
        self.land_hold_time = land_hold_time
        self.land_leave_distance = land_leave_distance
        self.off_ground_since: float | None = None  # [s] while on land: when the medium left the ground
        self.sliding_mass = SlidingMass(p.m_s, p.x_s_max, p.g) if sliding_mass else None
        self.law = TrackingLaw(model, lambda_gain, k_gain)
        self._dry_model = model
        self._water_models: dict[float, VehicleModel] = {}
        self.input_timeout = input_timeout
        self.reference: Reference | VelocityReference | None = None
        self.has_reference = False
        self.mode = Mode.HOLD
        self.wrench = np.zeros(6)
        self.wrench_time = -math.inf
        self.schedule: InputSchedule | None = None
        self.schedule_start: float | None = None

    @classmethod
    def from_config(cls, config: ControllerConfig) -> Tracker:
        """controller_node's tracker: the law on the config's vehicle model with its gains and input
        timeout, playing its input_schedule open loop if it names one (ParameterError if that file
        cannot be read)."""
        tracker = cls(
            VehicleModel(config.vehicle),
            config.lambda_gain,
            config.k_gain,
            config.input_timeout,
            config.sliding_mass,
            land_law(config),
            config.land_mode,
            config.land_hold_time,
            config.land_leave_distance,
        )
        if config.input_schedule:
            try:
                tracker.play_schedule(read_csv(config.input_schedule))
            except InputScheduleError as error:
                raise ParameterError(f"input_schedule: {error}") from None
        return tracker

    def play_schedule(self, schedule: InputSchedule, start_time: float | None = None) -> None:
        """Send the schedule's commands from start_time [s] (None: the next update's time) on,
        open loop (mode OPEN_LOOP); the other inputs are ignored from now on."""
        self.schedule, self.schedule_start = schedule, start_time
        self.has_reference = True
        self.mode = Mode.OPEN_LOOP

    def set_water_fill(self, fill: float) -> None:
        """Carry the water of drums filled to `fill` (0 empty to 1 full, the mean of the two) in the
        law's model: each drive's mass m_hd gains rho (fill - 1/2) V_cyl (the paper's masses are
        the trim at half fill), with z_b scaled so that the buoyancy's moment B z_b stays the
        trim's (the water sits on the centre line). The allocation is unchanged."""
        key = round(fill, 4)  # the fills change slowly: a model per 1e-4 of fill
        model = self._water_models.get(key)
        if model is None:
            p = self._dry_model.params
            water = p.rho * (key - 0.5) * math.pi * p.r_hd**2 * p.l_hd  # [kg] per drive
            m_t = self._dry_model.coeff.m_T
            model = VehicleModel(p.replace(m_hd=p.m_hd + water, z_b=p.z_b * m_t / (m_t + 2.0 * water)))
            self._water_models[key] = model
        self.law.model = model

    def set_reference(self, reference: Reference, mode: Mode = Mode.PATH) -> None:
        """Follow a reference (a Path's, or a goal's plan) from now on."""
        if self.schedule is not None:
            return
        self.reference = reference
        self.has_reference = True
        self.mode = mode

    def command_velocity(self, time: float, velocity: BodyVelocity) -> None:
        """A velocity command at time [s]; the first starts from the pose of the next update."""
        if self.schedule is not None:
            return
        if self.mode != Mode.VELOCITY:
            self.reference = None  # the next update starts a VelocityReference at the vehicle's pose
            self.mode = Mode.VELOCITY
        self.has_reference = True
        self._velocity_command = (time, velocity)
        if isinstance(self.reference, VelocityReference):
            self.reference.command(time, velocity)

    def command_wrench(self, time: float, wrench: Array) -> None:
        """A body wrench [X, Y, Z, K, M, N] [N, N m] at time [s], to be allocated until it times out."""
        if self.schedule is not None:
            return
        self.wrench = np.asarray(wrench, dtype=float).copy()
        self.wrench_time = time
        self.has_reference = True
        self.mode = Mode.WRENCH

    def update(self, t: float, eta: Array, nu: Array, ground: GroundInput | None = None) -> ControlStep:
        """Commands for the state (eta [m, rad] in odom, nu [m/s, rad/s] in base_link) at t [s];
        `ground`: the DriveState of the same time, for the land law."""
        medium = ground.medium if ground is not None else Medium.WATER
        coeff = self.model.coeff
        d_hd = self.model.params.d_hd
        gains = self.model.gains
        if self.schedule is not None:
            return self._open_loop(t, eta, medium)
        if self.mode == Mode.WRENCH:
            if t - self.wrench_time <= self.input_timeout:
                allocation = allocate(
                    self.wrench, eta[3], eta[4], d_hd, coeff.thrust_max, coeff.ballast_max, gains, self.sliding_mass
                )
                zeros = np.zeros(6)
                law = LawOutput(tau=self.wrench.copy(), error=zeros, error_rate=zeros, composite_error=zeros)
                desired = (np.asarray(eta, dtype=float).copy(), np.zeros(6), np.zeros(6))
                return ControlStep(t, desired, law, allocation, self.has_reference, self.mode, medium)
            self.mode, self.reference = Mode.HOLD, Reference.hold(eta, t)
        if self.reference is None:
            if self.mode == Mode.VELOCITY:
                self.reference = VelocityReference(t, eta, self.input_timeout)
                self.reference.command(*self._velocity_command)
            else:
                self.reference = Reference.hold(eta, t)
        desired = self.reference.sample(t)
        on_land = (
            self.land is not None
            and ground is not None
            and self._on_the_ground(t, ground.medium)
            and not self._leaving(ground.medium, float(eta[2]), float(desired[0][2]))
        )
        if not on_land:
            self.on_land = False
        elif self.land is not None and ground is not None:
            if not self.on_land:  # the land law takes over from the screws as they turn
                self.land.start(ground.rates)
                self.on_land = True
            return self._on_land(self.land, t, eta, nu, desired, medium)
        law = self.law.body_form(eta, nu, *desired)
        allocation = allocate(
            law.tau, eta[3], eta[4], d_hd, coeff.thrust_max, coeff.ballast_max, gains, self.sliding_mass
        )
        return ControlStep(t, desired, law, allocation, self.has_reference, self.mode, medium)

    def _on_the_ground(self, t: float, medium: Medium) -> bool:
        """Whether the land law drives at t: on the ground or ice or under it, or off it for less than
        land_hold_time."""
        if medium in LAND_MEDIA:
            self.off_ground_since = None
            return True
        if not self.on_land:
            return False
        if self.off_ground_since is None:
            self.off_ground_since = t
        return t - self.off_ground_since < self.land_hold_time

    def _leaving(self, medium: Medium, z: float, z_d: float) -> bool:
        """The reference asks to leave the face the vehicle is on: its height z_d [m] is more than
        land_leave_distance from the vehicle's z [m], below it under ice or above it on the ground."""
        away = z - z_d if medium == Medium.UNDER_ICE else z_d - z
        return away > self.land_leave_distance

    def _on_land(
        self, land: LandLaw, t: float, eta: Array, nu: Array, desired: tuple[Array, Array, Array], medium: Medium
    ) -> ControlStep:
        """The land law's cycle: the screws' rates to follow (x, y, psi) of the reference; thrust
        off and the drums emptied (the most lift: ballast_max each)."""
        eta_d, eta_d_dot, _ = desired
        d, d_dot, e, n = eta_d.tolist(), eta_d_dot.tolist(), eta.tolist(), nu.tolist()
        planar_d, planar_rate = (d[0], d[1], d[5]), (d_dot[0], d_dot[1], d_dot[5])
        forced = {"steer": LandMode.STEER, "crab": LandMode.CRAB}
        mode = forced[self.land_mode] if self.land_mode in forced else land.choose(planar_d[2], planar_rate)
        # Upside down (under ice; by the attitude, so that a moment off the ice changes nothing):
        # v and r in the frame of body x with z up.
        upside_down = math.cos(e[3]) * math.cos(e[4]) < 0.0
        velocity = (n[0], -n[1], -n[5]) if upside_down else (n[0], n[1], n[5])
        out = land.update(t, (e[0], e[1], e[5]), velocity, planar_d, planar_rate, mode, upside_down)
        b_max = self.model.coeff.ballast_max
        u = np.array([0.0, 0.0, b_max, b_max])
        zeros = np.zeros(6)
        error = np.asarray(eta, dtype=float) - eta_d
        error[3], error[5] = wrap(error[3]), wrap(error[5])
        allocation = Allocation(u, (out.saturated[0], out.saturated[1], False, False), False, zeros, zeros)
        law = LawOutput(tau=zeros, error=error, error_rate=zeros, composite_error=zeros)
        return ControlStep(t, desired, law, allocation, self.has_reference, self.mode, medium, out, mode)

    def _open_loop(self, t: float, eta: Array, medium: Medium) -> ControlStep:
        """The schedule's commands at t, within the limits; the errors are zero (nothing is tracked)."""
        assert self.schedule is not None
        if self.schedule_start is None:
            self.schedule_start = t
        coeff = self.model.coeff
        wanted = self.schedule.command_at(t - self.schedule_start)
        limits = (coeff.thrust_max, coeff.thrust_max, coeff.ballast_max, coeff.ballast_max)
        u = [min(max(ui, -limit), limit) for ui, limit in zip(wanted, limits, strict=True)]
        ct = math.cos(eta[4])
        up = (-math.sin(eta[4]), ct * math.sin(eta[3]), ct * math.cos(eta[3]))
        realised = np.array(input_wrench(up, self.model.params.d_hd, self.model.produced(u)))
        saturated = (u[0] != wanted[0], u[1] != wanted[1], u[2] != wanted[2], u[3] != wanted[3])
        allocation = Allocation(np.array(u), saturated, False, realised, np.zeros(6))
        zeros = np.zeros(6)
        law = LawOutput(tau=realised, error=zeros, error_rate=zeros, composite_error=zeros)
        desired = (np.asarray(eta, dtype=float).copy(), zeros, zeros)
        return ControlStep(t, desired, law, allocation, self.has_reference, Mode.OPEN_LOOP, medium)
