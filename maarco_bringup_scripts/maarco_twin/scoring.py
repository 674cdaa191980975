"""Scoring a run against the analytic scenario trajectory (docs/scenarios.md, How a run is judged),
from the series a run recorded (ROS-free: `maarco_bringup_scripts.bag_reader` reads them from a bag)."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from maarco_sim.model.kinematics import wrap_angle
from maarco_twin.scenarios import Scenario

DRIVES = ("T_L", "T_R", "b_L", "b_R")


@dataclasses.dataclass
class RunSeries:
    """The recorded series of one run, on sim time [s] from the header stamps."""

    odom_t: np.ndarray
    eta: np.ndarray  # N x 6 [x, y, z, roll, pitch, yaw] in odom [m, rad]
    nu: np.ndarray  # N x 6 body velocities (base_link) [m/s, rad/s]
    drive_t: np.ndarray
    applied: np.ndarray  # N x 4 [T_L, T_R, b_L, b_R] applied by the simulator [N]
    clipped: np.ndarray  # N x 4 bool: the simulator clipped the command it got (DriveState flags)
    command_t: np.ndarray
    commands: np.ndarray  # N x 4 drive commands of the controller [N]
    tracking_t: np.ndarray
    desired: np.ndarray  # N x 6 desired pose eta_d the controller tracked [m, rad]
    desired_velocity: np.ndarray  # N x 6 eta_d_dot [m/s, rad/s] in odom
    pose_error: np.ndarray  # N x 6 eta - eta_d the controller saw [m, rad]
    allocation_saturated: np.ndarray  # N x 4 bool: the controller clipped its allocation (TrackingStatus)
    counts: dict[str, int]  # messages per topic
    fills: np.ndarray | None = None  # N x 2 the drums' fills [-] at drive_t (None: a bag from before them)
    rotation_rates: np.ndarray | None = None  # N x 2 the screws' rates [rev/s] at drive_t
    current_t: np.ndarray | None = None  # the water current's stamps (None: no current in the run)
    current: np.ndarray | None = None  # N x 3 the current [m/s] in odom
    tracking_mode: np.ndarray | None = None  # N, TrackingStatus.mode at tracking_t (MODE_OPEN_LOOP = 5)
    faults: np.ndarray | None = None  # N x 8 the drives' faults at drive_t (DriveState: efficiency, stopped,
    #                                   stuck, leak, each [left, right])
    mass_command: np.ndarray | None = None  # N, the sliding mass's set-point [m] at tracking_t (TrackingStatus)
    mass_saturated: np.ndarray | None = None  # N bool: the pitch moment asked for more than the mass's travel
    mass_t: np.ndarray | None = None  # the sliding mass's state's stamps (None: no sliding mass in the run)
    mass_state: np.ndarray | None = None  # N x 2 its position [m] and velocity [m/s] along body x
    ground: np.ndarray | None = None  # N x 10 at drive_t (None: never on the ground): in contact [L, R],
    #   load [L, R] [N], sinkage [L, R] [m], slip [L, R] [-], the belly's load [N], DriveState.medium
    land: np.ndarray | None = None  # N x 5 at tracking_t: TrackingStatus land_mode, medium, the rate
    #   command [L, R] [rev/s] and the land law's slip estimate [-]

    def fault_times(self) -> np.ndarray:
        """The stamps [s] at which the drives' faults changed (injected, or cleared)."""
        if self.faults is None or len(self.faults) < 2:
            return np.zeros(0)
        changed = np.any(self.faults[1:] != self.faults[:-1], axis=1)
        return np.asarray(self.drive_t[1:][changed])

    @property
    def open_loop(self) -> bool:
        """The controller played an input schedule throughout (nothing was tracked)."""
        return self.tracking_mode is not None and len(self.tracking_mode) > 0 and bool(np.all(self.tracking_mode == 5))


