"""The water-ballast plant and the current (docs/realism.md) against REALISM's invariants: the
matrix form's terms, and the compiled kernel the simulator runs; no ROS."""

import math

import numpy as np
import pytest

from maarco_sim.faults import DriveFaults
from maarco_sim.model import VehicleModel, VehicleParams
from maarco_sim.model.batch import CompiledVehicle
from maarco_sim.model.batch_kernel import STATE_ROWS
from maarco_sim.model.current import Current, CurrentSettings
from maarco_sim.model.kinematics import quaternion_from_euler, rotation_from_quaternion
from maarco_sim.model.realism import RealismSettings
from maarco_sim.model.water_ballast import PumpSettings, WaterBallastModel
from maarco_sim.parameters import SIM_NODE_PARAMETERS
from maarco_sim.settings import realism_settings
from maarco_sim.sim_config import SimConfig
from maarco_sim.simulator import Simulator

MODEL = VehicleModel()
PLANT = WaterBallastModel(MODEL, PumpSettings())
V_CYL = PLANT.v_cyl
FILLS = [np.array([a, b]) * V_CYL for a in (0.0, 0.2, 0.5, 0.9, 1.0) for b in (0.0, 0.5, 0.7, 1.0)]


def _state(eta: list[float], nu: list[float], fills: np.ndarray) -> np.ndarray:
    """The kernel's state: pose, velocity, the fills [m^3], the screws, the sliding mass and the
    ground's shear (none) at rest."""
    rest = [0.0] * (STATE_ROWS - 15)
    return np.array([*eta[:3], *quaternion_from_euler(*eta[3:]), *nu, *fills, *rest])


def _water_ballast(model: VehicleModel = MODEL) -> CompiledVehicle:
    return CompiledVehicle(model, RealismSettings(water_ballast=True))


def test_the_cylinder_holds_a_litre_and_the_masses_are_the_wet_trim() -> None:
    p = MODEL.params
    assert pytest.approx(1.009e-3, rel=1e-3) == V_CYL
    displaced = 4.0 / 3.0 * math.pi * p.a_cc * p.b_cc**2 + 2.0 * V_CYL
    assert p.rho * displaced == pytest.approx(MODEL.coeff.m_T, rel=2e-3)


@pytest.mark.parametrize("fills", FILLS)
def test_mass_bookkeeping_against_a_direct_sum_of_the_parts(fills: np.ndarray) -> None:
    p = MODEL.params
    parts = [(p.m_cc, np.zeros(3))] + [
        (p.m_hd + p.rho * (v - V_CYL / 2), np.array([0.0, side * p.d_hd, 0.0]))
        for v, side in zip(fills, (1, -1), strict=True)
    ]
    m = sum(mass for mass, _ in parts)
    r_g = sum(mass * r for mass, r in parts) / m
    i_xx = p.m_cc * 2 * p.b_cc**2 / 5 + sum(mass * (p.r_hd**2 / 2 + r[1] ** 2) for mass, r in parts[1:])
    i_yy = p.m_cc * (p.a_cc**2 + p.b_cc**2) / 5 + sum(mass * (3 * p.r_hd**2 + p.l_hd**2) / 12 for mass, _ in parts[1:])
    i_zz = p.m_cc * (p.a_cc**2 + p.b_cc**2) / 5 + sum(
        mass * ((3 * p.r_hd**2 + p.l_hd**2) / 12 + r[1] ** 2) for mass, r in parts[1:]
    )
    got_m, got_r_g, got_inertia = PLANT.mass_properties(fills)
    assert got_m == pytest.approx(m, rel=1e-12)
    np.testing.assert_allclose(got_r_g, r_g, atol=1e-15)
    np.testing.assert_allclose(np.diag(got_inertia), [i_xx, i_yy, i_zz], rtol=1e-12)
    mass = PLANT.mass_matrix(fills)
    np.testing.assert_allclose(mass, mass.T, atol=1e-15)
    assert np.all(np.linalg.eigvalsh(mass) > 0.0)


def test_at_half_fill_in_still_water_every_term_is_the_papers() -> None:
    half = np.array([0.5, 0.5]) * V_CYL
    np.testing.assert_allclose(PLANT.mass_matrix(half), MODEL.mass_matrix(), rtol=1e-12)
    rng = np.random.default_rng(1)
    for _ in range(20):
        eta = np.concatenate([rng.normal(size=3), rng.uniform(-0.6, 0.6, size=3)])
        nu = rng.normal(scale=0.3, size=6)
        up = np.array([-math.sin(eta[4]), math.cos(eta[4]) * math.sin(eta[3]), math.cos(eta[4]) * math.cos(eta[3])])
        thrusts = rng.normal(size=2)
        ideal = MODEL.acceleration(eta, nu, np.array([*thrusts, 0.0, 0.0]))
        got = PLANT.acceleration(up, nu, half, np.zeros(2), thrusts, np.zeros(3))
        np.testing.assert_allclose(got, ideal, rtol=1e-9, atol=1e-12)


