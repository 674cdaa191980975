"""`maarco identify` end to end: excite bags recorded headless from a plant with other coefficients,
fitted from the sensors (IMU, depth, DVL), the params file it writes replayed by `maarco replay`."""

import functools
import json
from pathlib import Path

import pytest
from support import maarco as run_maarco

from maarco_bringup_scripts.bag_writer import BagWriter
from maarco_ros.wire import encode_odometry

TRUTH = {"X_uu": -3.35, "Z_ww": -37.5, "K_pp": -1.0, "N_rr": -0.03, "Z_wdot": -4.3, "K_pdot": -0.26}
TRUTH_Z_B = 0.015
maarco = functools.partial(run_maarco, timeout=600)  # the fits take minutes on a slow machine


@pytest.fixture(scope="module")
def bags(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """An excite bag and a held-out one (another seed), of the 'true' plant (sim_node only)."""
    from maarco_bringup_scripts.ros_env import reserved_domain_id, ros_environment

    folder = tmp_path_factory.mktemp("identify")
    truth = folder / "truth.yaml"
    lines = "".join(f"      {k}: {v}\n" for k, v in TRUTH.items())
    truth.write_text(f"/**/sim_node:\n  ros__parameters:\n    z_b: {TRUTH_Z_B}\n    coefficients:\n{lines}")
    held = folder / "held.yaml"
    held.write_text("name: held-out\ninitial: {pose: [0, 0, -3, 0, 0, 0]}\n"
                    "inputs:\n  excite: {duration: 30, seed: 7}\n")  # fmt: skip
    no_sensors = folder / "no-sensors.yaml"
    no_sensors.write_text("/**/sim_node:\n  ros__parameters: {imu_rate: 0.0, depth_rate: 0.0, dvl_rate: 0.0}\n")
    out = {"truth": truth}
    with reserved_domain_id() as domain:
        env = ros_environment(domain, folder)
        for name, scenario, params in (
            ("excite", "excite", truth),
            ("held", str(held), truth),
            ("no-sensors", "surge", no_sensors),
        ):
            out[name] = folder / name
            result = maarco(
                "run", scenario, "--headless", "--no-plots", "--params", str(params), "--bag", str(out[name]), env=env
            )
            assert result.returncode == 0, result.stderr
    return out


def test_identify_from_the_sensors_writes_a_params_file_that_replays_closer(
    bags: dict[str, Path], tmp_path: Path, ros_env: dict[str, str]
) -> None:
    fitted, summary = tmp_path / "fitted.yaml", tmp_path / "fit.json"
    names = ",".join([*TRUTH, "z_b"])
    result = maarco(
        "identify",
        str(bags["excite"]),
        "--source",
        "sensors",
        "--fit",
        names,
        "--out",
        str(fitted),
        "--summary",
        str(summary),
        env=ros_env,
    )
    assert result.returncode == 0, result.stderr
    report = json.loads(summary.read_text())
    for name, truth in [*TRUTH.items(), ("z_b", TRUTH_Z_B)]:
        assert report["estimates"][name] == pytest.approx(truth, rel=0.10), name
    assert "condition number" in result.stdout and "gyro bias" in result.stdout
    assert set(report["nuisance"]) == {f"excite: gyro bias {r}" for r in "pqr"}
    replays = {}
    for label, extra in (("fitted", ["--params", str(fitted)]), ("default", [])):
        out = tmp_path / f"{label}.json"
        replayed = maarco("replay", str(bags["held"]), "--no-plots", "--summary", str(out), *extra, env=ros_env)
        assert replayed.returncode == 0, replayed.stderr
        replays[label] = json.loads(out.read_text())["position_rms_m"]
    assert replays["fitted"] < 0.2 * replays["default"], replays


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--fit", "X_uu,Q_qq"], "cannot fit Q_qq: not a coefficient"),
        (["--fit", "X_uu", "--window", "40"], "too little data: 60.0 s; identification needs at least two windows"),
    ],
)
def test_a_bad_request_is_a_one_line_error(
    bags: dict[str, Path], args: list[str], message: str, tmp_path: Path, ros_env: dict[str, str]
) -> None:
    result = maarco("identify", str(bags["excite"]), *args, "--out", str(tmp_path / "x.yaml"), env=ros_env)
    assert result.returncode == 2 and message in result.stderr, result.stderr
    assert not (tmp_path / "x.yaml").exists()


def test_a_bag_without_inputs_or_sensors_is_a_clear_error(tmp_path: Path, ros_env: dict[str, str]) -> None:
    bag = tmp_path / "odom-only"
    writer = BagWriter(bag)
    writer.add_topic("/maarco/odom", "nav_msgs/msg/Odometry")
    for k in range(3):
        pose = encode_odometry((k, 0), "odom", "base_link", [0.0] * 3, [0, 0, 0, 1.0], [0.0] * 6)
        writer.write("/maarco/odom", k, pose)
    writer.close()
    result = maarco("identify", str(bag), "--fit", "X_uu", "--out", str(tmp_path / "x.yaml"), env=ros_env)
    assert result.returncode == 2 and "no /maarco/drive_state or /maarco/drive_cmd messages" in result.stderr


def test_the_sensors_source_names_the_missing_streams(
    bags: dict[str, Path], tmp_path: Path, ros_env: dict[str, str]
) -> None:
    result = maarco(
        "identify",
        str(bags["no-sensors"]),
        "--source",
        "sensors",
        "--fit",
        "X_uu",
        "--out",
        str(tmp_path / "x.yaml"),
        env=ros_env,
    )
    assert result.returncode == 2, result.stderr
    assert "no /maarco/imu/data, /maarco/depth, /maarco/dvl/twist messages: the sensors source needs" in result.stderr
