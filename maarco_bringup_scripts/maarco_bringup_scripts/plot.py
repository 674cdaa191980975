"""`maarco plot`: PNG figures of a run from its bag, like the paper's Figs. 3-7 and what they leave
out: the pose (with roll and pitch), the tracking errors on their own scale, world-frame velocities
against the desired ones, each drive commanded against applied with its limits, and the 3-D path
with equal axes. Every figure names the run.

`figures(series, ...)` builds them (the tests inspect them); `plot_bag` writes them. With `--serve`,
this module is a child process that imports matplotlib at once and then plots the bag it is sent on
stdin (`maarco run` starts it with the run, so the figures cost no import time afterwards).
"""

from __future__ import annotations

import json
import math
import os
import pickle
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from maarco_sim.model import VehicleModel, VehicleParams
from maarco_sim.model.terrain import Medium
from maarco_twin.scoring import DRIVES, Envelope, RunSeries

DPI = 110
DESIRED = {"color": "k", "ls": "--", "lw": 1.2}
LIMIT: dict[str, Any] = {"color": "C3", "ls": ":", "lw": 1.2}
FAULT: dict[str, Any] = {"color": "C3", "ls": "--", "lw": 1.0, "alpha": 0.8}
SURFACE: dict[str, Any] = {"color": "C9", "ls": "-", "lw": 2.0, "alpha": 0.6}
POSE_SPAN = 1e-3  # [m, rad]: a pose plot spans at least this about its data
ERROR_SPAN = 1e-9  # [m, rad]: an error plot at least this (round-off stays flat)
ENVELOPE_SHOWN = 0.1  # the envelope is drawn when the errors reach this share of it
Limits = tuple[float, float]  # (thrust_max, ballast_max) [N]


def default_limits(params: VehicleParams | None = None) -> Limits:
    """The drives' limits of a parameter set (default: the default preset)."""
    coefficients = VehicleModel(params or VehicleParams()).coeff
    return coefficients.thrust_max, coefficients.ballast_max


def plot_bag(bag: Path, out_dir: Path, limits: Limits | None = None, surface_z: float | None = None) -> list[Path]:
    """Write the figures of the run in `bag` to out_dir; returns their paths. `surface_z` [m]: the
    water surface in odom, drawn on the depth plots (None: the run had no surface)."""
    from maarco_bringup_scripts.bag_reader import read_run  # (rosbags: not in `serve`, given the series)

    return plot_series(read_run(bag), bag.name, out_dir, limits, surface_z)


def plot_series(
    series: RunSeries, run: str, out_dir: Path, limits: Limits | None = None, surface_z: float | None = None
) -> list[Path]:
    """plot_bag's figures of a run's series, already read. Rendering the PNGs is most of the time,
    so a forked child renders every other figure (on Linux)."""
    built = figures(series, run, limits or default_limits(), surface_z)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = {name: out_dir / f"{name}.png" for name in built}
    names = list(built)
    child = os.fork() if hasattr(os, "fork") and len(names) > 1 else -1
    if child == 0:  # the forked child: its share, then exit at once (no cleanup of the parent's state)
        try:
            for name in names[1::2]:
                built[name].savefig(paths[name], dpi=DPI)
        finally:
            os._exit(0)
    for name in names[::2] if child > 0 else names:
        built[name].savefig(paths[name], dpi=DPI)
    if child > 0:
        os.waitpid(child, 0)
    for fig in built.values():
        plt.close(fig)
    missing = [str(path) for path in paths.values() if not path.is_file()]
    if missing:
        raise RuntimeError(f"figures not written: {', '.join(missing)}")
    return list(paths.values())