def test_the_rigid_body_coriolis_is_skew_symmetric() -> None:
    rng = np.random.default_rng(2)
    for fills in FILLS:
        c = PLANT.rigid_body_coriolis(fills, rng.normal(size=6))
        np.testing.assert_allclose(c, -c.T, atol=1e-12)


def test_with_drag_off_and_fills_constant_energy_is_conserved() -> None:
    frictionless = VehicleModel(VehicleParams(c_dn=0.0, c_ao=0.0, c_d_hd=0.0))
    plant = WaterBallastModel(frictionless, PumpSettings())
    vehicle = _water_ballast(frictionless)
    fills = np.array([0.8, 0.3]) * V_CYL  # unequal: the CG is off the origin
    ballast = plant.ballast_forces(fills).tolist()  # commands that hold the fills where they are
    x = _state([0.0, 0.0, 0.0, 0.3, -0.2, 0.1], [0.2, -0.1, 0.05, 0.3, -0.2, 0.4], fills)

    def energy(x: np.ndarray) -> float:
        qw, qx, qy, qz = x[3:7]
        up = np.array([2 * (qx * qz - qw * qy), 2 * (qy * qz + qw * qx), 1 - 2 * (qx * qx + qy * qy)])
        return plant.energy(x[2], up, np.array(x[7:13]), np.array(x[13:15]))

    start = energy(x)
    for _ in range(2000):  # 10 s
        x = vehicle.step(x, np.array([0.0, 0.0, *ballast]), 0.005, np.zeros(3))
    assert np.max(np.abs(np.array(x[13:15]) - fills)) < 1e-15
    assert energy(x) == pytest.approx(start, rel=1e-7, abs=1e-9)


def test_a_dive_with_one_drum_filling_at_the_pump_limit_matches_its_analytic_start() -> None:
    """From neutral at rest, the left drum fills at Q_max: the net weight grows as rho g Q t, so
    w(t) = -rho g Q t^2 / (2 M_zz) while the speed is too small for drag."""
    vehicle = _water_ballast()
    q_max = PLANT.pumps.pump_flow_max
    x = _state([0.0] * 6, [0.0] * 6, np.array([0.5, 0.5]) * V_CYL)
    for _ in range(100):  # 0.5 s, the left target full: the pump runs at Q_max throughout
        x = vehicle.step(x, np.array([0.0, 0.0, -PLANT.rho * PLANT.g * V_CYL, 0.0]), 0.005, np.zeros(3))
    t = 0.5
    assert x[13] == pytest.approx((0.5 * V_CYL) + q_max * t, rel=1e-12)
    m_zz = MODEL.mass_matrix()[2, 2]
    heave_world = -PLANT.rho * PLANT.g * q_max * t**2 / (2 * m_zz)
    qw, qx, qy, qz = x[3:7]
    up = np.array([2 * (qx * qz - qw * qy), 2 * (qy * qz + qw * qx), 1 - 2 * (qx * qx + qy * qy)])
    assert float(up @ x[7:10]) == pytest.approx(heave_world, rel=0.02)
    assert x[2] == pytest.approx(-PLANT.rho * PLANT.g * q_max * t**3 / (6 * m_zz), rel=0.03)
    assert x[7 + 3] != 0.0  # and it starts to roll toward the heavier drum


def test_the_static_result_is_the_ideal_models_once_the_fill_settles() -> None:
    ballast = np.array([0.3, -0.2])
    targets = np.array([PLANT.target_fill(b) for b in ballast])
    np.testing.assert_allclose(PLANT.ballast_forces(targets), ballast, rtol=1e-12)


def test_an_unactuated_vehicle_is_carried_at_the_currents_velocity() -> None:
    """With some linear damping (quadratic drag alone closes the last of the gap only as 1/t)."""
    damped = VehicleModel(VehicleParams(linear_damping=(-2.0, -2.0, -2.0, -0.1, -0.1, -0.1)))
    vehicle = _water_ballast(damped)
    current = np.array([0.1, -0.05, 0.0])
    x = _state([0.0] * 6, [0.0] * 6, np.array([0.5, 0.5]) * V_CYL)
    for _ in range(1200):  # 60 s
        x = vehicle.step(x, np.zeros(4), 0.05, current)
    world_velocity = np.array(rotation_from_quaternion(x[3:7])) @ np.array(
        x[7:10]
    )  # (it turns in the flow: the Munk moment)
    np.testing.assert_allclose(world_velocity, current, atol=2e-3)


