"""The land law (maarco_control.land_law) in closed loop with the compiled vehicle on the ground,
no ROS: it follows a path with a turn on snow (STEER) and crabs on ice (CRAB), learns the ground's
response, and its rates stay within the limit and the slew, starting from the measured ones."""

from __future__ import annotations

import math

import numpy as np
import pytest

from maarco_control.land_law import GroundPrior, LandGains, LandLaw, LandMode, choose_mode
from maarco_sim.model import VehicleModel, VehicleParams
from maarco_sim.model.batch import CompiledVehicle
from maarco_sim.model.kinematics import euler_from_quaternion
from maarco_sim.model.realism import RealismSettings
from maarco_sim.model.screw_drives import ScrewSettings
from maarco_sim.model.terrain import MATERIALS, GroundPlane, GroundSettings, Material
from maarco_sim.model.water_ballast import SurfaceSettings

LAND = VehicleParams(drive_mount_z=-0.05)
SCREWS = ScrewSettings()
RADIUS = LAND.r_hd + LAND.blade_height  # the blades' tips [m]
PERIOD, STEP = 0.02, 0.005  # the control period and the model's step [s]

Leg = tuple[float, tuple[float, float, float], tuple[float, float, float]]  # duration [s], from, to


def _sample(legs: list[Leg], t: float) -> tuple[np.ndarray, np.ndarray]:
    """The planar pose [x, y, psi] and its rate at t [s] on minimum-jerk legs."""
    start = 0.0
    for duration, a, b in legs:
        if t <= start + duration:
            s = (t - start) / duration
            delta = np.subtract(b, a)
            return np.add(a, delta * (10 * s**3 - 15 * s**4 + 6 * s**5)), delta * (
                30 * s**2 - 60 * s**3 + 30 * s**4
            ) / duration
        start += duration
    return np.array(legs[-1][2], dtype=float), np.zeros(3)


def _track(material: Material, legs: list[Leg], seconds: float) -> tuple[LandLaw, float, float, float]:
    """Follow the legs on level ground of `material` from rest; the law, the worst and the final
    position errors [m] and the final heading error [rad]."""
    ground = GroundSettings(GroundPlane(0.0, (0.0, 0.0)), material)
    dry = SurfaceSettings(surface_z=-100.0)  # no water near
    realism = RealismSettings(water_ballast=True, surface=dry, screws=SCREWS, ground=ground)
    vehicle = CompiledVehicle(VehicleModel(LAND), realism)
    vehicle.set_rate_commands((0.0, 0.0))
    x = vehicle.initial_state(np.array([0.0, 0.0, 0.0665, 0.0, 0.0, 0.0]), np.zeros(6))
    for _ in range(round(3.0 / STEP)):  # set down
        x = vehicle.step(x, np.zeros(4), STEP, np.zeros(3))
    law = LandLaw(SCREWS.lead, RADIUS, LAND.d_hd)
    law.start((0.0, 0.0))
    worst = 0.0
    for k in range(round(seconds / PERIOD) + 1):
        t = k * PERIOD
        desired, rate = _sample(legs, t)
        pose = np.array([x[0], x[1], euler_from_quaternion(x[3:7])[2]])
        out = law.update(t, pose, np.array([x[7], x[8], x[12]]), desired, rate, law.choose(desired[2], rate))
        worst = max(worst, math.hypot(*(desired[:2] - pose[:2])))
        vehicle.set_rate_commands((float(out.rates[0]), float(out.rates[1])))
        for _ in range(round(PERIOD / STEP)):
            x = vehicle.step(x, np.zeros(4), STEP, np.zeros(3))
    return law, worst, math.hypot(*(desired[:2] - pose[:2])), abs(desired[2] - pose[2])


def test_on_snow_it_follows_a_path_with_a_turn_by_steering() -> None:
    """snow-traverse's path: 5 m ahead, a 90 degree turn on the spot, 3 m on."""
    legs: list[Leg] = [
        (25.0, (0.0, 0.0, 0.0), (5.0, 0.0, 0.0)),
        (10.0, (5.0, 0.0, 0.0), (5.0, 0.0, math.pi / 2)),
        (15.0, (5.0, 0.0, math.pi / 2), (5.0, 3.0, math.pi / 2)),
    ]
    law, worst, final, heading = _track(MATERIALS["snow"], legs, 52.0)
    assert worst < 0.1 and final < 0.02 and heading < 0.01, (worst, final, heading)
    assert law.mode == LandMode.STEER


def test_where_the_ground_rolls_the_drums_a_turn_on_the_spot_ends_in_crab() -> None:
    """The same path on sandy loam: a rate difference rolls the drums sideways instead of turning
    the hull, so steering at the corner finds a turn response below turn_min and the law crabs from
    then on, x and y held and the heading let go (steering on, it rolled 2.5 m and more away)."""
    legs: list[Leg] = [
        (25.0, (0.0, 0.0, 0.0), (5.0, 0.0, 0.0)),
        (10.0, (5.0, 0.0, 0.0), (5.0, 0.0, math.pi / 2)),
        (15.0, (5.0, 0.0, math.pi / 2), (5.0, 3.0, math.pi / 2)),
    ]
    law, worst, final, _ = _track(MATERIALS["sandy_loam"], legs, 52.0)
    assert law.cannot_turn and law.mode == LandMode.CRAB
    assert worst < 1.0 and final < 0.1, (worst, final)
    law.start((0.0, 0.0))  # taking over again, it tries steering again
    assert not law.cannot_turn and law.choose(0.0, (1.0, 0.0, 0.0)) == LandMode.STEER


