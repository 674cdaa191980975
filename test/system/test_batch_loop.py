"""The batch closed loop (maarco_twin.batch) against single headless runs (closed_loop), no ROS."""

from typing import Any

import numpy as np
import pytest
from support import ACTUATOR_LAGS, batch_vehicle

from maarco_sim.model import VehicleParams
from maarco_twin.batch import VehicleConfig, run_batch
from maarco_twin.closed_loop import run_closed_loop
from maarco_twin.scenarios import get_scenario
from maarco_twin.scoring import RunSeries, score

CONFIGS = [
    batch_vehicle(),
    batch_vehicle(
        VehicleParams(c_dn=0.9, z_b=0.02, thrust_gain=(0.9, 1.0)),
        ctrl={"lambda_gain": [1.5] * 6},
        sim={"initial_pose": [0.05, -0.03, 0.02, 0.05, -0.02, 0.1]},
    ),
    batch_vehicle(
        VehicleParams(coefficients={"X_uu": -4.0, "N_rdot": -0.05}),
        VehicleParams(),
        ctrl={"k_gain": [8.0, 8.0, 8.0, 2.0, 2.0, 2.0]},
        sim=ACTUATOR_LAGS,
    ),
    batch_vehicle(VehicleParams(thrust_max=0.05)),  # saturates
]


def _single(config: VehicleConfig, scenario_name: str):  # type: ignore[no-untyped-def]
    return run_closed_loop(get_scenario(scenario_name), config.sim, config.controller)


@pytest.mark.parametrize("scenario", ["sink-yaw-surge", "heave"])
def test_the_batch_follows_each_single_run_to_a_nanometre(scenario: str) -> None:
    result = run_batch(get_scenario(scenario), CONFIGS, keep_trajectories=True)
    assert result.etas is not None
    for j, config in enumerate(CONFIGS):
        log = _single(config, scenario)
        single = log.etas()
        assert single.shape == result.etas[:, :, j].shape
        np.testing.assert_allclose(result.etas[:, :3, j], single[:, :3], rtol=0, atol=1e-9)
        np.testing.assert_allclose(result.etas[:, 3:, j], single[:, 3:], rtol=0, atol=1e-9)


@pytest.mark.parametrize("scenario", ["snow-traverse", "ice-roll", "shore-exit", "under-ice"])
def test_on_a_world_the_batch_is_each_single_run_of_the_land_scenarios(scenario: str) -> None:
    """The land scenarios whole (the medium's switches, the land law, out of the lake onto the
    beach): two vehicles each, the scenario's and one with another gain and a start 5 cm off."""
    from maarco_twin.closed_loop import scenario_configs

    chosen = get_scenario(scenario)
    pose = list(chosen.initial_pose)
    pose[1] += 0.05
    configs = [
        VehicleConfig(*scenario_configs(chosen)),
        VehicleConfig(*scenario_configs(chosen, sim={"initial_pose": pose}, controller={"land_k_heading": 3.0})),
    ]
    result = run_batch(chosen, configs, keep_trajectories=True)
    assert result.etas is not None
    for j, config in enumerate(configs):
        single = run_closed_loop(chosen, config.sim, config.controller).etas()
        np.testing.assert_allclose(result.etas[:, :, j], single, rtol=0, atol=1e-9)
    assert np.ptp(result.etas[:, 0, 0]) > 1.0  # it drove


def test_the_batch_scores_are_the_single_runs() -> None:
    scenario = get_scenario("sink-yaw-surge")
    result = run_batch(scenario, CONFIGS)
    for j, config in enumerate(CONFIGS):
        log = _single(config, "sink-yaw-surge")
        t = np.array(log.times)
        applied = np.array([s.allocation.u for s in log.steps])  # ideal drives in the single score's stead
        zeros = np.zeros((len(t), 6))
        saturated = np.array([s.allocation.saturated for s in log.steps])
        series = RunSeries(
            t,
            log.etas(),
            np.array([s.velocity for s in log.states]),
            t,
            applied,
            np.zeros((len(t), 4), bool),
            t,
            applied,
            t,
            zeros,
            zeros,
            zeros,
            saturated,
            {},
        )
        expected = score(series, scenario, log.times[0])
        assert result.scores["pos_max_m"][j] == pytest.approx(expected["pos_max_m"], abs=1e-9)
        assert result.scores["pos_rms_m"][j] == pytest.approx(expected["pos_rms_m"], abs=1e-9)
        assert result.scores["heading_max_rad"][j] == pytest.approx(expected["heading_max_rad"], abs=1e-9)
        assert result.scores["pitch_max_rad"][j] == pytest.approx(expected["pitch_max_rad"], abs=1e-9)
        assert result.scores["saturated_steps"][j] == sum(expected["saturation_steps"]["controller"].values())
    assert result.scores["saturated_steps"][3] > 0 and result.scores["saturated_steps"][0] == 0


def test_what_the_batch_does_not_run_is_refused() -> None:
    with pytest.raises(ValueError, match="without faults"):
        run_batch(get_scenario("drive-fault"), CONFIGS[:1])
    with pytest.raises(ValueError, match="at least one vehicle"):
        run_batch(get_scenario("surge"), [])


def test_a_vehicle_whose_step_is_not_finite_stops_there_scored_diverged_and_the_rest_run_on() -> None:
    """A yaw damping far too stiff for the 5 ms RK4 step blows the second vehicle up, not the first."""
    scenario = get_scenario("sink-yaw-surge")
    stiff = VehicleParams(linear_damping=(0.0, 0.0, 0.0, 0.0, 0.0, -1e5))
    configs = [batch_vehicle(), batch_vehicle(stiff, VehicleParams())]
    result = run_batch(scenario, configs, keep_trajectories=True)
    assert result.etas is not None
    assert result.scores["non_finite"].tolist() == [False, True]
    assert result.scores["diverged"][1] and np.isnan(result.etas[-1, :, 1]).all()
    assert np.isfinite(result.etas[:, :, 0]).all() and np.isfinite(result.scores["pos_max_m"]).all()


