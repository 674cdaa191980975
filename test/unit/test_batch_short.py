"""The cheap half of test/system/test_batch_loop.py: the compiled batch closed loop against single
headless runs on a 3 s scenario (surge, yaw and heave at once), each vehicle different."""

import numpy as np
import pytest
from support import ACTUATOR_LAGS, batch_vehicle

from maarco_control.tracker import Tracker
from maarco_sim.model import VehicleParams
from maarco_twin.batch import run_batch
from maarco_twin.closed_loop import run_closed_loop
from maarco_twin.scenarios import Scenario, Segment

SHORT = Scenario("short", "3 s of surge, heave and yaw at once", (Segment(3.0, (0.3, 0.0, -0.2, 0.4)),))
CONFIGS = [
    batch_vehicle(),
    batch_vehicle(VehicleParams(c_dn=0.9, z_b=0.02), sim={"initial_pose": [0.05, -0.03, 0.02, 0.05, -0.02, 0.1]}),
    batch_vehicle(controller=VehicleParams(), sim=ACTUATOR_LAGS),
    batch_vehicle(VehicleParams(thrust_max=0.05)),  # saturates
]


def test_a_short_batch_follows_each_single_run_to_a_nanometre() -> None:
    result = run_batch(SHORT, CONFIGS, keep_trajectories=True)
    assert result.etas is not None
    for j, config in enumerate(CONFIGS):
        single = run_closed_loop(SHORT, config.sim, config.controller).etas()
        assert single.shape == result.etas[:, :, j].shape
        np.testing.assert_allclose(result.etas[:, :, j], single, rtol=0, atol=1e-9)
    assert np.ptp(result.etas[:, 0, 0]) > 0.01  # it moved


def test_on_the_ground_the_batch_switches_to_the_land_law_as_each_single_run_does() -> None:
    """snow-traverse's first 12 s (settling, then 5 m ahead begun) for three vehicles: as the
    scenario has it (snow), on bare ice (the rigid world, medium ICE), and crabbing (land_mode):
    each to a nanometre of its single run, the medium's switch and the land law's rates included."""
    from maarco_twin.batch import VehicleConfig
    from maarco_twin.closed_loop import scenario_configs
    from maarco_twin.scenarios import get_scenario

    scenario = get_scenario("snow-traverse").cut(12.0)
    ice = str(scenario.world.parent / "lake_ice.yaml") if scenario.world is not None else ""
    configs = [
        VehicleConfig(*scenario_configs(scenario)),
        VehicleConfig(*scenario_configs(scenario, sim={"world": ice}, controller={"land_k_along": 2.0})),
        VehicleConfig(*scenario_configs(scenario, controller={"land_mode": "crab"})),
    ]
    result = run_batch(scenario, configs, keep_trajectories=True)
    assert result.etas is not None
    for j, config in enumerate(configs):
        single = run_closed_loop(scenario, config.sim, config.controller).etas()
        np.testing.assert_allclose(result.etas[:, :, j], single, rtol=0, atol=1e-9)
    assert result.etas[-1, 0, 0] > 0.5  # under way on the snow
    assert result.etas[-1, 2, 1] - result.etas[-1, 2, 0] > 0.01  # on the ice, not sunk into the snow


def test_a_sweep_over_materials_and_slopes_is_each_single_run() -> None:
    """A sweep's rows over the ground's material, its slope and a towed load (world.material,
    world.tilt.x, tow_force), on snow-traverse's first 10 s: the batch of them is each single run
    to a nanometre."""
    from maarco_twin.scenarios import get_scenario
    from maarco_twin.sweep import read_spec, samples, vehicle_config

    spec = read_spec(
        "scenario: snow-traverse\nsampling: grid\nparameters:\n"
        "  world.material: {grid: [snow, sandy_loam, ice]}\n  world.tilt.x: {grid: [0.0, 0.15]}\n"
        "  tow_force: {grid: [0.0, 15.0]}\n"
    )
    configs = [vehicle_config(row) for row in samples(spec)]
    scenario = get_scenario("snow-traverse").cut(10.0)
    result = run_batch(scenario, configs, keep_trajectories=True)
    assert result.etas is not None
    for j, config in enumerate(configs):
        single = run_closed_loop(scenario, config.sim, config.controller).etas()
        np.testing.assert_allclose(result.etas[:, :, j], single, rtol=0, atol=1e-9)
    assert np.ptp(result.etas[-1, 2, :]) > 0.1  # the grounds differ (on a slope, it climbs)


def test_where_the_ground_cannot_turn_the_batch_crabs_as_a_single_run_does() -> None:
    """snow-traverse on sandy loam through its turn on the spot, where the land law finds that the
    ground rolls the drums and crabs from then on (LandLaw.cannot_turn; the kernel's
    Land.CANNOT_TURN): the batch is the single run to a nanometre."""
    from maarco_twin.scenarios import get_scenario
    from maarco_twin.sweep import vehicle_config

    scenario = get_scenario("snow-traverse").cut(33.0)
    config = vehicle_config({"run": 0, "scenario": "snow-traverse", "world.material": "sandy_loam"})
    result = run_batch(scenario, [config], keep_trajectories=True)
    assert result.etas is not None
    tracker = Tracker.from_config(config.controller)
    single = run_closed_loop(scenario, config.sim, config.controller, tracker=tracker).etas()
    np.testing.assert_allclose(result.etas[:, :, 0], single, rtol=0, atol=1e-9)
    assert tracker.land is not None and tracker.land.cannot_turn


def test_on_a_world_the_batch_scores_as_a_single_run_does() -> None:
    """scoring.score on a world: the position error horizontal (on a slope the vehicle climbs
    above the reference's z), and the roll from the scenario's own (under-ice starts upside down:
    not flipped)."""
    from maarco_twin.scenarios import get_scenario
    from maarco_twin.sweep import vehicle_config

    snow = get_scenario("snow-traverse").cut(12.0)
    config = vehicle_config({"run": 0, "scenario": "snow-traverse", "world.tilt.x": 0.1})
    result = run_batch(snow, [config], keep_trajectories=True)
    assert result.etas is not None
    desired = np.array([snow.pose(t) for t in result.times])
    horizontal = np.linalg.norm(result.etas[:, :2, 0] - desired[:, :2], axis=1)
    assert result.scores["pos_max_m"][0] == pytest.approx(horizontal.max(), abs=1e-12)
    assert np.abs(result.etas[:, 2, 0] - desired[:, 2]).max() > 0.05  # (it climbed)
    ice = get_scenario("under-ice").cut(5.0)
    under = run_batch(ice, [vehicle_config({"run": 0, "scenario": "under-ice"})])
    assert not under.scores["flipped"][0] and under.scores["roll_max_rad"][0] < 0.1