def figures(
    s: RunSeries, run: str, limits: Limits, surface_z: float | None = None, envelope: Envelope | None = None
) -> dict[str, Figure]:
    """The run's figures by name: pose, errors (not for an open-loop run), velocities, drives,
    environment (when the run had any of the real vehicle's effects on: docs/realism.md), path3d.
    Every time axis marks the drive faults (dashed red); the depth plots the water surface."""
    t0 = s.odom_t[0]
    t, tt, tc, tds = s.odom_t - t0, s.tracking_t - t0, s.command_t - t0, s.drive_t - t0
    faults = s.fault_times() - t0
    envelope = envelope or Envelope()
    built = {}

    fig, axes = plt.subplots(3, 2, figsize=(11, 8), sharex=True)
    labels = ("x [m]", "y [m]", "z (up) [m]", "roll φ [rad]", "pitch θ [rad]", "yaw ψ [rad]")
    for i, (axis, label) in enumerate(zip(axes.T.flat, labels, strict=True)):  # x, y, z left; angles right
        if not s.open_loop:  # (open loop, the "desired" pose is the vehicle's own)
            axis.plot(tt, s.desired[:, i], **DESIRED, label="desired")
        axis.plot(t, s.eta[:, i], "C0", lw=1.0, label="actual")
        if i == 2 and surface_z is not None:
            axis.axhline(surface_z, **SURFACE, label="water surface")
        _at_least(axis, s.eta[:, i] if s.open_loop else np.concatenate([s.eta[:, i], s.desired[:, i]]), POSE_SPAN)
        _finish(axis, label, faults)
    axes[0, 0].legend(loc="best")
    what = " (open loop)" if s.open_loop else ", desired and actual"
    built["pose"] = _titled(fig, axes, run, f"pose in odom{what}")

    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    position_error = np.linalg.norm(s.pose_error[:, :3], axis=1)
    axes[0].plot(tt, position_error, "C0", label="|p - p_d|")
    _envelope(axes[0], position_error, envelope.max_position_error_m, "m")
    _at_least(axes[0], position_error, ERROR_SPAN)
    _finish(axes[0], "position error [m]", faults)
    for i, axis_name in enumerate("xyz"):
        axes[1].plot(tt, s.pose_error[:, i], f"C{i}", label=f"e_{axis_name}")
    _at_least(axes[1], s.pose_error[:, :3].ravel(), ERROR_SPAN)
    _finish(axes[1], "per axis [m]", faults)
    for i, angle in ((3, "roll"), (4, "pitch"), (5, "heading")):
        axes[2].plot(tt, s.pose_error[:, i], f"C{i - 3}", label=f"e_{angle}")
    _envelope(axes[2], s.pose_error[:, 5], envelope.max_heading_error_rad, "rad", "heading ")
    _at_least(axes[2], s.pose_error[:, 3:].ravel(), ERROR_SPAN)
    _finish(axes[2], "attitude errors [rad]", faults)
    if s.open_loop:  # an input schedule: nothing was tracked, the errors are zero by construction
        plt.close(fig)
    else:
        built["errors"] = _titled(fig, axes, run, "tracking errors (the controller's e = η − η_d)")

    world = _world_rates(s.eta, s.nu)
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    for i, name in enumerate(("ẋ", "ẏ", "ż")):
        axes[0].plot(t, world[:, i], f"C{i}", lw=1.0, label=name)
        if not s.open_loop:
            axes[0].plot(tt, s.desired_velocity[:, i], color=f"C{i}", ls="--", lw=1.2, label=f"{name} desired")
    _finish(axes[0], "world linear [m/s]", faults)
    for i, name in zip((3, 4, 5), ("φ̇", "θ̇", "ψ̇"), strict=True):
        axes[1].plot(t, world[:, i], f"C{i - 3}", lw=1.0, label=name)
        if not s.open_loop:
            axes[1].plot(tt, s.desired_velocity[:, i], color=f"C{i - 3}", ls="--", lw=1.2, label=f"{name} desired")
    _finish(axes[1], "Euler rates [rad/s]", faults)
    for i, name in enumerate(("u (surge)", "v (sway)", "w (heave)")):
        axes[2].plot(t, s.nu[:, i], f"C{i}", lw=1.0, label=name)
    _finish(axes[2], "body base_link [m/s]", faults)
    built["velocities"] = _titled(fig, axes, run, "velocities, actual (solid) and desired (dashed)")

    thrust_max, ballast_max = limits
    mass = s.mass_state is not None and s.mass_t is not None  # the sliding mass ran: a panel of its own
    fig, axes = plt.subplots(5 if mass else 4, 1, figsize=(9, 11 if mass else 9), sharex=True)
    for i, (axis, name) in enumerate(zip(axes, DRIVES, strict=False)):
        limit = thrust_max if i < 2 else ballast_max
        axis.plot(tc, s.commands[:, i], "C0", lw=1.0, label=f"{name} commanded")
        axis.plot(tds, s.applied[:, i], "C1", lw=1.0, ls="-.", label=f"{name} applied")
        axis.axhline(limit, **LIMIT, label=f"±{limit:.3g} N limit")
        axis.axhline(-limit, **LIMIT)
        # symlog, linear within a thousandth of the limit: small commands and the limits both readable
        axis.set_yscale("symlog", linthresh=10.0 ** math.floor(math.log10(limit) - 3))
        _finish(axis, f"{'thrust' if i < 2 else 'ballast (up)'} [N]", faults)
    if mass:
        assert s.mass_state is not None and s.mass_t is not None
        if s.mass_command is not None and len(s.mass_command):
            axes[4].plot(tt, s.mass_command * 100.0, "C0", lw=1.0, label="set-point")
        axes[4].plot(s.mass_t - t0, s.mass_state[:, 0] * 100.0, "C1", lw=1.0, ls="-.", label="position")
        _finish(axes[4], "sliding mass, body x [cm]", faults)
    title = "drives: commanded by the controller, applied by the simulator (symlog)"
    built["drives"] = _titled(fig, axes, run, title + (", and the sliding mass" if mass else ""))

    if s.current is not None:  # the simulator ran the real vehicle's model (it records the current then)
        built["environment"] = _environment(s, run, t0, faults)
    if s.ground is not None:  # the run touched the ground (a world)
        built["ground"] = _ground(s, run, t0, faults)

    fig = plt.figure(figsize=(8, 7))
    axis3d = fig.add_subplot(projection="3d")
    axis3d.plot(*s.desired[:, :3].T, **DESIRED, label="desired")
    axis3d.plot(*s.eta[:, :3].T, "C0", lw=1.0, label="actual")
    axis3d.scatter(*s.eta[0, :3], color="C2", marker="o", s=40, label="start")
    axis3d.scatter(*s.eta[-1, :3], color="C3", marker="X", s=50, label="end")
    _equal_axes(axis3d, np.vstack([s.desired[:, :3], s.eta[:, :3]]))
    axis3d.set_xlabel("x [m]")
    axis3d.set_ylabel("y [m]")
    axis3d.set_zlabel("z (up) [m]")
    axis3d.legend(loc="best")
    fig.suptitle(f"{run}: path in odom (equal axes)")
    fig.subplots_adjust(left=0.02, right=0.95, bottom=0.05, top=0.93)
    built["path3d"] = fig
    return built


