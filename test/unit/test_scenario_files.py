"""Scenario files (maarco_twin.scenarios.files), no ROS: the built-ins, the format, its errors."""

import math
import re
from pathlib import Path

import numpy as np
import pytest

from maarco_sim.faults import DriveFaults, parse_fault_schedule
from maarco_sim.parameters import SIM_NODE_PARAMETERS
from maarco_twin.closed_loop import run_closed_loop, scenario_configs
from maarco_twin.scenarios import PAPER_SCENARIO_NAMES, builtin_scenarios, get_scenario
from maarco_twin.scenarios.files import ScenarioFileError, load_scenario, read_scenario

FULL = """
name: everything
description: every section
preset: realistic
initial: {pose: [1, 2, 1.5, 0, 0, pi/2], velocity: [0.1, 0, 0, 0, 0, 0], fill: [0.2, 0.3]}
environment: {current_mean: [0, 0.1, 0], current_sigma: [0.01, 0.01, 0], current_time_constant: 5, current_seed: 3}
waypoints:
  - {time: 10, pose: [2, 2, 1.5, pi/2]}
  - {time: 12, pose: [2, 2, 1.5, pi/2]}
faults:
  - {time: 3, drive: both, thrust_efficiency: 0.8}
  - {time: 6, drive: right, drive_stopped: true, ballast_leak: 1e-6}
parameters:
  sim_node: {integrator_dt: 0.0025}
  controller_node: {k_gain: [5, 5, 5, 1, 1, 1]}
"""


def test_the_builtins_are_the_papers_five_three_of_the_real_vehicle_the_excitation_pitch_and_land() -> None:
    assert list(builtin_scenarios()) == [
        *PAPER_SCENARIO_NAMES,
        "dive-and-surface",
        "current-hold",
        "drive-fault",
        "excite",
        "pitch-track",
        "snow-traverse",
        "ice-roll",
        "shore-exit",
        "under-ice",
    ]
    snow = get_scenario("snow-traverse")
    assert snow.world is not None and snow.world.name == "snowfield.yaml" and snow.world.exists()
    assert snow.controller_parameters()["land"] is True  # the land law on, on a world
    pitch_track = get_scenario("pitch-track")
    assert [s.pitch for s in pitch_track.segments][2:6] == [0.3, 0.3, -0.3, -0.3]
    assert pitch_track.pose(32.0)[4] == 0.3 and pitch_track.pose(60.0)[4] == 0.0
    assert get_scenario("yaw").segments[0].target == (0.0, 0.0, 0.0, math.pi / 2)
    assert get_scenario("dive-and-surface").preset == "realistic" and get_scenario("dive-and-surface").initial_fill == (
        0,
        0,
    )
    assert get_scenario("drive-fault").faults[0].faults.thrust_efficiency == (0.5, 1.0)
    assert get_scenario("current-hold").environment["current_mean"] == [0, 0.1, 0]


def test_every_section_is_read_and_becomes_the_nodes_parameters() -> None:
    s = read_scenario(FULL)
    assert s.duration == 12.0 and s.start == (1.0, 2.0, 1.5, math.pi / 2) and s.preset == "realistic"
    np.testing.assert_allclose(s.pose(0.0), [1, 2, 1.5, 0, 0, math.pi / 2])
    np.testing.assert_allclose(s.pose(11.0), [2, 2, 1.5, 0, 0, math.pi / 2])
    sim = s.sim_parameters()
    assert sim["initial_fill"] == [0.2, 0.3] and sim["initial_velocity"][0] == 0.1 and sim["integrator_dt"] == 0.0025
    assert sim["current_time_constant"] == 5 and s.controller_parameters() == {"k_gain": [5, 5, 5, 1, 1, 1]}
    events = parse_fault_schedule(sim["fault_schedule"])
    assert events == [
        (3.0, DriveFaults(thrust_efficiency=(0.8, 0.8))),
        (6.0, DriveFaults(thrust_efficiency=(0.8, 0.8), drive_stopped=(False, True), ballast_leak=(0.0, 1e-6))),
    ]
    SIM_NODE_PARAMETERS.resolve({"preset": s.preset, **sim})  # every value is one sim_node takes


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("name: x\n", "line 1: waypoints: give waypoints (tracked) or inputs (open loop), one of the two"),
        ("name: x\nwaypoints: []\nwind: 3\n", "line 3: wind: unknown key"),
        ("name: x\nwaypionts: []\n", "line 2: waypionts: unknown key; did you mean waypoints?"),
        ("name: x\nwaypoints:\n  - {time: 2, pose: [0, 0, 0]}\n", "line 3: waypoints[0].pose: expected a list of 4"),
        (
            "name: x\nwaypoints:\n  - {time: 2, pose: [0, 0, 0, 0]}\n  - {time: 1, pose: [0, 0, 0, 0]}\n",
            "line 4: waypoints[1].time: times must increase",
        ),
        ("name: x\nwaypoints:\n  - {time: 2, pose: [0, 0, 0, pie]}\n", "waypoints[0].pose[3]: expected a number"),
        ("name: x\npreset: wet\nwaypoints:\n  - {time: 2, pose: [0, 0, 0, 0]}\n", "line 2: preset: unknown preset"),
        (
            "name: x\ninitial: {fill: [0.5, 1.5]}\nwaypoints:\n  - {time: 2, pose: [0, 0, 0, 0]}\n",
            "line 2: initial.fill: each fill must be in [0, 1]",
        ),
        (
            "name: x\nwaypoints:\n  - {time: 2, pose: [0, 0, 0, 0]}\nfaults:\n"
            "  - {time: 1, drive: left, thrust_efficiency: 2}\n",
            "line 5: faults[0]: thrust_efficiency must be in [0, 1]",
        ),
        (
            "name: x\nwaypoints:\n  - {time: 2, pose: [0, 0, 0, 0]}\nparameters:\n  sim_node: {integrator_dtt: 1}\n",
            "line 5: parameters.sim_node.integrator_dtt: unknown key; did you mean integrator_dt?",
        ),
        (
            "name: x\nwaypoints:\n  - {time: 2, pose: [0, 0, 0, 0]}\nenvironment: {current_sigma: [-1, 0, 0]}\n",
            "line 4: environment.current_sigma:",
        ),
        (
            "name: x\nwaypoints:\n  - {time: 2, pose: [0, 0, 0, 0], pitch: 2}\n",
            "line 3: waypoints[0].pitch: the pitch must be within (-pi/2, pi/2), got 2",
        ),
        ("name: x\n  waypoints: [\n", "line 2: not valid YAML"),
    ],
)
def test_a_bad_file_is_one_error_naming_the_key_and_the_line(text: str, message: str) -> None:
    with pytest.raises(ScenarioFileError, match=re.escape(message)):
        read_scenario(text)


