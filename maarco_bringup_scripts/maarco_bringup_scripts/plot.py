"""`maarco plot`: PNG figures of a run from its bag, like the paper's Figs. 3-7: desired and actual
position and heading against time, body speeds, the four drive commands, and the 3-D path."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt
import numpy as np

from maarco_bringup_scripts.bag_reader import BagError, messages, stamp_s
from maarco_sim.model.kinematics import euler_from_quaternion

NAMESPACE = "/maarco"


def _series(bag: Path) -> dict[str, np.ndarray]:
    odom_t, eta, nu, track_t, desired, cmd_t, cmd = [], [], [], [], [], [], []
    for topic, _, msg in messages(bag, {f"{NAMESPACE}/odom", f"{NAMESPACE}/tracking", f"{NAMESPACE}/drive_cmd"}):
        if topic.endswith("/odom"):
            pose, twist = msg.pose.pose, msg.twist.twist
            q = [pose.orientation.w, pose.orientation.x, pose.orientation.y, pose.orientation.z]
            odom_t.append(stamp_s(msg.header))
            eta.append([pose.position.x, pose.position.y, pose.position.z, *euler_from_quaternion(q)])
            nu.append(
                [twist.linear.x, twist.linear.y, twist.linear.z, twist.angular.x, twist.angular.y, twist.angular.z]
            )
        elif topic.endswith("/tracking"):
            track_t.append(stamp_s(msg.header))
            desired.append(np.asarray(msg.desired_pose, dtype=float))
        else:
            cmd_t.append(stamp_s(msg.header))
            cmd.append([msg.thrust_left, msg.thrust_right, msg.ballast_left, msg.ballast_right])
    if not odom_t:
        raise BagError(f"{bag}: no {NAMESPACE}/odom messages to plot")
    return {
        "t": np.array(odom_t),
        "eta": np.array(eta),
        "nu": np.array(nu),
        "track_t": np.array(track_t),
        "desired": np.array(desired).reshape(-1, 6),
        "cmd_t": np.array(cmd_t),
        "cmd": np.array(cmd).reshape(-1, 4),
    }


def plot_bag(bag: Path, out_dir: Path) -> list[Path]:
    """Write the figures of the run in `bag` to out_dir; returns their paths."""
    s = _series(bag)
    out_dir.mkdir(parents=True, exist_ok=True)
    t0 = s["t"][0]
    t, td, tc = s["t"] - t0, s["track_t"] - t0, s["cmd_t"] - t0
    written = []

    fig, axes = plt.subplots(4, 1, figsize=(9, 9), sharex=True)
    for axis, (i, label) in zip(axes, [(0, "x [m]"), (1, "y [m]"), (2, "z [m]"), (5, "yaw ψ [rad]")], strict=True):
        axis.plot(td, s["desired"][:, i], "k--", lw=1.5, label="desired")
        axis.plot(t, s["eta"][:, i], "C0", lw=1.0, label="actual")
        axis.set_ylabel(label)
        axis.grid(alpha=0.3)
    axes[0].legend(loc="best")
    axes[0].set_title(f"Pose tracking — {bag.name}")
    axes[-1].set_xlabel("time [s]")
    written.append(_save(fig, out_dir / "pose.png"))

    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for i, name in enumerate(["u (surge)", "v (sway)", "w (heave)"]):
        axes[0].plot(t, s["nu"][:, i], label=name)
    for i, name in enumerate(["p (roll)", "q (pitch)", "r (yaw)"]):
        axes[1].plot(t, s["nu"][:, 3 + i], label=name)
    axes[0].set_ylabel("linear [m/s]")
    axes[1].set_ylabel("angular [rad/s]")
    axes[0].set_title("Body velocities (base_link)")
    for axis in axes:
        axis.legend(loc="best")
        axis.grid(alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    written.append(_save(fig, out_dir / "velocities.png"))

    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for i, name in enumerate(["T_L", "T_R"]):
        axes[0].plot(tc, s["cmd"][:, i], label=name)
    for i, name in enumerate(["b_L", "b_R"]):
        axes[1].plot(tc, s["cmd"][:, 2 + i], label=name)
    axes[0].set_ylabel("thrust [N]")
    axes[1].set_ylabel("ballast (up = lighter) [N]")
    axes[0].set_title("Drive commands")
    for axis in axes:
        axis.legend(loc="best")
        axis.grid(alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    written.append(_save(fig, out_dir / "actuators.png"))

    fig = plt.figure(figsize=(7, 6))
    axis = fig.add_subplot(projection="3d")
    axis.plot(*s["desired"][:, :3].T, "k--", lw=1.5, label="desired")
    axis.plot(*s["eta"][:, :3].T, "C0", lw=1.0, label="actual")
    axis.set_xlabel("x [m]")
    axis.set_ylabel("y [m]")
    axis.set_zlabel("z (up) [m]")
    axis.set_title("Path in odom")
    axis.legend(loc="best")
    written.append(_save(fig, out_dir / "path3d.png"))
    return written


def _save(fig: plt.Figure, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
