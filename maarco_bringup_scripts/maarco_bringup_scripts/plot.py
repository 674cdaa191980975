"""`maarco plot`: PNG figures of a run from its bag, like the paper's Figs. 3-7: desired and actual
position and heading against time, body speeds, the four drive commands, and the 3-D path."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from maarco_bringup_scripts.bag_reader import read_run


def plot_bag(bag: Path, out_dir: Path) -> list[Path]:
    """Write the figures of the run in `bag` to out_dir; returns their paths."""
    s = read_run(bag)
    out_dir.mkdir(parents=True, exist_ok=True)
    t0 = s.odom_t[0]
    t, td, tc = s.odom_t - t0, s.tracking_t - t0, s.command_t - t0
    written = []

    fig, axes = plt.subplots(4, 1, figsize=(9, 9), sharex=True)
    for axis, (i, label) in zip(axes, [(0, "x [m]"), (1, "y [m]"), (2, "z [m]"), (5, "yaw ψ [rad]")], strict=True):
        axis.plot(td, s.desired[:, i], "k--", lw=1.5, label="desired")
        axis.plot(t, s.eta[:, i], "C0", lw=1.0, label="actual")
        axis.set_ylabel(label)
        axis.grid(alpha=0.3)
    axes[0].legend(loc="best")
    axes[0].set_title(f"Pose tracking — {bag.name}")
    axes[-1].set_xlabel("time [s]")
    written.append(_save(fig, out_dir / "pose.png"))

    written.append(
        _two_panels(
            out_dir / "velocities.png",
            "Body velocities (base_link)",
            t,
            (s.nu[:, :3], ["u (surge)", "v (sway)", "w (heave)"], "linear [m/s]"),
            (s.nu[:, 3:], ["p (roll)", "q (pitch)", "r (yaw)"], "angular [rad/s]"),
        )
    )
    written.append(_two_panels(out_dir / "actuators.png", "Drive commands", tc,
                               (s.commands[:, :2], ["T_L", "T_R"], "thrust [N]"),
                               (s.commands[:, 2:], ["b_L", "b_R"], "ballast (up = lighter) [N]")))  # fmt: skip

    fig = plt.figure(figsize=(7, 6))
    axis = fig.add_subplot(projection="3d")
    axis.plot(*s.desired[:, :3].T, "k--", lw=1.5, label="desired")
    axis.plot(*s.eta[:, :3].T, "C0", lw=1.0, label="actual")
    axis.set_xlabel("x [m]")
    axis.set_ylabel("y [m]")
    axis.set_zlabel("z (up) [m]")
    axis.set_title("Path in odom")
    axis.legend(loc="best")
    written.append(_save(fig, out_dir / "path3d.png"))
    return written


Panel = tuple[np.ndarray, list[str], str]  # columns, their labels, the y-axis label


def _two_panels(path: Path, title: str, t: np.ndarray, top: Panel, bottom: Panel) -> Path:
    """Two stacked plots against time [s] sharing the x axis."""
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for axis, (columns, labels, ylabel) in zip(axes, (top, bottom), strict=True):
        for column, label in zip(columns.T, labels, strict=True):
            axis.plot(t, column, label=label)
        axis.set_ylabel(ylabel)
        axis.legend(loc="best")
        axis.grid(alpha=0.3)
    axes[0].set_title(title)
    axes[-1].set_xlabel("time [s]")
    return _save(fig, path)


def _save(fig: Figure, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
