"""The land scenarios headless, whole (no ROS): the land law's tracking on the ground, and what
the bag says of it (test/ros/test_every_scenario.py runs their first seconds through the nodes,
bit for bit as headless)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from maarco_bringup_scripts.bag_reader import open_bag
from maarco_bringup_scripts.headless import run_headless
from maarco_bringup_scripts.orchestrator import START_TIME, TwinConfig
from maarco_bringup_scripts.plot import plot_series
from maarco_control.land_law import LandMode
from maarco_ros.wire import decode_fields
from maarco_sim.model.terrain import Medium
from maarco_twin.closed_loop import run_closed_loop, scenario_configs
from maarco_twin.scenarios import get_scenario
from maarco_twin.scenarios.files import load_scenario
from maarco_twin.scoring import RunSeries, score


def _tracking(bag: Path) -> list[dict]:  # type: ignore[type-arg]
    reader = open_bag(bag)
    try:
        connections = [c for c in reader.connections if c.topic == "/maarco/tracking"]
        return [decode_fields("maarco_msgs/msg/TrackingStatus", data) for _, _, data in reader.messages(connections)]
    finally:
        reader.close()


def _run(name: str, bag: Path) -> tuple[dict, RunSeries]:  # type: ignore[type-arg]
    scenario = get_scenario(name)
    timing = run_headless(TwinConfig(bag, scenario, preset="realistic"))
    assert timing.series is not None
    return score(timing.series, scenario, START_TIME), timing.series


def test_snow_traverse_steers_along_its_path_within_the_envelope(tmp_path: Path) -> None:
    bag = tmp_path / "bag"
    summary, series = _run("snow-traverse", bag)
    assert summary["pos_max_m"] < 0.1 and summary["heading_max_rad"] < 0.05, summary
    assert not summary["warnings"]
    status = _tracking(bag)
    on_the_ground = [s for s in status if s["medium"] == Medium.GROUND]
    assert len(on_the_ground) >= len(status) - 1  # all but the first cycle, as it is set down
    assert {s["land_mode"] for s in on_the_ground} == {LandMode.STEER}
    slips = np.array([s["slip_estimate"] for s in on_the_ground])
    assert 0.0 < np.max(slips) < 0.1  # the screws slip in the snow a few per cent, and the law knows it
    written = plot_series(series, "snow", tmp_path / "figures")
    assert tmp_path / "figures" / "ground.png" in written  # the path from above, loads, sinkage, slip, rates


def test_ice_roll_crabs_sideways_then_slips_as_it_speeds_up_straight_ahead(tmp_path: Path) -> None:
    bag = tmp_path / "bag"
    summary, series = _run("ice-roll", bag)
    assert summary["pos_max_m"] < 0.03 and summary["heading_max_rad"] < 0.01, summary
    status = _tracking(bag)
    modes = [int(s["land_mode"]) for s in status]
    crab = [k for k, mode in enumerate(modes) if mode == LandMode.CRAB]
    assert crab and 3.0 < crab[0] * 0.02 < 4.0 and 17.0 < crab[-1] * 0.02 < 18.5  # the sideways leg
    assert all(int(s["medium"]) == Medium.ICE for s in status[1:])
    slips = [s["slip_estimate"] for s in status[round(20 / 0.02) : round(24 / 0.02)]]
    assert max(slips) > 0.1  # speeding up, the blades slip on bare ice
    assert series.ground is not None and series.land is not None


def test_shore_exit_floats_to_the_beach_and_the_land_law_takes_over_from_the_screws_rates(tmp_path: Path) -> None:
    bag = tmp_path / "bag"
    summary, series = _run("shore-exit", bag)
    assert summary["pos_max_m"] < 0.03 and not summary["warnings"], summary
    status = _tracking(bag)
    laws = [int(s["land_mode"]) for s in status]
    first = laws.index(LandMode.STEER)
    assert all(law == LandMode.OFF for law in laws[: round(20 / 0.02)])  # afloat: the water law, on thrust
    assert 20.0 < first * 0.02 < 30.0  # the drums touch the sand
    assert all(law == LandMode.STEER for law in laws[round(36 / 0.02) :])  # out of the water
    assert series.rotation_rates is not None  # the hand-over: the land law starts from the screws' rates
    assert status[first]["rate_command"] == tuple(series.rotation_rates[first])
    assert series.eta[-1, 4] == pytest.approx(-math.atan(0.15), abs=0.01)  # nose up the beach
    assert series.eta[-1, 2] > 2.3  # out of the water (surface_z 2 m)


def test_under_ice_crawls_along_the_underside_of_sea_ice_on_its_back(tmp_path: Path) -> None:
    bag = tmp_path / "bag"
    summary, _ = _run("under-ice", bag)
    assert summary["pos_max_m"] < 0.03 and summary["heading_max_rad"] < 0.01 and not summary["diverged"], summary
    assert summary["roll_max_rad"] < 0.01  # on its back throughout: the roll measured from the start's, pi
    status = _tracking(bag)
    assert all(int(s["medium"]) == Medium.UNDER_ICE for s in status[round(3 / 0.02) :])


UNDER_ICE = """\
name: under-ice
description: upside down against the underside of a sheet of ice, drums empty; 2 m ahead, a turn of 1 rad (30 s)
preset: realistic
world: arctic.yaml
initial:
  pose: [0, 0, 1.476, 3.141592653589793, 0, 0]
  fill: [0, 0]
parameters:
  sim_node: {drive_mount_z: -0.05}
  controller_node: {drive_mount_z: -0.05}
waypoints:
  - {time: 3, pose: [0, 0, 1.476, 0]}
  - {time: 18, pose: [2, 0, 1.476, 0]}
  - {time: 20, pose: [2, 0, 1.476, 0]}
  - {time: 28, pose: [2, 0, 1.476, 1.0]}
  - {time: 30, pose: [2, 0, 1.476, 1.0]}
"""


def test_upside_down_under_the_ice_the_land_law_drives_along_its_underside_and_turns(tmp_path: Path) -> None:
    """The land law under an ice sheet (surface_z 2, 0.5 m thick: its underside at 1.5415 m): body y
    and yaw are turned over, so its prior is mirrored. Against the underside it drives 2 m ahead
    and turns by 1 rad, the medium UNDER_ICE (after the first bounce). Turning on the spot the
    lightly loaded drums also roll it sideways (docs/terrain.md, Limits): its position drifts."""
    (tmp_path / "arctic.yaml").write_text("ice: {thickness: 0.5}\n")
    (tmp_path / "under-ice.yaml").write_text(UNDER_ICE)
    scenario = load_scenario(tmp_path / "under-ice.yaml")
    log = run_closed_loop(scenario, *scenario_configs(scenario))
    media = [step.medium for time, step in zip(log.times, log.steps, strict=True) if time >= 3.0]
    assert all(medium == Medium.UNDER_ICE for medium in media), sorted(set(media))
    ahead = log.states[round(19 / 0.02)].eta()
    assert abs(ahead[0] - 2.0) < 0.02 and abs(ahead[1]) < 0.01 and abs(ahead[5]) < 0.01  # 2 m along x
    x, y, _, roll, _, yaw = log.states[-1].eta().tolist()
    assert abs(yaw - 1.0) < 0.05 and abs(abs(roll) - math.pi) < 0.05  # turned, still on its back
    assert math.hypot(x - 2.0, y) < 0.6, (x, y)
