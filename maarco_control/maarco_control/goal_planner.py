"""A minimum-jerk plan from the vehicle's state to a goal pose (what `goal_pose` asks for), ROS-free.

    plan = plan_to_goal(start_time, eta, eta_dot, goal, GoalLimits(0.2, 0.2, 1.0, 0.05, 0.1))
    reference = Reference.from_poses(plan.times, plan.positions, plan.quaternions)

The vehicle drives only along its axis (surge), heaves, rolls and yaws: sway is not actuated. So a
goal off to the side is reached in up to three legs, each a minimum-jerk quintic per DOF:

1. turn on the spot to face the goal (or to face away from it, reversing, whichever turn is the
   smaller), while roll and pitch go to the goal's;
2. go to the goal's position (depth included) on that heading;
3. turn to the goal's heading.

A goal within `turn_distance` horizontally of the start takes one leg, all DOFs at once. Legs that
move next to nothing (under 1 mm or 1 mrad) are folded into the next. Each leg lasts long enough
that its peak speed (1.875 times the mean, for a minimum-jerk profile from rest) keeps within the
speed and angular-rate limits, and at least `min_duration`. The first leg starts from the
vehicle's world rates eta_dot, the others from rest; every leg ends at rest.
"""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np

from maarco_sim.model.kinematics import Array, quaternion_from_euler, wrap_angle

MINIMUM_JERK_PEAK = 1.875  # peak over mean speed of the minimum-jerk profile 10s^3 - 15s^4 + 6s^5 [-]
STILL = 1e-9  # a goal nearer than this [m, rad] is where the vehicle is: the plan is a hold
FOLD = 1e-3  # a turn or a last leg that moves less than this [m, rad] is folded into its neighbour


@dataclasses.dataclass(frozen=True)
class GoalLimits:
    """How fast a plan may move (controller_node's goal_* parameters)."""

    max_speed: float  # peak translational speed [m/s]
    max_angular_rate: float  # peak roll, pitch and yaw rate [rad/s]
    min_duration: float  # shortest leg [s]
    turn_distance: float  # horizontal distance from which the plan turns to face the goal first [m]
    sample_period: float  # spacing of the plan's poses [s]


@dataclasses.dataclass(frozen=True)
class Leg:
    """One quintic per DOF from (start, start_rate) to (end, at rest) over duration [s]."""

    start: Array  # eta [m, rad]
    start_rate: Array  # eta_dot [m/s, rad/s]
    end: Array  # eta, roll and yaw unwrapped relative to start
    duration: float  # [s]

    def sample(self, s: float) -> Array:
        """eta at the fraction s in [0, 1] of the leg."""
        distance = self.end - self.start
        v0 = self.start_rate * self.duration  # the rate in units per leg
        c3, c4, c5 = 10.0 * distance - 6.0 * v0, -15.0 * distance + 8.0 * v0, 6.0 * distance - 3.0 * v0
        return self.start + v0 * s + ((c5 * s + c4) * s + c3) * s**3


@dataclasses.dataclass(frozen=True)
class GoalPlan:
    """The plan's poses, as a nav_msgs/Path carries them."""

    times: Array  # [s], strictly increasing, from the start time
    etas: Array  # N x 6 [m, rad], roll and yaw unwrapped
    legs: tuple[Leg, ...]

    @property
    def positions(self) -> Array:
        """N x 3 [m] in odom."""
        return self.etas[:, :3]

    @property
    def quaternions(self) -> Array:
        """N x 4 [w, x, y, z], body to odom."""
        return np.array([quaternion_from_euler(*eta[3:]) for eta in self.etas])

    @property
    def duration(self) -> float:
        """[s]"""
        return float(self.times[-1] - self.times[0])


def leg_duration(start: Array, end: Array, limits: GoalLimits) -> float:
    """The shortest duration [s] that keeps a leg from rest within the limits."""
    distance = float(np.linalg.norm(end[:3] - start[:3]))
    rotation = float(np.max(np.abs(end[3:] - start[3:])))
    return max(
        MINIMUM_JERK_PEAK * distance / limits.max_speed,
        MINIMUM_JERK_PEAK * rotation / limits.max_angular_rate,
        limits.min_duration,
    )


def waypoints(eta: Array, goal: Array, turn_distance: float) -> list[Array]:
    """The start, the ends of the legs and the goal, roll and yaw unwrapped along the way."""
    start = np.asarray(eta, dtype=float)
    target = np.asarray(goal, dtype=float).copy()
    target[3] = start[3] + wrap_angle(target[3] - start[3])
    dx, dy = target[0] - start[0], target[1] - start[1]
    if math.hypot(dx, dy) <= turn_distance:
        target[5] = start[5] + wrap_angle(target[5] - start[5])
        points = [start, target]
    else:
        bearing = math.atan2(dy, dx)
        forward = wrap_angle(bearing - start[5])
        backward = wrap_angle(bearing + math.pi - start[5])
        heading = start[5] + (forward if abs(forward) <= abs(backward) else backward)
        facing = start.copy()
        facing[3:5] = target[3:5]
        facing[5] = heading
        arrived = target.copy()
        arrived[5] = heading
        target[5] = heading + wrap_angle(target[5] - heading)
        points = [start, facing, arrived, target]
    kept = [points[0]]
    for point in points[1:-1]:
        if np.max(np.abs(point - kept[-1])) > FOLD:
            kept.append(point)
    goal_step = float(np.max(np.abs(target - kept[-1])))
    if len(kept) > 1 and goal_step <= FOLD:
        kept[-1] = target
    elif goal_step > STILL:
        kept.append(target)
    return kept


def plan_to_goal(start_time: float, eta: Array, eta_dot: Array, goal: Array, limits: GoalLimits) -> GoalPlan:
    """The plan from pose eta [m, rad] moving at eta_dot (world rates) at start_time [s] to the goal
    pose [x, y, z, roll, pitch, yaw] in odom."""
    points = waypoints(eta, goal, limits.turn_distance)
    legs = []
    rate = np.asarray(eta_dot, dtype=float)
    for start, end in itertools.pairwise(points):
        legs.append(Leg(start, rate, end, leg_duration(start, end, limits)))
        rate = np.zeros(6)
    times, etas = [start_time], [points[0]]
    leg_start = start_time
    for leg in legs:
        samples = max(1, math.ceil(leg.duration / limits.sample_period))
        for k in range(1, samples + 1):
            times.append(leg_start + leg.duration * k / samples)
            etas.append(leg.sample(k / samples))
        leg_start += leg.duration
    return GoalPlan(np.array(times), np.array(etas), tuple(legs))
