"""The printed form of a run's summary (`maarco_twin.scoring.score` computes it)."""

from __future__ import annotations

from typing import Any


def format_summary(summary: dict[str, Any]) -> str:
    """The summary of a run as the terminal shows it (the timing and figure lines follow it)."""
    s = summary
    tracked = [
        f"  position error   RMS {s['pos_rms_m']:.3e} m, max {s['pos_max_m']:.3e} m",
        f"  heading error    max {s['heading_max_rad']:.3e} rad",
    ]
    if s.get("open_loop"):
        tracked = [f"  open loop        inputs played, nothing tracked: {s['pos_max_m']:.3f} m, "
                   f"{s['heading_max_rad']:.3f} rad at most from the start pose"]  # fmt: skip
    lines = [
        f"scenario {s['scenario']} ({s['mode']}, {s['storage']}): {s['sim_time_s']:.2f} s simulated",
        *tracked,
        f"  peak thrust      left {s['peak_thrust_n']['left']:.3f} N, right {s['peak_thrust_n']['right']:.3f} N",
        f"  peak ballast     left {s['peak_ballast_n']['left']:.3f} N, right {s['peak_ballast_n']['right']:.3f} N",
        f"  saturation       controller {_counts(s['saturation_steps']['controller'])}; "
        f"simulator clipped {_counts(s['saturation_steps']['simulator'])}",
        f"  attitude         max |pitch| {s['pitch_max_rad']:.3e} rad, max |roll| {s['roll_max_rad']:.3e} rad",
    ]
    mass = s.get("sliding_mass", {})
    if mass.get("max_abs_m") or mass.get("saturated_steps"):  # the controller drove the sliding mass
        lines += [
            f"  pitch error      max {s['pitch_error_max_rad']:.3e} rad",
            f"  sliding mass     max |set-point| {mass['max_abs_m']:.4f} m, saturated {mass['saturated_steps']} steps",
        ]
    lines += [f"  WARNING          {warning}" for warning in s["warnings"]]
    lines.append(f"  bag              {s['bag']}")
    if s.get("logs"):
        lines.append(f"  logs             {s['logs']}")
    return "\n".join(lines)


def format_timing(startup_s: float, loop_s: float, real_time_factor: float) -> str:
    """Start-up and the scenario loop, each on its own (the total follows once everything is done)."""
    return f"  timing           start-up {startup_s:.2f} s, loop {loop_s:.2f} s ({real_time_factor:.1f}x real time)"


def _counts(steps: dict[str, int]) -> str:
    """'none', or the steps per actuator that were flagged, e.g. 'T_L 43 steps, b_R 2 steps'."""
    flagged = [f"{name} {n} step{'s' if n != 1 else ''}" for name, n in steps.items() if n]
    return ", ".join(flagged) if flagged else "none"
