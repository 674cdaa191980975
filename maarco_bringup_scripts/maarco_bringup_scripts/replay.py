"""`maarco replay BAG`: a bag's recorded inputs through the model, open loop (maarco_twin.replay),
against its recorded state: the divergence per DOF, a figure, and optionally a bag with both.

The bag needs odometry and the drives' applied inputs (DriveState) or, failing that, the
controller's commands (DriveCommand) under the namespace given (default /maarco): a real vehicle's
bag with those types works. The model is sim_node's for the preset and params file given: the
paper's vehicle (presets default and paper). A bag that shows the real vehicle's effects (water in
the drums moving, the screws turning, a current) is replayed all the same, with a warning naming
them: the paper's model follows it only roughly.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

from maarco_bringup_scripts.bag_reader import drive_inputs, read_run
from maarco_bringup_scripts.bag_writer import BagWriter
from maarco_ros import names
from maarco_ros.names import absolute
from maarco_ros.parameter_table import node_values, read_sections
from maarco_ros.ros_time import seconds_to_ns, to_ros_time
from maarco_ros.wire import encode_odometry
from maarco_sim.model import VehicleModel
from maarco_sim.model.kinematics import quaternion_from_euler
from maarco_sim.parameters import SIM_NODE_PARAMETERS
from maarco_sim.sim_config import SimConfig
from maarco_twin.replay import DOF_NAMES, Divergence, Replayed, divergence, replay
from maarco_twin.scoring import RunSeries

REPLAY_ODOM = "replay/odom"  # the replayed trajectory in the output bag, beside the recorded odom


@dataclasses.dataclass(frozen=True)
class ReplayResult:
    run: RunSeries  # what the bag recorded
    replayed: Replayed
    divergence: Divergence
    inputs_topic: str
    warnings: tuple[str, ...] = ()  # what the paper's model leaves out of this bag


def sim_config(preset: str, params_file: Path | None) -> SimConfig:
    """sim_node's config for a preset and a params file (its sim_node keys)."""
    values = node_values(read_sections(params_file), SIM_NODE_PARAMETERS.node) if params_file is not None else {}
    known = {k: v for k, v in values.items() if k in SIM_NODE_PARAMETERS}
    return SimConfig.from_values({**known, "preset": preset})


def replay_bag(
    bag: Path,
    preset: str,
    params_file: Path | None,
    threshold: float,
    namespace: str = names.NAMESPACE,
    topics: dict[str, str] | None = None,
) -> ReplayResult:
    """Replay the bag (its topics under `namespace`, or as `topics` maps them: bag_reader.topic_remap);
    BagError when it lacks what a replay needs."""
    run = read_run(bag, namespace, topics)
    input_t, inputs, topic = drive_inputs(run, bag, namespace, topics)
    sim = sim_config(preset, params_file)
    replayed = replay(VehicleModel(sim.vehicle), run.odom_t, run.eta, run.nu, input_t, inputs, sim.integrator_dt)
    return ReplayResult(
        run, replayed, divergence(run.odom_t, run.eta, replayed, threshold), topic, real_vehicle_effects(run)
    )


def real_vehicle_effects(run: RunSeries) -> tuple[str, ...]:
    """What the bag shows of the real vehicle that the paper's model leaves out (none for a bag of
    the paper's model)."""
    effects = []
    if run.fills is not None and len(run.fills) and float(abs(run.fills - 0.5).max()) > 1e-9:
        effects.append("water in the drums (the fills change)")
    if run.rotation_rates is not None and len(run.rotation_rates) and float(abs(run.rotation_rates).max()) > 0.0:
        effects.append("screw drives (they turn)")
    if run.current is not None and len(run.current) and float(abs(run.current).max()) > 0.0:
        effects.append("a water current")
    if not effects:
        return ()
    return (
        f"the bag shows the real vehicle's {', '.join(effects)}, which the paper's model that replay "
        "uses leaves out: expect it to depart",
    )


def write_bag(out: Path, result: ReplayResult, namespace: str = names.NAMESPACE) -> None:
    """A bag with the recorded odometry and the replayed one (REPLAY_ODOM)."""
    run = result.run
    writer = BagWriter(out)
    try:
        for topic in (absolute(names.ODOM, namespace), absolute(REPLAY_ODOM, namespace)):
            writer.add_topic(topic, "nav_msgs/msg/Odometry")
        for topic, times, eta, nu in (
            (absolute(names.ODOM, namespace), run.odom_t, run.eta, run.nu),
            (absolute(REPLAY_ODOM, namespace), result.replayed.times, result.replayed.eta, result.replayed.nu),
        ):
            for t, pose, twist in zip(times, eta, nu, strict=True):
                w, x, y, z = quaternion_from_euler(*pose[3:]).tolist()
                stamp_ns = seconds_to_ns(float(t))
                data = encode_odometry(
                    to_ros_time(stamp_ns),
                    names.WORLD_FRAME,
                    names.BODY_FRAME,
                    pose[:3].tolist(),
                    (x, y, z, w),
                    twist.tolist(),
                )
                writer.write(topic, stamp_ns, data)
    finally:
        writer.close()


def plot(path: Path, bag: Path, result: ReplayResult) -> None:
    """Recorded against replayed for every DOF, one PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    run = result.run
    t = run.odom_t - run.odom_t[0]
    fig, axes = plt.subplots(3, 2, figsize=(11, 8), sharex=True)
    units = ("m", "m", "m", "rad", "rad", "rad")
    for i, (axis, name) in enumerate(zip(axes.T.flat, DOF_NAMES, strict=True)):
        axis.plot(t, run.eta[:, i], "C0", lw=1.0, label="recorded")
        axis.plot(t, result.replayed.eta[:, i], "C1", lw=1.0, ls="--", label="replayed")
        axis.set_ylabel(f"{name} [{units[i]}]")
        axis.grid(True, alpha=0.3)
    axes[0, 0].legend(loc="best")
    for axis in axes[-1]:
        axis.set_xlabel("time [s]")
    d = result.divergence
    when = f", off by {d.threshold:g} m from t = {d.diverged_at:.1f} s" if d.diverged_at is not None else ""
    fig.suptitle(f"{bag.name}: recorded and replayed open loop (position max {d.position_max:.2e} m{when})")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def summary(result: ReplayResult) -> dict[str, Any]:
    d = result.divergence
    return {
        "inputs": result.inputs_topic,
        "duration_s": d.duration,
        "position_rms_m": d.position_rms,
        "position_max_m": d.position_max,
        "diverged_at_s": d.diverged_at,
        "threshold_m": d.threshold,
        "rms": d.rms,
        "max": d.max,
    }


def format_summary(bag: Path, result: ReplayResult) -> str:
    d = result.divergence
    lines = [f"replay of {bag} ({d.duration:.2f} s, inputs from {result.inputs_topic})"]
    lines += [f"  {name:<6} RMS {d.rms[name]:.3e}  max {d.max[name]:.3e}  [{'m' if i < 3 else 'rad'}]"
              for i, name in enumerate(DOF_NAMES)]  # fmt: skip
    when = f"from t = {d.diverged_at:.2f} s" if d.diverged_at is not None else "never"
    lines.append(f"  position RMS {d.position_rms:.3e} m, max {d.position_max:.3e} m; off by {d.threshold:g} m: {when}")
    return "\n".join(lines)
