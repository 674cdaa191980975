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
from maarco_twin.scenarios import get_scenario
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
