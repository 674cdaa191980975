"""Replay (ROS-free): a run's recorded inputs through the model, open loop, against its recorded state.

    replayed = replay(model, odom_t, eta, nu, input_t, inputs)       # arrays from a bag
    report = divergence(odom_t, eta, replayed, threshold=0.05)

The inputs are the drives' applied [T_L, T_R, b_L, b_R] [N] as DriveState reports them: each
message, stamped at the end of a step, gives what was applied over that step, so input k is held
from stamp k-1 to stamp k. The model starts from the first recorded state and integrates with the
simulator's own integrator, so a bag replayed against the parameters it was made with (the paper's
model, no actuator lag) follows it to rounding. How far and how soon a replay departs from a real
vehicle's bag is what says how good the model is.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from maarco_sim.model import Integrator, VehicleModel, VehicleState
from maarco_sim.model.integrator import DEFAULT_STEP
from maarco_sim.model.kinematics import Array, wrap_angle

DOF_NAMES = ("x", "y", "z", "roll", "pitch", "yaw")


class ReplayError(ValueError):
    """The recorded series cannot be replayed (the reason is the message)."""


@dataclasses.dataclass(frozen=True)
class Replayed:
    """The model's trajectory at the recorded odometry stamps."""

    times: Array  # [s]
    eta: Array  # N x 6 [m, rad] in odom
    nu: Array  # N x 6 [m/s, rad/s] in base_link


@dataclasses.dataclass(frozen=True)
class Divergence:
    """How far the replay departs from the recording."""

    rms: dict[str, float]  # per DOF [m, rad]
    max: dict[str, float]
    position_rms: float  # |p - p_replayed| [m]
    position_max: float
    diverged_at: float | None  # the first time [s from the start] the position is off by more than threshold
    threshold: float  # [m]
    duration: float  # [s]


def replay(
    model: VehicleModel,
    odom_t: Array,
    eta: Array,
    nu: Array,
    input_t: Array,
    inputs: Array,
    integrator_dt: float = DEFAULT_STEP,
) -> Replayed:
    """The open-loop trajectory from the first recorded state under the recorded inputs, sampled
    at the odometry stamps odom_t [s] (eta, nu the recorded states there; input_t [s] and inputs
    N x 4 [N] the applied inputs, each held over the step that ends at its stamp)."""
    odom_t, input_t = np.asarray(odom_t, dtype=float), np.asarray(input_t, dtype=float)
    inputs = np.asarray(inputs, dtype=float)
    if len(odom_t) < 2:
        raise ReplayError(f"need at least two odometry messages, got {len(odom_t)}")
    if len(input_t) == 0:
        raise ReplayError("no recorded inputs (DriveState or DriveCommand)")
    if not (np.all(np.isfinite(inputs)) and np.all(np.isfinite(eta)) and np.all(np.isfinite(nu))):
        raise ReplayError("the recorded series hold non-finite values")
    integrator = Integrator(model, integrator_dt)
    x = VehicleState.from_pose(eta[0], nu[0]).as_list()
    out_eta, out_nu = [np.asarray(eta[0], dtype=float)], [np.asarray(nu[0], dtype=float)]
    for k in range(1, len(odom_t)):
        start, end = odom_t[k - 1], odom_t[k]
        # the input applied over (start, end]: the first one stamped at or after its end
        index = min(int(np.searchsorted(input_t, end - 1e-9)), len(input_t) - 1)
        u = inputs[index].tolist()
        duration = end - start
        steps = max(1, math.ceil(duration / integrator_dt - 1e-9))
        for _ in range(steps):
            x = integrator.step_list(x, u, duration / steps)
        state = VehicleState.from_list(x)
        out_eta.append(state.eta())
        out_nu.append(state.velocity.copy())
    return Replayed(odom_t, np.array(out_eta), np.array(out_nu))


def divergence(odom_t: Array, eta: Array, replayed: Replayed, threshold: float) -> Divergence:
    """Per-DOF RMS and max of recorded - replayed, and when the position first strays beyond
    threshold [m]."""
    error = np.asarray(eta, dtype=float) - replayed.eta
    for i in (3, 5):
        error[:, i] = [wrap_angle(a) for a in error[:, i]]
    position = np.linalg.norm(error[:, :3], axis=1)
    beyond = np.flatnonzero(position > threshold)
    t0 = float(odom_t[0])
    return Divergence(
        rms={name: float(np.sqrt(np.mean(error[:, i] ** 2))) for i, name in enumerate(DOF_NAMES)},
        max={name: float(np.max(np.abs(error[:, i]))) for i, name in enumerate(DOF_NAMES)},
        position_rms=float(np.sqrt(np.mean(position**2))),
        position_max=float(position.max()),
        diverged_at=float(odom_t[beyond[0]]) - t0 if beyond.size else None,
        threshold=threshold,
        duration=float(odom_t[-1]) - t0,
    )