def test_in_a_constant_current_the_motion_is_the_still_waters_carried_along() -> None:
    """Galilean invariance: the trajectory in a current v_c is the still-water one plus v_c t."""
    vehicle = _water_ballast()
    current = np.array([0.08, 0.03, -0.02])
    eta0, fills = [0.0, 0.0, 0.0, 0.0, 0.0, 0.4], np.array([0.6, 0.4]) * V_CYL
    still = _state(eta0, [0.1, 0.0, 0.0, 0.0, 0.0, 0.1], fills)
    c, s = math.cos(0.4), math.sin(0.4)
    carried = _state(eta0, [0.1 + 0.08 * c + 0.03 * s, -0.08 * s + 0.03 * c, -0.02, 0.0, 0.0, 0.1], fills)
    u = np.array([1.0, 0.5, *PLANT.ballast_forces(fills)])
    for _ in range(1000):  # 5 s
        still = vehicle.step(still, u, 0.005, np.zeros(3))
        carried = vehicle.step(carried, u, 0.005, current)
    np.testing.assert_allclose(carried[:3], still[:3] + current * 5.0, atol=1e-9)
    np.testing.assert_allclose(carried[3:7], still[3:7], atol=1e-9)


def test_the_current_is_seeded() -> None:
    settings = CurrentSettings(sigma=(0.1, 0.1, 0.1), seed=7)
    a, b = Current(settings), Current(settings)
    assert [a.step(0.01).tolist() for _ in range(10)] == [b.step(0.01).tolist() for _ in range(10)]


def _simulator(realism: RealismSettings | None) -> Simulator:
    return Simulator(MODEL, np.zeros(6), 0, 0.005, 100.0, None, realism)


def test_the_simulator_at_half_fill_in_still_water_follows_the_papers_model() -> None:
    paper, water = _simulator(None), _simulator(RealismSettings(water_ballast=True))
    for sim in (paper, water):
        sim.command([2.0, 1.0, 0.0, 0.0])
        sim.advance(2_000_000_000)
    np.testing.assert_allclose(water.state.as_list(), paper.state.as_list(), atol=1e-9)
    assert water.fills == [0.5, 0.5] and len(water._x) == STATE_ROWS and len(paper._x) == 13


def test_the_pumps_fill_at_their_rate_and_the_ballast_settles_on_the_command() -> None:
    sim = _simulator(RealismSettings(water_ballast=True))
    sim.command([0.0, 0.0, -0.5, 0.3])  # heavier left, lighter right
    sim.advance(100_000_000)
    pumped = (np.array(sim.fills) - 0.5) * V_CYL
    assert np.all(np.abs(pumped) <= PLANT.pumps.pump_flow_max * 0.1 + 1e-15)
    sim.advance(30_000_000_000)
    np.testing.assert_allclose(sim.applied[2:], [-0.5, 0.3], atol=1e-9)
    litre_weight = PLANT.rho * PLANT.g * V_CYL  # [N]
    np.testing.assert_allclose(sim.fills, [0.5 + 0.5 / litre_weight, 0.5 - 0.3 / litre_weight])


def test_with_water_a_stuck_drum_keeps_its_fill_and_a_leak_fills_it_at_its_flow() -> None:
    sim = _simulator(RealismSettings(water_ballast=True))
    sim.set_faults(DriveFaults(ballast_stuck=(True, False), ballast_leak=(0.0, 1e-5)))
    sim.command([0.0, 0.0, -0.5, 0.0])
    sim.advance(1_000_000_000)
    left, right = sim.fills
    assert left == 0.5
    assert right == pytest.approx(0.5 + 1e-5 / V_CYL, rel=0.05)  # the pump fights it only as it departs


def test_a_current_alone_carries_the_ideal_ballast_vehicle() -> None:
    realism = RealismSettings(current=CurrentSettings(mean=(0.1, 0.0, 0.0)))
    sim = _simulator(realism)
    sim.advance(10_000_000_000)
    assert sim.state.position[0] > 0.1 and len(sim._x) == STATE_ROWS and sim.fills == [0.5, 0.5]


def test_the_realistic_preset_switches_on_the_water_ballast() -> None:
    realistic = SIM_NODE_PARAMETERS.defaults("realistic")
    assert realistic["water_ballast"] and not SIM_NODE_PARAMETERS.defaults("default")["water_ballast"]
    assert realism_settings(SimConfig.from_values(realistic)).active
    assert not realism_settings(SimConfig.from_values({"preset": "paper"})).active
