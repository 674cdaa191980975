"""What a new user meets in the first hour, through the CLI as they type it: the summary's
saturation counts and divergence warnings, its timings, the figures, `bag play` with a wrong topic,
`maarco pause` / `resume`, and the messages of the smaller commands."""

import json
from pathlib import Path

import numpy as np
import pytest
from rclpy.parameter_client import AsyncParameterClient
from support import maarco, start_node, stop

from maarco_bringup_scripts.bag_reader import open_bag, read_run
from maarco_bringup_scripts.plot import figures


def _headless(tmp_path: Path, env: dict[str, str], *args: str) -> tuple[dict, str, Path]:  # type: ignore[type-arg]
    bag, summary = tmp_path / f"bag{len(list(tmp_path.iterdir()))}", tmp_path / "summary.json"
    result = maarco("run", *args, "--headless", "--bag", str(bag), "--summary", str(summary), env=env)
    assert result.returncode == 0, result.stderr
    return json.loads(summary.read_text()), result.stdout, bag


def test_the_controllers_saturation_and_a_divergence_are_reported(tmp_path: Path, ros_env) -> None:  # type: ignore[no-untyped-def]
    summary, out, _ = _headless(tmp_path, ros_env, "sink-surge-heave", "--preset", "paper", "--no-plots")
    controller = summary["saturation_steps"]["controller"]
    assert sum(controller.values()) > 0 and summary["saturated"]
    assert "saturation       controller T_L" in out and "simulator clipped none" in out
    assert summary["diverged"] and any(w.startswith("pitch reached") for w in summary["warnings"])
    assert "WARNING          pitch reached" in out


def test_the_simulators_clipping_is_counted_apart(tmp_path: Path, ros_env) -> None:  # type: ignore[no-untyped-def]
    """A controller that believes its drives give 20 N asks for more than the plant's 10 N."""
    params = tmp_path / "p.yaml"
    params.write_text("/**/controller_node:\n  ros__parameters:\n    thrust_max: 20\n")
    summary, out, _ = _headless(
        tmp_path, ros_env, "sink-surge-heave", "--preset", "paper", "--params", str(params), "--no-plots"
    )
    assert sum(summary["saturation_steps"]["simulator"].values()) > 0
    assert "simulator clipped T_" in out


def test_a_good_run_has_no_warnings_and_three_plain_timings(tmp_path: Path, ros_env) -> None:  # type: ignore[no-untyped-def]
    summary, out, bag = _headless(tmp_path, ros_env, "surge")
    assert not summary["diverged"] and summary["warnings"] == [] and not summary["saturated"]
    assert "saturation       controller none; simulator clipped none" in out and "WARNING" not in out
    assert summary["total_s"] > summary["startup_s"] + summary["loop_s"]
    lines = out.splitlines()
    assert any(line.startswith("  timing           start-up ") and " loop " in line for line in lines)
    assert lines[-1].startswith("  total ") and f"  figures          {bag.parent / (bag.name + '-figures')}" in lines
    assert sorted(p.name for p in (bag.parent / f"{bag.name}-figures").iterdir()) == [
        "drives.png", "errors.png", "path3d.png", "pose.png", "velocities.png"]  # fmt: skip


def test_figures_show_errors_attitude_desired_rates_limits_and_equal_axes(tmp_path: Path, ros_env) -> None:  # type: ignore[no-untyped-def]
    _, _, bag = _headless(tmp_path, ros_env, "sink-yaw-surge", "--no-plots")
    built = figures(read_run(bag), "my-run", (10.0, 4.95))
    assert set(built) == {"pose", "errors", "velocities", "drives", "path3d"}
    for fig in built.values():
        assert fig.get_suptitle().startswith("my-run: ")  # every figure names the run

    def labels(name: str) -> list[str]:
        return [axis.get_ylabel() for axis in built[name].axes]

    def lines(name: str) -> set[str]:
        return {str(line.get_label()) for axis in built[name].axes for line in axis.get_lines()}

    assert {"roll φ [rad]", "pitch θ [rad]", "yaw ψ [rad]", "x [m]"} <= set(labels("pose"))
    assert labels("errors") == ["position error [m]", "per axis [m]", "attitude errors [rad]"]
    error_axis = built["errors"].axes[0]
    assert error_axis.get_ylim()[1] < 1e-3  # on the error's own scale, not the trajectory's
    assert {"ẋ desired", "ψ̇ desired", "ẋ", "ψ̇"} <= lines("velocities")
    drive_lines = lines("drives")
    assert {"T_L commanded", "T_L applied", "b_R commanded", "b_R applied"} <= drive_lines
    assert {"±10 N limit", "±4.95 N limit"} <= drive_lines
    limit_levels = {
        round(abs(line.get_ydata()[0]), 2)
        for axis in built["drives"].axes
        for line in axis.get_lines()
        if str(line.get_label()).endswith("limit") or str(line.get_label()).startswith("_")
    }
    assert {10.0, 4.95} <= limit_levels
    (axis3d,) = built["path3d"].axes
    spans = [np.ptp(limits) for limits in (axis3d.get_xlim(), axis3d.get_ylim(), axis3d.get_zlim())]
    assert spans == pytest.approx([spans[0]] * 3)