def test_on_ice_it_crabs_sideways_holding_its_heading() -> None:
    """ice-roll's first part: 1 m sideways by co-rotation."""
    law, worst, final, heading = _track(MATERIALS["ice"], [(15.0, (0.0, 0.0, 0.0), (0.0, 1.0, 0.0))], 17.0)
    assert law.mode == LandMode.STEER  # (back to STEER once the path stands still)
    assert worst < 0.01 and final < 0.005 and heading < 1e-3, (worst, final, heading)


def test_it_learns_the_slip_and_the_grounds_response_to_a_difference() -> None:
    """In sandy loam straight ahead the screws slip about 3 %: the estimate a = p (1 - s) comes
    within 1 % of what the vehicle did; on ice a difference rolls the drums (g_v near 2 pi R)."""
    law, *_ = _track(MATERIALS["sandy_loam"], [(20.0, (0.0, 0.0, 0.0), (3.0, 0.0, 0.0))], 12.0)
    slip = 1.0 - law.response.advance / SCREWS.lead
    assert 0.01 < slip < 0.06, slip
    crab, *_ = _track(MATERIALS["ice"], [(15.0, (0.0, 0.0, 0.0), (0.0, 1.0, 0.0))], 8.0)
    assert crab.response.sideways == pytest.approx(2.0 * math.pi * RADIUS, rel=0.02)


def test_its_rates_start_from_the_measured_ones_and_keep_the_limit_and_the_slew() -> None:
    gains = LandGains(rate_max=2.0, rate_slew=5.0)
    law = LandLaw(SCREWS.lead, RADIUS, LAND.d_hd, gains)
    law.start((1.5, 1.5))  # the screws turning as the law takes over
    far = np.array([100.0, 0.0, 0.0])
    first = law.update(0.0, np.zeros(3), np.zeros(3), far, np.zeros(3), LandMode.STEER)
    assert np.all(first.rates == 1.5) and all(first.saturated)  # held; what it asks for is over the limit
    rates = [first.rates]
    for k in range(1, 40):
        rates.append(law.update(k * PERIOD, np.zeros(3), np.zeros(3), far, np.zeros(3), LandMode.STEER).rates)
    steps = np.abs(np.diff(np.array(rates), axis=0))
    assert np.all(steps <= 5.0 * PERIOD + 1e-12)  # slewed
    assert np.allclose(rates[-1], 2.0)  # scaled within the limit


def test_the_mode_follows_the_references_direction_and_the_prior_its_kinematics() -> None:
    assert choose_mode(0.0, np.array([0.0, 0.1, 0.0])) == LandMode.CRAB
    assert choose_mode(math.pi / 2, np.array([0.0, 0.1, 0.0])) == LandMode.STEER  # ahead, facing +y
    assert choose_mode(0.0, np.zeros(3)) == LandMode.STEER
    steer = GroundPrior.no_slip(0.1, RADIUS, LAND.d_hd, LandMode.STEER)
    crab = GroundPrior.no_slip(0.1, RADIUS, LAND.d_hd, LandMode.CRAB)
    assert steer.turn == pytest.approx(-0.1 / LAND.d_hd) and crab.sideways == pytest.approx(2 * math.pi * RADIUS)


def test_upside_down_the_prior_is_mirrored_and_a_change_of_side_restarts_the_estimates() -> None:
    """Under ice (upside down) body y and yaw turn over: g_v and g_r change sign, a stays; the law
    restarts its estimates from that prior when it turns over, as on a change of mode, and the same
    heading error asks for the opposite difference of the rates."""
    steer = GroundPrior.no_slip(0.1, RADIUS, LAND.d_hd, LandMode.STEER)
    assert steer.mirrored() == GroundPrior(steer.advance, -steer.sideways, -steer.turn)
    pose, velocity, desired, rate = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.5), (0.0, 0.0, 0.0)
    difference = {}
    for under_ice in (False, True):
        law = LandLaw(0.1, RADIUS, LAND.d_hd)
        law.start((0.0, 0.0))
        law.update(0.0, pose, velocity, desired, rate, LandMode.STEER)
        out = law.update(0.1, pose, velocity, desired, rate, LandMode.STEER, under_ice)
        assert law.under_ice == under_ice and out.velocity[2] > 0.0  # a left turn asked for
        assert law.response.turn == pytest.approx(-steer.turn if under_ice else steer.turn)
        difference[under_ice] = out.rates[0] - out.rates[1]
    assert difference[False] < 0.0 < difference[True]  # upright the left drive slower, upside down faster
