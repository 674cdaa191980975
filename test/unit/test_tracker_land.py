"""The tracker's switch between the water law and the land law by the medium the simulator
reports (maarco_control.tracker, GroundInput), and what a land cycle puts on the wire. No ROS."""

from __future__ import annotations

import math

import numpy as np
import pytest

from maarco_control.controller_config import ControllerConfig
from maarco_control.conversions import serialized_command, serialized_status
from maarco_control.land_law import LandMode
from maarco_control.reference import Reference
from maarco_control.tracker import GroundInput, Tracker
from maarco_ros.wire import decode_drive_rate_command, decode_fields
from maarco_sim.model.terrain import Medium

REST = np.zeros(6)


def _tracker(**values: object) -> Tracker:
    tracker = Tracker.from_config(ControllerConfig.from_values({"land": True, **values}))
    times = np.array([0.0, 10.0])
    positions = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    tracker.set_reference(Reference.from_poses(times, positions, np.array([[1.0, 0.0, 0.0, 0.0]] * 2)))
    return tracker


def test_in_the_water_the_paper_law_drives_and_on_the_ground_the_land_law() -> None:
    tracker = _tracker()
    water = tracker.update(1.0, REST, REST, GroundInput(Medium.WATER, (0.0, 0.0)))
    assert water.rate_command is None and water.land_mode == LandMode.OFF and water.medium == Medium.WATER
    assert water.u[0] != 0.0  # thrust to go ahead
    ground = tracker.update(1.02, REST, REST, GroundInput(Medium.GROUND, (0.0, 0.0)))
    assert ground.rate_command is not None and ground.land_mode == LandMode.STEER
    assert ground.medium == Medium.GROUND
    ballast_max = tracker.model.coeff.ballast_max
    assert ground.u.tolist() == [0.0, 0.0, ballast_max, ballast_max]  # thrust off, the drums emptied
    on_ice = tracker.update(1.04, REST, REST, GroundInput(Medium.ICE, (0.0, 0.0)))
    assert on_ice.rate_command is not None


def test_without_a_ground_input_or_with_land_off_the_water_law_drives_everywhere() -> None:
    assert _tracker().update(1.0, REST, REST).rate_command is None
    off = _tracker(land=False).update(1.0, REST, REST, GroundInput(Medium.GROUND, (0.0, 0.0)))
    assert off.rate_command is None and off.land_mode == LandMode.OFF


def test_the_land_law_takes_over_from_the_screws_rates_without_a_jump() -> None:
    """Out of the water onto a beach: the screws turn at 2 and 2.5 rev/s as the ground takes the
    vehicle; the first rate command is those rates, and each next one is within the slew."""
    tracker = _tracker()
    tracker.update(1.0, REST, REST, GroundInput(Medium.SURFACE, (2.0, 2.5)))
    rates = []
    for k in range(1, 20):
        step = tracker.update(1.0 + 0.02 * k, REST, REST, GroundInput(Medium.GROUND, (2.0, 2.5)))
        assert step.rate_command is not None
        rates.append(step.rate_command[:2])
    assert rates[0] == (2.0, 2.5)
    slew = tracker.land.gains.rate_slew if tracker.land is not None else math.nan
    assert np.all(np.abs(np.diff(np.array(rates), axis=0)) <= slew * 0.02 + 1e-12)


def test_land_mode_crab_is_forced_by_the_parameter() -> None:
    step = _tracker(land_mode="crab").update(1.0, REST, REST, GroundInput(Medium.GROUND, (0.0, 0.0)))
    assert step.land_mode == LandMode.CRAB


def test_a_land_cycle_goes_out_as_a_drive_rate_command_and_its_status_says_so() -> None:
    tracker = _tracker()
    tracker.update(1.0, REST, REST, GroundInput(Medium.GROUND, (0.0, 0.0)))
    step = tracker.update(1.02, REST, REST, GroundInput(Medium.GROUND, (0.0, 0.0)))
    command = serialized_command((1, 20_000_000), step)
    status = serialized_status((1, 20_000_000), step, tracker)
    decoded = decode_drive_rate_command(command)
    assert decoded.stamp == (1, 20_000_000) and decoded.command == pytest.approx(step.rate_command)
    fields = decode_fields("maarco_msgs/msg/TrackingStatus", status)
    assert fields["land_mode"] == LandMode.STEER and fields["medium"] == Medium.GROUND
    assert fields["rate_command"] == pytest.approx(step.rate_command[:2] if step.rate_command else ())
    assert fields["slip_estimate"] == pytest.approx(0.0)  # the no-slip prior: nothing driven yet
    assert fields["difference_response"][1] == pytest.approx(-0.1 / tracker.model.params.d_hd)