def test_bag_play_names_the_bags_topics_for_a_wrong_one_and_matches_without_the_slash(tmp_path: Path, ros_env) -> None:  # type: ignore[no-untyped-def]
    _, _, bag = _headless(tmp_path, ros_env, "surge", "--no-plots")
    result = maarco("bag", "play", str(bag), "--topics", "/nope", env=ros_env)
    assert result.returncode == 2 and len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert "no topic /nope; its topics: /clock, " in result.stderr and "/maarco/odom, " in result.stderr
    played = maarco("bag", "play", str(bag), "--topics", "maarco/odom", "--rate", "10", env=ros_env)
    assert played.returncode == 0, played.stderr
    progress = played.stderr.strip().splitlines()
    assert any(line.startswith(f"playing {bag.name} at 10x: ") for line in progress), played.stderr
    assert progress[-1] == f"played 25.0 of 25.0 s of {bag}: 1251 messages"


def test_pause_and_resume_a_running_simulator(tmp_path: Path, ros_env, ros_peer) -> None:  # type: ignore[no-untyped-def]
    sim = start_node("maarco_sim.sim_node", ros_env, {}, tmp_path)
    client = AsyncParameterClient(ros_peer.node, "/maarco/sim_node")

    def paused() -> bool:
        future = client.get_parameters(["paused"])
        assert ros_peer.spin_until(future.done, 30)
        return bool(future.result().values[0].bool_value)

    try:
        assert ros_peer.spin_until(client.services_are_ready, 30), stop(sim)
        result = maarco("pause", env=ros_env, timeout=60)
        assert result.returncode == 0 and result.stdout.strip() == "/maarco/sim_node: paused (sim time held)"
        assert paused()
        result = maarco("resume", env=ros_env, timeout=60)
        assert result.returncode == 0 and result.stdout.strip() == "/maarco/sim_node: resumed"
        assert not paused()
    finally:
        stop(sim)
    missing = maarco("pause", "--node", "/nowhere/sim_node", "--timeout", "1", env=ros_env, timeout=60)
    assert (
        missing.returncode == 2 and "/nowhere/sim_node's parameter service did not appear within 1 s" in missing.stderr
    )


def test_smaller_messages_say_what_is_wrong(tmp_path: Path, ros_env) -> None:  # type: ignore[no-untyped-def]
    folder = tmp_path / "not-a-bag"
    folder.mkdir()
    (folder / "notes.txt").write_text("hello")
    info = maarco("bag", "info", str(folder), env=ros_env)
    assert info.returncode == 2 and "not a bag (no metadata.yaml, no .mcap or .db3 file)" in info.stderr
    missing = maarco("run", "surge", "--params", str(tmp_path / "missing.yaml"), env=ros_env)
    assert missing.returncode == 2
    assert f"cannot read parameter file {tmp_path / 'missing.yaml'}: No such file or directory" in missing.stderr
    params = tmp_path / "typo.yaml"
    params.write_text("/**:\n  ros__parameters:\n    integrator_dtt: 0.01\n")
    run = maarco(
        "run", "surge", "--headless", "--no-plots", "--params", str(params), "--bag", str(tmp_path / "b"), env=ros_env
    )
    assert run.returncode == 0
    assert "maarco run: warning:" in run.stderr and "'integrator_dtt' (did you mean integrator_dt?)" in run.stderr


def test_a_run_without_tf_and_sensors_ends_and_records_what_was_published(tmp_path: Path, ros_env) -> None:  # type: ignore[no-untyped-def]
    """publish_tf: false (your own estimator publishes odom -> base_link) and every sensor off: the
    recorder waited for a /tf stamp that never came, and the run hung."""
    params = tmp_path / "bare.yaml"
    rates = "".join(f"    {sensor}_rate: 0.0\n" for sensor in ("imu", "pressure", "depth", "dvl", "gps"))
    params.write_text("/**:\n  ros__parameters:\n    publish_tf: false\n" + rates)
    bag = tmp_path / "bare"
    run = maarco(
        "run",
        "surge",
        "--until",
        "2",
        "--no-plots",
        "--params",
        str(params),
        "--bag",
        str(bag),
        env=ros_env,
        timeout=120,
    )
    assert run.returncode == 0, run.stderr
    reader = open_bag(bag)
    try:
        counts = {c.topic: c.msgcount for c in reader.connections}
    finally:
        reader.close()
    assert counts["/maarco/odom"] == 101 and counts.get("/tf", 0) == 0 and counts.get("/maarco/imu", 0) == 0