def _environment(s: RunSeries, run: str, t0: float, faults: np.ndarray) -> Figure:
    """The real vehicle's state (docs/realism.md): the water current, the drums' fills, the screws."""
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    if s.current is not None and s.current_t is not None:
        for i, name in enumerate("xyz"):
            axes[0].plot(s.current_t - t0, s.current[:, i], f"C{i}", lw=1.0, label=f"v_c,{name}")
    _finish(axes[0], "current in odom [m/s]", faults)
    if s.fills is not None:
        for i, side in enumerate(("left", "right")):
            axes[1].plot(s.drive_t - t0, s.fills[:, i], f"C{i}", lw=1.0, label=f"{side} drum")
        axes[1].axhline(0.5, **LIMIT, label="neutral")
        axes[1].set_ylim(-0.05, 1.05)
    _finish(axes[1], "fill [-]", faults)
    if s.rotation_rates is not None:
        for i, side in enumerate(("left", "right")):
            axes[2].plot(s.drive_t - t0, s.rotation_rates[:, i], f"C{i}", lw=1.0, label=f"{side} screw")
    _finish(axes[2], "screw rate [rev/s]", faults)
    return _titled(fig, axes, run, "environment and drives: the water current, the drums' fills, the screws")


SLIP_RATE_MIN = 0.2  # [rev/s]: a screw's slip is drawn where it turns at least this fast
MEDIUM_NAMES = {0: "water", 1: "surface", 2: "ground", 3: "ice", 4: "under ice", 5: "air"}
LAND_MODE_STYLE = {0: ("C2", "water law"), 1: ("C0", "land law: steer"), 2: ("C1", "land law: crab")}


