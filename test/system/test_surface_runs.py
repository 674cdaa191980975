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


def _floating(roll: float, pitch: float, seconds: float) -> tuple[Simulator, float]:
    """Drums empty, released with the bodies' centres on the waterline; the immersed fraction after."""
    realism = RealismSettings(water_ballast=True, initial_fill=(0.0, 0.0), surface=SurfaceSettings(2.0, 24))
    sim = Simulator(MODEL, [0.0, 0.0, 2.0 - P.z_b, roll, pitch, 0.0], 0, 0.005, 1000.0, None, realism)
    empty = 0.5 * P.rho * P.g * math.pi * P.r_hd**2 * P.l_hd  # the command that keeps the drums empty [N]
    sim.command([0.0, 0.0, empty, empty])
    sim.advance(round(seconds * 1e9))
    eta = sim.state.eta()
    up = (-math.sin(eta[4]), math.cos(eta[4]) * math.sin(eta[3]), math.cos(eta[4]) * math.cos(eta[3]))
    return sim, HULL.immersion(eta[2], up, 2.0).volume_fraction


def test_with_its_drums_empty_it_floats_level_with_84_percent_under_water() -> None:
    """Without wave radiation (docs/realism.md) only the quadratic drag damps it: it settles slowly."""
    mass = MODEL.coeff.m_T - P.rho * math.pi * P.r_hd**2 * P.l_hd  # both drums empty
    assert mass == pytest.approx(5.45, abs=0.01)
    sim, fraction = _floating(0.0, 0.0, 60.0)
    assert fraction == pytest.approx(mass / MODEL.coeff.m_T, abs=0.01)  # m / m_T = 84.4 %
    assert fraction == pytest.approx(0.84, abs=0.015)
    assert np.max(np.abs(sim.state.eta()[3:5])) < 1e-3 and np.linalg.norm(sim.state.velocity) < 0.02
    assert sim.fills == [0.0, 0.0]


def test_floating_it_rights_itself() -> None:
    sim, fraction = _floating(0.1, -0.1, 30.0)
    assert np.max(np.abs(sim.state.eta()[3:5])) < 0.05  # stable: the tilt dies down
    assert fraction == pytest.approx(0.844, abs=0.015)


def test_a_heavy_vehicle_comes_to_rest_on_the_sea_floor_and_does_not_pass_it() -> None:
    floor_z = 0.0
    realism = RealismSettings(water_ballast=True, initial_fill=(1.0, 1.0), floor=SeaFloorSettings(floor_z))
    sim = Simulator(MODEL, [0.0, 0.0, 0.5, 0.0, 0.0, 0.3], 0, 0.005, 1000.0, None, realism)
    full = -0.5 * P.rho * P.g * math.pi * P.r_hd**2 * P.l_hd  # keeps the drums full [N]
    sim.command([0.0, 0.0, full, full])
    lowest = math.inf
    floor = SeaFloor(P, SeaFloorSettings(floor_z))
    for _ in range(300):  # 30 s
        sim.advance(100_000_000)
        eta = sim.state.eta()
        up = (-math.sin(eta[4]), math.cos(eta[4]) * math.sin(eta[3]), math.cos(eta[4]) * math.cos(eta[3]))
        lowest = min(lowest, *(eta[2] + float(np.dot(up, point)) for point in floor.lowest_points(up)))
    assert lowest > floor_z - 0.02  # it lands at its sinking speed, in by 1.5 cm at most, and settles
    assert sim.state.eta()[2] + min(float(np.dot(LEVEL, p)) for p in floor.lowest_points(LEVEL)) > floor_z - 0.002
    assert np.linalg.norm(sim.state.velocity) < 1e-3  # at rest
    eta = sim.state.eta()
    assert abs(eta[3]) < 0.01 and abs(eta[4]) < 0.01  # resting level on its three bodies
