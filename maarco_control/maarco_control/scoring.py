"""Scoring a run against the analytic scenario trajectory (docs/scenarios.md, How a run is judged),
from the series a run recorded (ROS-free: `maarco_bringup_scripts.bag_reader` reads them from a bag)."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from maarco_control.scenarios import Scenario
from maarco_sim.model.kinematics import wrap_angle


@dataclasses.dataclass
class RunSeries:
    """The recorded series of one run, on sim time [s] from the header stamps."""

    odom_t: np.ndarray
    eta: np.ndarray  # N x 6 [x, y, z, roll, pitch, yaw] in odom [m, rad]
    nu: np.ndarray  # N x 6 body velocities (base_link) [m/s, rad/s]
    drive_t: np.ndarray
    applied: np.ndarray  # N x 4 [T_L, T_R, b_L, b_R] applied by the simulator [N]
    saturated: np.ndarray  # N x 4 bool
    command_t: np.ndarray
    commands: np.ndarray  # N x 4 drive commands of the controller [N]
    tracking_t: np.ndarray
    desired: np.ndarray  # N x 6 desired pose eta_d the controller tracked [m, rad]
    counts: dict[str, int]  # messages per topic


def score(series: RunSeries, scenario: Scenario, start_time: float) -> dict[str, Any]:
    """Tracking errors at the odometry stamps, actuator peaks, saturation and pitch excursion."""
    if len(series.odom_t) == 0:
        raise ValueError("the bag holds no odometry")
    desired = np.array([scenario.pose(t - start_time) for t in series.odom_t])
    position = np.linalg.norm(series.eta[:, :3] - desired[:, :3], axis=1)
    heading = np.array([abs(wrap_angle(a - b)) for a, b in zip(series.eta[:, 5], desired[:, 5], strict=True)])
    applied = np.abs(series.applied) if len(series.applied) else np.zeros((1, 4))
    return {
        "scenario": scenario.name,
        "sim_time_s": float(series.odom_t[-1] - series.odom_t[0]),
        "pos_rms_m": float(np.sqrt(np.mean(position**2))),
        "pos_max_m": float(position.max()),
        "heading_max_rad": float(heading.max()),
        "peak_thrust_n": {"left": float(applied[:, 0].max()), "right": float(applied[:, 1].max())},
        "peak_ballast_n": {"left": float(applied[:, 2].max()), "right": float(applied[:, 3].max())},
        "saturated": bool(series.saturated.any()),
        "pitch_max_rad": float(np.abs(series.eta[:, 4]).max()),
        "odom_messages": len(series.odom_t),
        "message_counts": series.counts,
    }
