"""The printed form of a run's summary (`maarco_control.scoring.score` computes it)."""

from __future__ import annotations

from typing import Any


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