def _ground(s: RunSeries, run: str, t0: float, faults: np.ndarray) -> Figure:
    """On the ground: the path seen from above (coloured by the controller's law), each drive's
    load, sinkage and slip, and the screws' rates with the medium the simulator reported."""
    assert s.ground is not None
    g, td = s.ground, s.drive_t - t0
    fig = plt.figure(figsize=(13, 9))
    grid = fig.add_gridspec(4, 2, width_ratios=(1.0, 1.1))
    top = fig.add_subplot(grid[:, 0])
    if not s.open_loop:
        top.plot(s.desired[:, 0], s.desired[:, 1], "k--", lw=1.2, label="desired")
    modes = s.land[:, 0].astype(int) if s.land is not None else np.zeros(len(s.tracking_t), dtype=int)
    position = np.array([np.interp(s.tracking_t, s.odom_t, s.eta[:, i]) for i in (0, 1)]).T
    for mode, (colour, label) in LAND_MODE_STYLE.items():
        shown = np.where(modes == mode, position[:, 1], np.nan)  # gaps where another law drove
        if np.count_nonzero(modes == mode) > 1:
            top.plot(position[:, 0], shown, colour, lw=1.6, label=label)
    top.scatter(s.eta[0, 0], s.eta[0, 1], color="C2", marker="o", s=40, label="start", zorder=3)
    top.scatter(s.eta[-1, 0], s.eta[-1, 1], color="C3", marker="X", s=50, label="end", zorder=3)
    top.set_aspect("equal", adjustable="datalim")
    top.set_xlabel("x [m]")
    top.set_ylabel("y [m]")
    top.grid(True, alpha=0.3)
    top.legend(loc="best", fontsize="small")
    top.set_title("path from above (odom)", fontsize="medium")
    axes = [fig.add_subplot(grid[k, 1]) for k in range(4)]
    for k in range(1, 4):
        axes[k].sharex(axes[0])
    for i, side in enumerate(("left", "right")):
        axes[0].plot(td, g[:, 2 + i], f"C{i}", lw=1.0, label=f"{side} drive")
        axes[1].plot(td, g[:, 4 + i] * 1e3, f"C{i}", lw=1.0, label=f"{side} drive")
        turning = np.abs(s.rotation_rates[:, i]) > SLIP_RATE_MIN if s.rotation_rates is not None else g[:, i] > 0
        slip = np.where((g[:, i] > 0) & turning, g[:, 6 + i], np.nan)  # (undefined for a screw at rest)
        axes[2].plot(td, slip, f"C{i}", lw=1.0, label=f"{side} drive")
    axes[0].plot(td, g[:, 8], "C2", lw=1.0, label="belly")
    _finish(axes[0], "load [N]", faults)
    _finish(axes[1], "sinkage [mm]", faults)
    if s.land is not None:
        axes[2].plot(s.tracking_t - t0, s.land[:, 4], "k", lw=1.0, ls="--", label="land law's estimate")
    axes[2].set_ylim(-1.0, 1.0)
    _finish(axes[2], "slip across the blades [-]", faults)
    if s.rotation_rates is not None:
        for i, side in enumerate(("left", "right")):
            axes[3].plot(td, s.rotation_rates[:, i], f"C{i}", lw=1.0, label=f"{side} measured")
    if s.land is not None:
        on_land = s.land[:, 0] > 0
        for i, side in enumerate(("left", "right")):
            commanded = np.where(on_land, s.land[:, 2 + i], np.nan)
            axes[3].plot(s.tracking_t - t0, commanded, f"C{i}", lw=1.0, ls="--", label=f"{side} commanded")
    medium = g[:, 9].astype(int)
    changes = np.flatnonzero(np.diff(medium)) + 1
    span = td[-1] - td[0] if len(td) > 1 else 1.0
    for start, end in zip(np.r_[0, changes], np.r_[changes, len(medium)], strict=True):
        if medium[start] in (Medium.GROUND, Medium.ICE, Medium.UNDER_ICE):
            axes[3].axvspan(td[start], td[end - 1], color="0.9", zorder=0)
        if td[end - 1] - td[start] > 0.05 * span:  # named where it lasts long enough to read
            name = MEDIUM_NAMES.get(int(medium[start]), "?")
            axes[3].text(td[start], 0.03, f" {name}", fontsize="small", transform=axes[3].get_xaxis_transform())
    _finish(axes[3], "screw rates [rev/s]", faults)
    axes[3].set_xlabel("time [s]")
    fig.suptitle(f"{run}: on the ground (shaded: the simulator's medium is ground, ice or under ice)")
    fig.tight_layout()
    return fig