@dataclasses.dataclass(frozen=True)
class Envelope:
    """Where a run counts as diverged (a warning in the summary, not a failure of the run)."""

    max_tilt_rad: float = 0.5  # |pitch| or the roll from the start's beyond about 29 degrees: turning over
    max_position_error_m: float = 0.1
    max_heading_error_rad: float = 0.1


def score(series: RunSeries, scenario: Scenario, start_time: float, envelope: Envelope = Envelope()) -> dict[str, Any]:
    """Tracking errors at the odometry stamps (horizontal on a world), actuator peaks, saturation counted in steps per
    actuator (the controller's allocation and the simulator's clipping apart), attitude
    excursions, and warnings where the run left the envelope."""
    if len(series.odom_t) == 0:
        raise ValueError("the bag holds no odometry")
    t = series.odom_t
    desired = np.array([scenario.pose(ti - start_time) for ti in t])
    # On a world the land law follows x, y and yaw, z being the terrain's: the error is horizontal.
    axes = 2 if scenario.world is not None else 3
    position = np.linalg.norm(series.eta[:, :axes] - desired[:, :axes], axis=1)
    heading = np.array([abs(wrap_angle(a - b)) for a, b in zip(series.eta[:, 5], desired[:, 5], strict=True)])
    pitch_error = np.abs(series.eta[:, 4] - desired[:, 4])
    mass = series.mass_command if series.mass_command is not None and len(series.mass_command) else np.zeros(1)
    mass_saturated = series.mass_saturated if series.mass_saturated is not None else np.zeros(0, dtype=bool)
    applied = np.abs(series.applied) if len(series.applied) else np.zeros((1, 4))
    controller = _steps(series.allocation_saturated)
    simulator = _steps(series.clipped)
    # the roll from the scenario's own (upside down under ice it starts at pi): turning over is leaving it
    initial_roll = scenario.initial_pose[3]
    roll = np.array([abs(wrap_angle(value - initial_roll)) for value in series.eta[:, 3]])
    pitch = np.abs(series.eta[:, 4])
    open_loop = scenario.inputs is not None  # nothing is tracked: the "errors" are from the start pose
    checked = [("pitch", pitch, "rad", envelope.max_tilt_rad), ("roll", roll, "rad", envelope.max_tilt_rad)]
    if not open_loop:
        checked += [
            ("the position error", position, "m", envelope.max_position_error_m),
            ("the heading error", heading, "rad", envelope.max_heading_error_rad),
        ]
    warnings = [
        f"{what} reached {values.max():.3g} {unit} at t = {t[int(values.argmax())] - start_time:.1f} s "
        f"(envelope {limit:g} {unit}): the run diverged"
        for what, values, unit, limit in checked
        if values.max() > limit
    ]
    return {
        "scenario": scenario.name,
        "open_loop": open_loop,
        "sim_time_s": float(t[-1] - t[0]),
        "pos_rms_m": float(np.sqrt(np.mean(position**2))),
        "pos_max_m": float(position.max()),
        "heading_max_rad": float(heading.max()),
        "peak_thrust_n": {"left": float(applied[:, 0].max()), "right": float(applied[:, 1].max())},
        "peak_ballast_n": {"left": float(applied[:, 2].max()), "right": float(applied[:, 3].max())},
        "saturation_steps": {"controller": controller, "simulator": simulator},
        "saturated": any(controller.values()) or any(simulator.values()),
        "pitch_max_rad": float(pitch.max()),
        "pitch_error_max_rad": float(pitch_error.max()),
        "sliding_mass": {"max_abs_m": float(np.abs(mass).max()), "saturated_steps": int(mass_saturated.sum())},
        "roll_max_rad": float(roll.max()),
        "diverged": bool(warnings),
        "warnings": warnings,
        "envelope": dataclasses.asdict(envelope),
        "odom_messages": len(t),
        "message_counts": series.counts,
    }


def _steps(flags: np.ndarray) -> dict[str, int]:
    """Steps in which each actuator was flagged."""
    counts = flags.reshape(-1, 4).sum(axis=0) if len(flags) else np.zeros(4)
    return {name: int(n) for name, n in zip(DRIVES, counts, strict=True)}
