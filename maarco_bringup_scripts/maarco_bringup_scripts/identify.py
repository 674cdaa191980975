"""`maarco identify BAG [BAG ...] --fit NAMES --out FILE.yaml`: the model's coefficients from bags
(maarco_twin.identification), written as a params file that `maarco run --params` reads.

Sources: `odom` (ground-truth odometry, the twin's), or `sensors`: the IMU's orientation and rates,
the depth and the DVL's velocity, each at its own stamps, moved to base_link with the mounts of
the bag's /tf_static (the gyro's bias is fitted). The inputs are the drives' applied values
(DriveState), or the commands (DriveCommand) when that is all a bag has.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from maarco_bringup_scripts.bag_reader import BagError, drive_inputs, open_bag, read_run, topic_remap
from maarco_bringup_scripts.typestore import typestore
from maarco_ros import names
from maarco_ros.names import absolute
from maarco_ros.parameter_table import dump_params_file
from maarco_ros.wire import LAYOUTS, WireError, decode_fields
from maarco_sim.model.kinematics import euler_from_quaternion, quaternion_from_euler, rotation_from_quaternion
from maarco_sim.model.params import OVERRIDE_PREFIX, PARAMETER_NAMES
from maarco_sim.sim_config import SimConfig
from maarco_twin.identification import CHANNELS, Identification, Recording, Settings, identify

SOURCES = ("odom", "sensors")
SENSOR_STREAMS = {"imu": names.IMU, "depth": names.DEPTH, "dvl": names.DVL}


def recording_from_odometry(
    bag: Path, namespace: str = names.NAMESPACE, topics: dict[str, str] | None = None
) -> Recording:
    """The bag's odometry (ground truth in the twin's bags) and applied inputs (topics as in read_run)."""
    run = read_run(bag, namespace, topics)
    input_t, inputs, _ = drive_inputs(run, bag, namespace, topics)
    return Recording.from_states(bag.name, run.odom_t, run.eta, run.nu, input_t, inputs)


def _messages(bag: Path, topics: dict[str, str]) -> dict[str, list[dict[str, Any]]]:
    """The decoded fields of each wanted topic's messages (by key), and /tf_static's transforms."""
    out: dict[str, list[dict[str, Any]]] = {key: [] for key in [*topics, "tf_static"]}
    by_topic = {topic: key for key, topic in topics.items()}
    reader = open_bag(bag)
    try:
        wanted = [c for c in reader.connections if c.topic in by_topic or c.topic == names.TF_STATIC]
        store = typestore()
        for connection, _, raw in reader.messages(connections=wanted) if wanted else ():
            if connection.topic == names.TF_STATIC:
                out["tf_static"] += _transforms(store.deserialize_cdr(raw, connection.msgtype))
            elif connection.msgtype in LAYOUTS:
                out[by_topic[connection.topic]].append(decode_fields(connection.msgtype, raw))
    except WireError as error:
        raise BagError(f"{bag}: a malformed message ({error})") from None
    finally:
        reader.close()
    return out


def _transforms(message: Any) -> list[dict[str, Any]]:
    return [
        {
            "parent": t.header.frame_id,
            "child": t.child_frame_id,
            "translation": np.array([t.transform.translation.x, t.transform.translation.y, t.transform.translation.z]),
            "rotation": np.array(
                [t.transform.rotation.w, t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z]
            ),
        }
        for t in message.transforms
    ]


def _mount(transforms: list[dict[str, Any]], frame: str) -> tuple[np.ndarray, np.ndarray]:
    """(translation [m], rotation matrix) of `frame` in base_link from /tf_static (identity without)."""
    for t in transforms:
        if t["child"] == frame and t["parent"] == names.BODY_FRAME:
            return t["translation"], np.array(rotation_from_quaternion(t["rotation"].tolist()))
    return np.zeros(3), np.eye(3)


def _stamp(fields: dict[str, Any]) -> float:
    return float(fields["header.stamp.sec"] + fields["header.stamp.nanosec"] * 1e-9)


def recording_from_sensors(
    bag: Path, namespace: str = names.NAMESPACE, topics: dict[str, str] | None = None
) -> Recording:
    """The bag's IMU, depth and DVL, moved to base_link, and its applied inputs (topics as in
    read_run: the sensors' under `namespace`, or `topics` maps them by their sensor names imu,
    depth, dvl)."""
    run = read_run(bag, namespace, topics)
    input_t, inputs, _ = drive_inputs(run, bag, namespace, topics)
    streams = {key: (topics or {}).get(key, absolute(topic, namespace)) for key, topic in SENSOR_STREAMS.items()}
    messages = _messages(bag, streams)
    missing = [streams[key] for key in SENSOR_STREAMS if not messages[key]]
    if missing:
        raise BagError(f"{bag}: no {', '.join(missing)} messages: the sensors source needs the IMU, depth and DVL")
    _, imu_rotation = _mount(messages["tf_static"], "imu_link")
    dvl_offset, dvl_rotation = _mount(messages["tf_static"], "dvl_link")
    imu_t = np.array([_stamp(f) for f in messages["imu"]])
    imu_q = [[f["orientation.w"], f["orientation.x"], f["orientation.y"], f["orientation.z"]] for f in messages["imu"]]
    # base_link's attitude: R_world_body = R_world_imu R_body_imu^T; the rates in body axes: R_body_imu w.
    attitudes = np.array(
        [
            euler_from_quaternion(_matrix_quaternion(np.array(rotation_from_quaternion(q)) @ imu_rotation.T))
            for q in imu_q
        ]
    )
    rates = (
        np.array([[f["angular_velocity.x"], f["angular_velocity.y"], f["angular_velocity.z"]] for f in messages["imu"]])
        @ imu_rotation.T
    )
    depth_t = np.array([_stamp(f) for f in messages["depth"]])
    depth_z = np.array([f["pose.pose.position.z"] for f in messages["depth"]])
    dvl_t = np.array([_stamp(f) for f in messages["dvl"]])
    dvl_v = (
        np.array(
            [[f["twist.twist.linear.x"], f["twist.twist.linear.y"], f["twist.twist.linear.z"]] for f in messages["dvl"]]
        )
        @ dvl_rotation.T
    )
    omega = np.column_stack([np.interp(dvl_t, imu_t, rates[:, i]) for i in range(3)])
    body_v = dvl_v - np.cross(omega, dvl_offset)  # the mount's velocity, moved to the origin
    channels = {"z": (depth_t, depth_z)}
    channels |= {c: (imu_t, attitudes[:, i]) for i, c in enumerate(("roll", "pitch", "yaw"))}
    channels |= {c: (imu_t, rates[:, i]) for i, c in enumerate(("p", "q", "r"))}
    channels |= {c: (dvl_t, body_v[:, i]) for i, c in enumerate(("u", "v", "w"))}
    return Recording(bag.name, input_t, inputs[1:], channels, gyro_bias=True)


def _matrix_quaternion(rotation: np.ndarray) -> list[float]:
    """[w, x, y, z] of a rotation matrix (through its ZYX Euler angles)."""
    phi = math.atan2(rotation[2, 1], rotation[2, 2])
    theta = math.asin(max(-1.0, min(1.0, -rotation[2, 0])))
    psi = math.atan2(rotation[1, 0], rotation[0, 0])
    return [float(v) for v in quaternion_from_euler(phi, theta, psi)]


def with_noise(recording: Recording, sigmas: dict[str, float], seed: int) -> Recording:
    """The recording with white noise of the given sigma [channel units] on each channel."""
    rng = np.random.default_rng(seed)
    channels = {
        c: (t, v + rng.normal(0.0, sigmas.get(c, 0.0), size=v.shape)) for c, (t, v) in recording.channels.items()
    }
    return Recording(recording.name, recording.grid, recording.inputs, channels, recording.gyro_bias)


def sensor_noise_sigmas(sim: SimConfig) -> dict[str, float]:
    """Per channel, the sigma of the twin's sensor noise model (sim_node's figures): the depth's
    from the pressure's, the attitude's from the IMU's orientation, the rates' from the gyro's
    density at the IMU's rate, the velocity's from the DVL's (x, y as the depth's)."""
    depth = sim.pressure_sigma / (sim.vehicle.rho * sim.vehicle.g)
    gyro = sim.gyro_noise_density * math.sqrt(sim.imu_rate)
    attitude, velocity = sim.orientation_sigma, sim.dvl_sigma
    return {
        "x": depth,
        "y": depth,
        "z": depth,
        "roll": attitude,
        "pitch": attitude,
        "yaw": attitude,
        "u": velocity,
        "v": velocity,
        "w": velocity,
        "p": gyro,
        "q": gyro,
        "r": gyro,
    }


def params_document(result: Identification, user_values: dict[str, Any]) -> dict[str, Any]:
    """The params file: the vehicle keys the user's own file set (and the preset), with the
    estimates (the coefficients nested), for both nodes."""
    vehicle = PARAMETER_NAMES | {"preset"}
    values = {k: v for k, v in user_values.items() if (k in vehicle or k.startswith(OVERRIDE_PREFIX)) and v is not None}
    fitted = result.params.as_mapping()
    for name in result.names:
        if name == "z_b":
            values["z_b"] = fitted["z_b"]
        elif name.startswith(("thrust_gain", "ballast_gain")):
            key = name.rsplit("_", 1)[0]
            values[key] = list(fitted[key])
        else:
            values[OVERRIDE_PREFIX + name] = fitted[OVERRIDE_PREFIX + name]
    nested: dict[str, Any] = {
        k: list(v) if isinstance(v, tuple) else v for k, v in values.items() if not k.startswith(OVERRIDE_PREFIX)
    }
    overrides = {k.removeprefix(OVERRIDE_PREFIX): v for k, v in values.items() if k.startswith(OVERRIDE_PREFIX)}
    if overrides:
        nested["coefficients"] = overrides
    return {"/**": {"ros__parameters": nested}}


def write_params(path: Path, result: Identification, user_values: dict[str, Any], sources: list[str]) -> None:
    header = [
        f"# maarco identify: {', '.join(result.names)} from {', '.join(sources)}",
        "# estimate +- one standard error:",
    ]
    header += [f"#   {n:<12} {result.estimates[n]: .6g} +- {result.std_errors[n]:.2g}" for n in result.names]
    header += [f"# WARNING: {w}" for w in result.warnings]
    path.write_text("\n".join(header) + "\n" + dump_params_file(params_document(result, user_values)))


def summary(result: Identification, sources: list[str], elapsed: float) -> dict[str, Any]:
    return {
        "bags": sources,
        "fitted": list(result.names),
        "initial": result.initial,
        "equation_error": result.equation_error,
        "estimates": result.estimates,
        "std_errors": result.std_errors,
        "correlation": np.nan_to_num(result.correlation).tolist(),
        "condition_number": result.condition_number,
        "residual_rms": {c: {"base": a, "fitted": b} for c, (a, b) in result.residual_rms.items()},
        "nuisance": result.nuisance,
        "warnings": result.warnings,
        "evaluations": result.evaluations,
        "elapsed_s": elapsed,
    }


def format_result(result: Identification, elapsed: float) -> str:
    lines = [f"identified {len(result.names)} coefficients in {elapsed:.1f} s ({result.evaluations} residual "
             f"evaluations); condition number {result.condition_number:.3g}",
             f"  {'name':<12}{'start':>12}{'equation err.':>15}{'estimate':>13}{'std error':>11}"]  # fmt: skip
    for n in result.names:
        lines.append(f"  {n:<12}{result.initial[n]:>12.5g}{result.equation_error[n]:>15.5g}"
                     f"{result.estimates[n]:>13.5g}{result.std_errors[n]:>11.2g}")  # fmt: skip
    if len(result.names) > 1:
        lines.append("  correlation " + "  ".join(f"{n[:7]:>7}" for n in result.names))
        for n, row in zip(result.names, result.correlation, strict=True):
            lines.append(f"  {n[:11]:<11} " + "  ".join(f"{v:>7.3f}" for v in row))
    lines.append("  residual RMS (base -> fitted): " + ", ".join(
        f"{c} {a:.2g}->{b:.2g}" for c, (a, b) in result.residual_rms.items() if c in CHANNELS))  # fmt: skip
    lines += [f"  {name}: {value:.3g}" for name, value in result.nuisance.items()]
    lines += [f"  WARNING {w}" for w in result.warnings]
    return "\n".join(lines)


def run_identify(
    bags: list[Path],
    fit: list[str],
    base: SimConfig,
    source: str,
    namespace: str,
    settings: Settings,
    noise_seed: int | None = None,
    odom_topic: str | None = None,
    inputs_topic: str | None = None,
) -> Identification:
    """Read the bags (the source's topics; the odometry and the inputs perhaps on topics of their
    own) and identify; BagError / IdentificationError say what is wrong."""
    read = recording_from_sensors if source == "sensors" else recording_from_odometry
    recordings = []
    for number, bag in enumerate(bags):
        recording = read(bag, namespace, topic_remap(bag, odom_topic, inputs_topic))
        if noise_seed is not None:
            recording = with_noise(recording, sensor_noise_sigmas(base), noise_seed + number)
        recordings.append(recording)
    return identify(recordings, fit, base.vehicle, settings)


def dump_summary(path: Path, data: dict[str, Any]) -> None:
    path.write_text(json.dumps(data, indent=2) + "\n")