def test_a_current_per_vehicle_is_the_real_vehicles_model_at_half_fill() -> None:
    """sim_node's current_* alone (realism on, drums at half fill, ideal drives) in single runs: a
    steady cross current, one with fluctuation (its own seed), and none."""
    scenario = get_scenario("sink-yaw-surge")
    currents: list[dict[str, Any]] = [
        {"current_mean": [0.0, 0.05, 0.0]},
        {
            "current_mean": [0.03, -0.02, 0.01],
            "current_sigma": [0.02, 0.02, 0.005],
            "current_time_constant": 5.0,
            "current_seed": 3,
        },
        {"current_sigma": [0.01, 0.0, 0.0], "current_seed": 8},
        {},
    ]
    configs = [batch_vehicle(VehicleParams(c_dn=1.0 + 0.1 * j), sim=c) for j, c in enumerate(currents)]
    assert [c.realism.active for c in configs] == [True, True, True, False]
    result = run_batch(scenario, configs, keep_trajectories=True)
    assert result.etas is not None
    for j, config in enumerate(configs):
        log = run_closed_loop(scenario, config.sim, config.controller)
        np.testing.assert_allclose(result.etas[:, :, j], log.etas(), rtol=0, atol=1e-9)
    assert result.scores["pos_max_m"][0] > 2 * result.scores["pos_max_m"][3]  # a cross current pushes it off


def test_the_real_vehicle_in_the_batch_is_each_single_realistic_run() -> None:
    """The realistic preset (water ballast, the surface, the screws) through the sweep's rows: the
    dive from floating through the surface and back, with a pump, a screw and a drag changed, one
    without screws in a current, and one that lands on a sea floor; the poses and what the drives
    applied, against single runs."""
    from maarco_twin.sweep import vehicle_config

    scenario = get_scenario("dive-and-surface")
    rows = [
        {"run": 0, "scenario": scenario.name},
        {"run": 1, "scenario": scenario.name, "sim.pump_flow_max": 3e-5, "sim.screw_lead": 0.12, "plant.c_dn": 1.2},
        {"run": 2, "scenario": scenario.name, "sim.screw_drives": False, "current.x": 0.05},
        {"run": 3, "scenario": scenario.name, "sim.sea_floor_depth": 1.0},
    ]
    configs = [vehicle_config(row) for row in rows]
    assert all(c.realism.water_ballast and c.realism.surface is not None for c in configs)
    result = run_batch(scenario, configs, keep_trajectories=True)
    assert result.etas is not None and result.applied is not None
    for j, config in enumerate(configs):
        applied: list[list[float]] = []
        log = run_closed_loop(
            scenario, config.sim, config.controller, on_step=lambda sim, _, seen=applied: seen.append(sim.applied)
        )
        np.testing.assert_allclose(result.etas[:, :, j], log.etas(), rtol=0, atol=1e-9)
        np.testing.assert_allclose(result.applied[:, :, j], applied, rtol=0, atol=1e-9)
    assert result.scores["pos_max_m"][1] > 3 * result.scores["pos_max_m"][0]  # the slow pump lags the dive
    assert np.ptp(result.applied[:, 2:, 0]) > 1.0  # the drums flooded and drained: the ballast moved
    depth = 2.0 - result.etas[:, 2, 0]  # the default vehicle: it floats, dives to 1 m, and floats again
    assert depth.min() < 0.05 and depth.max() > 0.95 and depth[-1] < 0.1
    assert result.scores["pos_max_m"][0] < 0.1
    landed = 2.0 - result.etas[:, 2, 3]  # its lowest points 0.1 m below the origin rest on the floor at 1 m
    assert 0.85 < landed.max() < 0.95


def test_the_sliding_mass_in_the_batch_is_each_single_run() -> None:
    """pitch-track (the scenario's sliding mass in both nodes) with a heavier mass, a shorter rail and
    a slower servo, and the paper's sink-surge-heave held level by it: poses against single runs."""
    from maarco_twin.sweep import vehicle_config

    rows = [
        {"run": 0, "scenario": "pitch-track"},
        {"run": 1, "scenario": "pitch-track", "vehicle.m_s": 0.6, "vehicle.x_s_max": 0.02},
        {"run": 2, "scenario": "pitch-track", "sim.sliding_mass_time_constant": 0.5},
    ]
    scenario = get_scenario("pitch-track")
    configs = [vehicle_config(row) for row in rows]
    result = run_batch(scenario, configs, keep_trajectories=True)
    assert result.etas is not None
    for j, config in enumerate(configs):
        log = run_closed_loop(scenario, config.sim, config.controller)
        np.testing.assert_allclose(result.etas[:, :, j], log.etas(), rtol=0, atol=1e-9)
        assert result.scores["mass_saturated_steps"][j] == sum(s.allocation.mass_saturated for s in log.steps)
    assert result.scores["pitch_error_max_rad"][0] < 0.02 and result.scores["mass_saturated_steps"][1] > 0
    paper = get_scenario("sink-surge-heave")
    level = vehicle_config(
        {"run": 0, "scenario": paper.name, "sim.sliding_mass": True, "controller.sliding_mass": True}
    )
    flat = run_batch(paper, [level], keep_trajectories=True)
    assert flat.etas is not None and np.abs(flat.etas[:, 4, 0]).max() < 0.05
