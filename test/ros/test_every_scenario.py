"""A smoke test of what a new user runs first: every built-in scenario through the real nodes and
headless (a few seconds of each), and the docs' own scenario-file and params-file examples as they
are written. Each run must end cleanly, without false warnings, and lockstep must record the same
odometry as headless, bit for bit."""

import re
from pathlib import Path

import numpy as np
import pytest
from support import maarco

from maarco_bringup_scripts.bag_reader import read_run
from maarco_twin.scenarios import builtin_scenarios

REPO = Path(__file__).resolve().parents[2]
SECONDS = "3"  # of each scenario (`maarco run --until`)
FALSE_ALARMS = ("no command for the current step", "no odometry for", "Traceback")


def _both_ways(scenario: str, tmp_path: Path, env: dict[str, str], *extra: str) -> None:
    """`maarco run` through the nodes and headless: both clean, the same odometry."""
    bags = {}
    for how in ("nodes", "headless"):
        bags[how] = tmp_path / how
        flags = ["--headless"] if how == "headless" else []
        done = maarco(
            "run", scenario, "--until", SECONDS, "--no-plots", "--bag", str(bags[how]), *flags, *extra, env=env
        )
        assert done.returncode == 0, f"{how}: {done.stderr}"
        for alarm in FALSE_ALARMS:
            assert alarm not in done.stderr, f"{how}: {done.stderr}"
    through_nodes, headless = read_run(bags["nodes"]), read_run(bags["headless"])
    assert len(through_nodes.odom_t) == round(float(SECONDS) * 50) + 1
    np.testing.assert_array_equal(through_nodes.odom_t, headless.odom_t)
    np.testing.assert_array_equal(through_nodes.eta, headless.eta)


@pytest.mark.parametrize("scenario", list(builtin_scenarios()))
def test_every_built_in_scenario_runs_through_the_nodes_as_headless(
    scenario: str, tmp_path: Path, ros_env: dict[str, str]
) -> None:
    _both_ways(scenario, tmp_path, ros_env)


def _yaml_block(document: str, containing: str) -> str:
    """The first ```yaml block of docs or the README that contains `containing`."""
    for path in (REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))):
        for block in re.findall(r"```yaml\n(.*?)```", path.read_text(), flags=re.DOTALL):
            if containing in block:
                return str(block)
    raise AssertionError(f"no yaml block with {containing!r} in the README or docs/ ({document})")


def test_the_docs_scenario_file_example_runs_as_written(tmp_path: Path, ros_env: dict[str, str]) -> None:
    scenario = tmp_path / "mine.yaml"
    scenario.write_text(_yaml_block("the scenario-file example", "waypoints:"))
    _both_ways(str(scenario), tmp_path, ros_env)


@pytest.mark.parametrize("example", ["coefficients:", "k_gain"])
def test_a_params_file_with_lists_reaches_both_nodes(example: str, tmp_path: Path, ros_env: dict[str, str]) -> None:
    """rcl refuses a list of integers and floats mixed (`[10, 10.5]`); the twin writes them typed."""
    params = tmp_path / "params.yaml"
    if example == "k_gain":
        params.write_text("/**/controller_node:\n  ros__parameters:\n    k_gain: [10, 10, 10.5, 1, 1, 1]\n")
    else:
        params.write_text(_yaml_block("the calibrated coefficients example", example))
    _both_ways("sink-yaw-surge", tmp_path, ros_env, "--params", str(params))


def test_the_sliding_mass_through_the_nodes_is_headless_bit_for_bit(tmp_path: Path, ros_env: dict[str, str]) -> None:
    """pitch-track to its nose-down hold (32 s): each lockstep step waits for the sliding mass's
    command as well as the drive command, so the odometry is headless's; the mass's topics are recorded."""
    bags = {}
    for how in ("nodes", "headless"):
        bags[how] = tmp_path / how
        flags = ["--headless"] if how == "headless" else []
        done = maarco("run", "pitch-track", "--until", "32", "--no-plots", "--bag", str(bags[how]), *flags, env=ros_env)
        assert done.returncode == 0 and "sliding mass" in done.stdout, f"{how}: {done.stderr}"
    through_nodes, headless = read_run(bags["nodes"]), read_run(bags["headless"])
    np.testing.assert_array_equal(through_nodes.eta, headless.eta)
    assert through_nodes.eta[-1, 4] > 0.29
    for run in (through_nodes, headless):
        assert run.counts["/maarco/sliding_mass_cmd"] == run.counts["/maarco/drive_cmd"] == 32 * 50 + 1
        assert run.counts["/maarco/sliding_mass_state"] == 32 * 50 + 1
