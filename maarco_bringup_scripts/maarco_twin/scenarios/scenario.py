"""Scenarios (docs/scenarios.md): a reference trajectory, and where and in what water it runs.

The reference is a sequence of segments from the previous pose to a target, with the minimum-jerk
profile s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5; a hold keeps the pose. Poses are [x, y, z, yaw] in
`odom` with a roll and a pitch of their own (0 unless given), time from the scenario start [s].
A scenario may also set the vehicle's initial state, the environment (the current), fault events
and parameters, or play drive commands open loop instead of a reference (`inputs`, for
identification). Scenario files
(`maarco_twin.scenarios.files`) are read into this type; the built-ins are such files, in
`maarco_twin.scenarios.library`, the paper's five starting at rest at the origin.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from maarco_control.input_schedule import InputSchedule
from maarco_sim.faults import DriveFaults, fault_schedule_text
from maarco_sim.model.kinematics import Array

PATH_RATE = 20.0  # [Hz]: a scenario reaches the controller as a Path sampled at this rate


@dataclasses.dataclass(frozen=True)
class Segment:
    duration: float  # [s]
    target: tuple[float, float, float, float] | None  # [x, y, z, yaw] [m, rad]; None = hold
    pitch: float = 0.0  # the pitch at the target [rad] (nose down positive; tracked with the sliding mass)
    roll: float = 0.0  # the roll at the target [rad] (starboard down positive; by the drums' ballast difference)


@dataclasses.dataclass(frozen=True)
class FaultEvent:
    """From `time` [s] of scenario time on, the drives' faults are `faults`."""

    time: float
    faults: DriveFaults


@dataclasses.dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    segments: tuple[Segment, ...]
    start: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)  # the reference's first pose
    preset: str | None = None  # the preset it is meant for (a run's --preset wins)
    initial_pose: tuple[float, ...] = (0.0,) * 6  # [x, y, z, roll, pitch, yaw] [m, rad] in odom
    initial_velocity: tuple[float, ...] = (0.0,) * 6  # nu [m/s, rad/s] in base_link
    initial_fill: tuple[float, float] | None = None  # the drums' fills [-] (water ballast)
    environment: Mapping[str, Any] = dataclasses.field(default_factory=dict)  # sim_node's current_* keys
    faults: tuple[FaultEvent, ...] = ()
    parameters: Mapping[str, Mapping[str, Any]] = dataclasses.field(default_factory=dict)  # node -> overrides
    inputs: InputSchedule | None = None  # drive commands played open loop instead of tracking
    until: float | None = None  # [s]: the run ends here, before the segments do (`maarco run --until`)
    world: Path | None = None  # its world file (docs/terrain.md): the ground sim_node's screws drive on

    def with_inputs(self, inputs: InputSchedule) -> Scenario:
        """This scenario (its initial state, environment, faults) open loop: the schedule's commands
        instead of the tracked reference, which becomes a hold of the start pose as long as the schedule."""
        return dataclasses.replace(self, inputs=inputs, segments=(Segment(inputs.duration, None),))

    def cut(self, seconds: float) -> Scenario:
        """Its first `seconds` [s] only: the same reference, initial state and faults, ending early
        (ValueError unless 0 < seconds)."""
        if not (math.isfinite(seconds) and seconds > 0.0):
            raise ValueError(f"a scenario can be cut only after a positive time, not {seconds!r} s")
        return dataclasses.replace(self, until=min(seconds, self.until or math.inf))

    def sim_parameters(self) -> dict[str, Any]:
        """What the scenario sets of sim_node's parameters (initial state, environment, faults)."""
        values: dict[str, Any] = {
            "initial_pose": list(self.initial_pose),
            "initial_velocity": list(self.initial_velocity),
        }
        if self.initial_fill is not None:
            values["initial_fill"] = list(self.initial_fill)
        values.update(self.environment)
        if self.faults:
            values["fault_schedule"] = fault_schedule_text(self.faults)
        if self.world is not None:
            values["world"] = str(self.world)
        return {**values, **self.parameters.get("sim_node", {})}

    def controller_parameters(self) -> dict[str, Any]:
        """What the scenario sets of controller_node's parameters (on a world, the land law on)."""
        land = {"land": True} if self.world is not None else {}
        return {**land, **self.parameters.get("controller_node", {})}

    @property
    def duration(self) -> float:
        """How long a run of it lasts [s]: its reference's, or `until` where that comes first."""
        return self.reference_duration if self.until is None else min(self.reference_duration, self.until)

    @property
    def reference_duration(self) -> float:
        """The reference's duration [s]: the segments' (a cut run still gets all of it, so its
        spline, and the run, are those of the whole scenario up to the cut)."""
        return sum(s.duration for s in self.segments)

    def pose(self, t: float) -> Array:
        """eta_d(t) = [x, y, z, roll, pitch, yaw] [m, rad] at scenario time t [s] (held outside)."""
        start, start_attitude = np.asarray(self.start, dtype=float), np.zeros(2)  # [roll, pitch]
        elapsed = 0.0
        for segment in self.segments:
            if segment.target is None:
                target, target_attitude = start, start_attitude
            else:
                target = np.asarray(segment.target, dtype=float)
                target_attitude = np.array([segment.roll, segment.pitch])
            if t < elapsed + segment.duration:
                tau = max(0.0, (t - elapsed) / segment.duration)
                s = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)
                now = start + s * (target - start)
                roll, pitch = start_attitude + s * (target_attitude - start_attitude)
                return np.array([now[0], now[1], now[2], roll, pitch, now[3]])
            start, start_attitude = target, target_attitude
            elapsed += segment.duration
        return np.array([start[0], start[1], start[2], start_attitude[0], start_attitude[1], start[3]])

    def samples(self, rate: float) -> tuple[Array, Array]:
        """(times, poses) at t = k / rate for k = 0 ... rate * T, the last exactly at the end."""
        count = round(rate * self.reference_duration)
        times = np.arange(count + 1) / rate
        return times, np.array([self.pose(t) for t in times])
