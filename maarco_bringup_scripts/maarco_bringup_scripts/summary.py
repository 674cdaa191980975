"""Scoring a run from its bag against the analytic scenario trajectory (SCENARIOS.md)."""

from __future__ import annotations

from typing import Any

import numpy as np

from maarco_bringup_scripts.bag_reader import RunSeries
from maarco_bringup_scripts.scenarios import Scenario
from maarco_sim.model.kinematics import wrap_angle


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


def format_summary(summary: dict[str, Any]) -> str:
    s = summary
    return "\n".join(
        [
            f"scenario {s['scenario']} ({s['mode']}, {s['storage']}): {s['sim_time_s']:.2f} s simulated",
            f"  position error   RMS {s['pos_rms_m']:.3e} m, max {s['pos_max_m']:.3e} m",
            f"  heading error    max {s['heading_max_rad']:.3e} rad",
            f"  peak thrust      left {s['peak_thrust_n']['left']:.3f} N, right {s['peak_thrust_n']['right']:.3f} N",
            f"  peak ballast     left {s['peak_ballast_n']['left']:.3f} N, right {s['peak_ballast_n']['right']:.3f} N",
            f"  saturation       {'yes' if s['saturated'] else 'none'}",
            f"  pitch excursion  {s['pitch_max_rad']:.3e} rad",
            f"  wall time        {s['wall_time_s']:.2f} s (start-up {s['startup_s']:.2f} s), "
            f"real-time factor {s['real_time_factor']:.1f}x",
            f"  bag              {s['bag']}",
        ]
    )