def test_a_missing_file_is_a_clear_error(tmp_path: Path) -> None:
    with pytest.raises(ScenarioFileError, match="cannot read"):
        load_scenario(tmp_path / "none.yaml")
    file = tmp_path / "mine.yaml"
    file.write_text(FULL)
    assert load_scenario(file).name == "everything"


def test_the_drive_fault_acts_at_30_s_and_not_before() -> None:
    healthy = run_closed_loop(get_scenario("sink-yaw-surge"), *scenario_configs(get_scenario("sink-yaw-surge")))
    faulty = run_closed_loop(get_scenario("drive-fault"), *scenario_configs(get_scenario("drive-fault")))
    before = [k for k, t in enumerate(healthy.times) if t - 1.0 <= 30.0]
    after = [k for k, t in enumerate(healthy.times) if t - 1.0 > 30.1]
    assert all(healthy.states[k].as_list() == faulty.states[k].as_list() for k in before)
    assert all(healthy.states[k].as_list() != faulty.states[k].as_list() for k in after)
    assert faulty.steps[after[-1]].u[0] > faulty.steps[after[-1]].u[1]  # the controller leans on the weak drive


def test_a_scenarios_world_is_read_relative_to_it_and_set_on_sim_node(tmp_path: Path) -> None:
    (tmp_path / "beach.yaml").write_text("ground: {plane: {z0: 0, slope: [0.15, 0]}, material: dry_sand}\n")
    text = "name: ashore\npreset: realistic\nworld: beach.yaml\nwaypoints:\n  - {time: 5, pose: [1, 0, 0, 0]}\n"
    (tmp_path / "ashore.yaml").write_text(text)
    scenario = load_scenario(tmp_path / "ashore.yaml")
    assert scenario.world == (tmp_path / "beach.yaml").resolve()
    assert scenario.sim_parameters()["world"] == str((tmp_path / "beach.yaml").resolve())
    (tmp_path / "beach.yaml").write_text("ground: {plane: {z0: 0}, material: quicksand}\n")
    with pytest.raises(
        ScenarioFileError, match=r"ashore\.yaml, line 3: world: .*beach\.yaml, line 1: ground\.material"
    ):
        load_scenario(tmp_path / "ashore.yaml")
    with pytest.raises(ScenarioFileError, match="world: expected a world file's path"):
        read_scenario("name: x\nworld: 3\nwaypoints:\n  - {time: 5, pose: [1, 0, 0, 0]}\n")


HEEL = """
name: heel
description: at depth it heels 0.5 rad by its drums' ballast difference, and back
initial: {pose: [0, 0, -1, 0, 0, 0]}
waypoints:
  - {time: 15, pose: [0, 0, -1, 0], roll: 0.5}
  - {time: 30, pose: [0, 0, -1, 0], roll: 0.5}
  - {time: 45, pose: [0, 0, -1, 0]}
"""


def test_a_waypoints_roll_is_tracked_by_the_drums_ballast_difference() -> None:
    """`roll` [rad] at a waypoint, reached by the same minimum-jerk profile as the pose; the water
    law tracks it with one drum heavier than the other."""
    scenario = read_scenario(HEEL)
    assert [s.roll for s in scenario.segments] == [0.5, 0.5, 0.0]
    assert scenario.pose(7.5)[3] == pytest.approx(0.25) and scenario.pose(20.0)[3] == 0.5
    log = run_closed_loop(scenario, *scenario_configs(scenario))
    etas = log.etas()
    held = (np.array(log.times) > 25.0) & (np.array(log.times) < 30.0)
    assert np.abs(etas[held, 3] - 0.5).max() < 0.05
    assert abs(etas[-1, 3]) < 0.05 and np.abs(etas[:, 2] + 1.0).max() < 0.1
    left, right = log.steps[int(np.argmax(held))].u[2:]
    assert left * right < 0.0  # one drum heavier, the other lighter
