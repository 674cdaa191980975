"""The surface (docs/realism.md): sliced hydrostatics, and the vehicle floating, no ROS."""

import math

import numpy as np
import pytest

from maarco_sim.model import VehicleModel
from maarco_sim.model.hydrostatics import SlicedHull
from maarco_sim.model.realism import RealismSettings
from maarco_sim.model.sea_floor import SeaFloor, SeaFloorSettings
from maarco_sim.model.water_ballast import SurfaceSettings
from maarco_sim.simulator import Simulator

MODEL = VehicleModel()
P = MODEL.params
HULL = SlicedHull(P, 24)
LEVEL = (0.0, 0.0, 1.0)


def test_fully_submerged_the_slices_give_the_papers_buoyancy_and_centre() -> None:
    just_under = HULL.immersion(-HULL.reach + 1e-9, (0.1, -0.2, math.sqrt(1 - 0.05)), 0.0)  # the sliced path
    assert just_under.fractions == (1.0, 1.0, 1.0) and just_under.volume_fraction == 1.0
    np.testing.assert_allclose(just_under.centre, (0.0, 0.0, P.z_b), atol=1e-15)
    deep = HULL.immersion(-10.0, LEVEL, 0.0)
    assert deep.centre == (0.0, 0.0, P.z_b) and deep.drive_centres_wet == (True, True)
    console = 4.0 / 3.0 * math.pi * P.a_cc * P.b_cc**2
    assert HULL.body_volumes[0] == pytest.approx(console, rel=2e-3)  # the midpoint slices
    assert HULL.body_volumes[1] == pytest.approx(math.pi * P.r_hd**2 * P.l_hd, rel=1e-12)


def test_level_with_the_centres_on_the_waterline_half_is_under_water() -> None:
    half = HULL.immersion(-P.z_b, LEVEL, 0.0)  # the bodies' centres (z = z_b) at the surface
    assert half.fractions == pytest.approx((0.5, 0.5, 0.5), abs=1e-12)
    assert half.volume_fraction == pytest.approx(0.5, abs=1e-12)
    assert half.centre[0] == pytest.approx(0.0, abs=1e-15) and half.centre[1] == pytest.approx(0.0, abs=1e-15)
    # each disc's half below: its centroid 4R/(3 pi) down, the volumes' weighted mean of that
    drop = sum(4 * r / (3 * math.pi) * v for r, v in zip(HULL.radii, HULL.volumes, strict=True)) / HULL.total_volume
    assert half.centre[2] == pytest.approx(P.z_b - drop, rel=1e-9)
    assert not any(half.drive_centres_wet)
    clear = HULL.immersion(10.0, LEVEL, 0.0)
    assert clear.volume_fraction == 0.0 and clear.fractions == (0.0, 0.0, 0.0)


def test_rolled_the_lower_drive_is_wetter() -> None:
    roll = 0.3  # right side (y < 0) down: e = R^T z has e2 = sin(roll) > 0
    immersion = HULL.immersion(-P.z_b, (0.0, math.sin(roll), math.cos(roll)), 0.0)
    _, left, right = immersion.fractions
    assert right > 0.5 > left and immersion.drive_centres_wet == (False, True)
    assert immersion.centre[1] < 0.0


def test_a_drive_out_of_the_water_gives_no_thrust_and_does_not_flood() -> None:
    realism = RealismSettings(water_ballast=True, surface=SurfaceSettings(0.0, 24))
    sim = Simulator(MODEL, [0.0, 0.0, 5.0, 0.0, 0.0, 0.0], 0, 0.005, 1000.0, None, realism)  # held 5 m up in air
    sim.command([5.0, 5.0, -1.0, -1.0])
    sim.advance(20_000_000)
    assert sim.state.velocity[0] == pytest.approx(0.0, abs=1e-12)  # no thrust in air
    assert sim.fills == [0.5, 0.5]  # nothing to flood with


def test_the_lowest_points_are_the_bodies_bottoms() -> None:
    floor = SeaFloor(P, SeaFloorSettings(0.0))
    console, left, right = floor.lowest_points(LEVEL)
    assert console == pytest.approx((0.0, 0.0, P.z_b - P.b_cc))
    assert left[1:] == pytest.approx((P.d_hd, P.z_b - P.r_hd)) and right[1:] == pytest.approx((-P.d_hd, P.z_b - P.r_hd))
    console, left, _ = floor.lowest_points((math.sin(0.3), 0.0, math.cos(0.3)))  # nose up (pitch -0.3): e_x > 0
    assert console[0] < 0.0 and left[0] == -P.l_hd / 2  # the lowest points are aft