def _world_rates(eta: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """eta_dot = J(eta) nu per sample (paper eq. 2): world linear velocity and Euler-angle rates."""
    phi, theta, psi = eta[:, 3], eta[:, 4], eta[:, 5]
    u, v, w, p, q, r = nu.T
    cf, sf, ct, st, cp, sp = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi)
    x_dot = cp * ct * u + (-sp * cf + cp * st * sf) * v + (sp * sf + cp * cf * st) * w
    y_dot = sp * ct * u + (cp * cf + sf * st * sp) * v + (-cp * sf + st * sp * cf) * w
    z_dot = -st * u + ct * sf * v + ct * cf * w
    with np.errstate(divide="ignore", invalid="ignore"):
        rates = (p + sf * st / ct * q + cf * st / ct * r, cf * q - sf * r, (sf * q + cf * r) / ct)
    return np.column_stack([x_dot, y_dot, z_dot, *rates])


def _equal_axes(axis: Axes, points: np.ndarray) -> None:
    """The same scale on x, y and z, so that straight moves look straight."""
    centre = (points.max(axis=0) + points.min(axis=0)) / 2
    half = max(float((points.max(axis=0) - points.min(axis=0)).max()) / 2, 0.05)
    axis.set_xlim(centre[0] - half, centre[0] + half)
    axis.set_ylim(centre[1] - half, centre[1] + half)
    axis.set_zlim(centre[2] - half, centre[2] + half)  # type: ignore[attr-defined]
    axis.set_box_aspect((1, 1, 1))  # type: ignore[arg-type]


def _at_least(axis: Axes, values: np.ndarray, span: float) -> None:
    """A y range of at least `span` about the data: a curve that moves less (round-off, 1e-16)
    is drawn flat, not autoscaled into a full-height curve that looks like motion."""
    finite = values[np.isfinite(values)]
    if finite.size and float(finite.max() - finite.min()) < span:
        middle = 0.5 * float(finite.max() + finite.min())
        axis.set_ylim(middle - span, middle + span)


def _envelope(axis: Axes, values: np.ndarray, limit: float, unit: str, what: str = "") -> None:
    """The divergence envelope (scoring.Envelope): drawn where the errors come near it, else noted."""
    peak = float(np.nanmax(np.abs(values))) if values.size else 0.0
    if peak >= ENVELOPE_SHOWN * limit:
        axis.axhline(limit, **LIMIT, label=f"{what}envelope {limit:g} {unit}")
        if values.min() < 0:
            axis.axhline(-limit, **LIMIT)
    else:
        axis.text(
            0.99,
            0.95,
            f"{what}envelope {limit:g} {unit} (off scale)",
            transform=axis.transAxes,
            ha="right",
            va="top",
            fontsize="small",
            color=LIMIT["color"],
        )


def _mark_faults(axes: Iterable[Axes], times: np.ndarray) -> None:
    """A dashed red line at each time [s] the drives' faults changed."""
    for axis in axes:
        for k, when in enumerate(times):
            axis.axvline(float(when), **FAULT, label="drive fault" if k == 0 else None)


def _finish(axis: Axes, ylabel: str, faults: np.ndarray | None = None) -> None:
    """Label, grid, the drive faults' times (if any) and the legend."""
    if faults is not None:
        _mark_faults([axis], faults)
    axis.set_ylabel(ylabel)
    axis.grid(alpha=0.3)
    axis.legend(loc="best", fontsize="small")


def _titled(fig: Figure, axes: np.ndarray, run: str, title: str) -> Figure:
    for axis in axes[-1:] if axes.ndim == 1 else axes[-1]:  # the bottom row
        axis.set_xlabel("time [s]")
    fig.suptitle(f"{run}: {title}")
    # A fixed layout: tight_layout measures every text and costs more than drawing the figure.
    fig.subplots_adjust(
        left=0.12 if axes.ndim == 1 else 0.09, right=0.98, bottom=0.07, top=0.93, wspace=0.25, hspace=0.12
    )
    fig.align_ylabels()
    return fig


def serve() -> int:
    """Child-process mode (figure_worker.FigureWorker): read one pickled request {series, run, out,
    limits, surface_z} from stdin, plot, and write the paths (or an error) as one JSON line to
    stdout."""
    try:
        request = pickle.load(sys.stdin.buffer)
    except EOFError:
        return 0  # the run failed: nothing to plot
    try:
        thrust_max, ballast_max = request["limits"]
        paths = plot_series(
            request["series"], request["run"], Path(request["out"]), (thrust_max, ballast_max), request["surface_z"]
        )
    except Exception as error:  # reported by the parent as a one-line error
        print(json.dumps({"error": f"{type(error).__name__}: {error}"}), flush=True)
        return 1
    print(json.dumps({"paths": [str(p) for p in paths]}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(serve() if sys.argv[1:] == ["--serve"] else 2)