def test_touching_down_the_land_law_holds_through_short_lifts_off_the_ground() -> None:
    """A vehicle touching down bobs on and off the ground: the land law keeps driving until the
    medium has been off the ground for land_hold_time (0.5 s), then the water law takes over."""
    tracker = _tracker()
    assert tracker.update(1.0, REST, REST, GroundInput(Medium.GROUND, (0.0, 0.0))).rate_command is not None
    bob = tracker.update(1.2, REST, REST, GroundInput(Medium.SURFACE, (0.0, 0.0)))
    assert bob.rate_command is not None and bob.medium == Medium.SURFACE
    assert tracker.update(1.6, REST, REST, GroundInput(Medium.GROUND, (0.0, 0.0))).rate_command is not None
    assert tracker.update(1.8, REST, REST, GroundInput(Medium.SURFACE, (0.0, 0.0))).rate_command is not None
    assert tracker.update(2.2, REST, REST, GroundInput(Medium.SURFACE, (0.0, 0.0))).rate_command is not None
    afloat = tracker.update(2.4, REST, REST, GroundInput(Medium.SURFACE, (0.0, 0.0)))
    assert afloat.rate_command is None and afloat.land_mode == LandMode.OFF


def _held_at(z: float, **values: object) -> Tracker:
    """A tracker holding the pose at height z [m] (odom)."""
    tracker = Tracker.from_config(ControllerConfig.from_values({"land": True, **values}))
    positions = np.array([[0.0, 0.0, z]] * 2)
    tracker.set_reference(Reference.from_poses(np.array([0.0, 10.0]), positions, np.array([[1.0, 0.0, 0.0, 0.0]] * 2)))
    return tracker


@pytest.mark.parametrize(
    ("medium", "reference_z", "land"),
    [
        (Medium.UNDER_ICE, -0.2, True),  # under ice, 0.2 m below: still crawling
        (Medium.UNDER_ICE, -0.4, False),  # 0.4 m below: the water law floods the drums and dives
        (Medium.UNDER_ICE, 0.5, True),  # above it: into the ice, the land law
        (Medium.GROUND, 0.4, False),  # on the sea floor, 0.4 m above: the water law rises
        (Medium.GROUND, -0.4, True),  # below the ground: the land law
    ],
)
def test_a_reference_that_leaves_the_face_gives_the_vehicle_back_to_the_water_law(
    medium: Medium, reference_z: float, land: bool
) -> None:
    """land_leave_distance (0.3 m): under ice a reference that far below the vehicle, on the ground
    one that far above it, is followed by the water law (and its ballast), not the land law."""
    step = _held_at(reference_z).update(1.0, REST, REST, GroundInput(medium, (0.0, 0.0)))
    assert (step.rate_command is not None) == land
    if not land and medium == Medium.UNDER_ICE:  # heavier, to leave the ice
        assert step.u[2] < 0.0 and step.u[3] < 0.0


def test_once_the_ground_is_found_not_to_turn_the_hull_auto_crabs_and_the_health_says_why() -> None:
    from maarco_control.health import ControllerHealth

    tracker = _tracker()
    health = ControllerHealth(tracker, 0.1)
    first = tracker.update(1.0, REST, REST, GroundInput(Medium.GROUND, (0.0, 0.0)))
    assert first.land_mode == LandMode.STEER and health.land_state(first) == "steer"
    assert tracker.land is not None
    tracker.land.cannot_turn = True  # (what steering on sandy loam finds: test_land_law.py)
    step = tracker.update(1.02, REST, REST, GroundInput(Medium.GROUND, (0.0, 0.0)))
    assert step.land_mode == LandMode.CRAB
    assert "no turn on the spot" in str(health.land_state(step))
    tracker.update(1.04, REST, REST, GroundInput(Medium.WATER, (0.0, 0.0)))  # (held on for land_hold_time)
    assert health.land_state(tracker.update(1.6, REST, REST, GroundInput(Medium.WATER, (0.0, 0.0)))) is None
