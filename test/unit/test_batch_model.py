"""The batch form of the model (maarco_sim.model.batch) against the scalar ones: the paper's
(dynamics, integrator) and the real vehicle's (water_ballast, hydrostatics, screw_drives); no ROS."""

import numpy as np
import pytest
from support import PARAMETER_SETS, REALISM, scalar_plants, world_up

from maarco_sim.model import Integrator, VehicleModel, VehicleState
from maarco_sim.model.batch import BatchModel
from maarco_sim.model.realism import RealismSettings
from maarco_sim.model.sea_floor import SeaFloorSettings


def _random_states(rng: np.random.Generator, n: int, v_cyl: float) -> tuple[np.ndarray, np.ndarray]:
    """(n, 6) poses near the surface z = 0 (some dry, some wet, some cut) and (n, 17) full states."""
    etas = np.column_stack([rng.uniform(-1, 1, (n, 2)), rng.uniform(-0.4, 0.3, n), rng.uniform(-0.8, 0.8, (n, 3))])
    nus = rng.normal(scale=0.3, size=(n, 6))
    states = [VehicleState.from_pose(e, nu).as_list() for e, nu in zip(etas, nus, strict=True)]
    fills = rng.uniform(0.0, v_cyl, (n, 2))
    screws = rng.normal(scale=2.0, size=(n, 2))
    return etas, np.column_stack([np.array(states), fills, screws])


def test_the_batch_derivative_is_the_paper_models_acceleration() -> None:
    models = [VehicleModel(p) for p in PARAMETER_SETS]
    batch = BatchModel(models)
    rng = np.random.default_rng(3)
    for _ in range(20):
        eta = rng.uniform(-0.8, 0.8, size=(3, 6))
        nu = rng.normal(scale=0.4, size=(3, 6))
        u = rng.normal(scale=2.0, size=(3, 4))
        x = batch.initial_state(eta, nu)
        got = batch.derivative(x, u.T)
        for j, model in enumerate(models):
            np.testing.assert_allclose(got[7:13, j], model.acceleration(eta[j], nu[j], u[j]), rtol=1e-12, atol=1e-13)
            assert got[13, j] == got[14, j] == 0.0  # no water: the fills stay at half


def test_a_batch_of_runs_integrates_as_each_run_alone() -> None:
    models = [VehicleModel(p) for p in PARAMETER_SETS]
    batch = BatchModel(models)
    rng = np.random.default_rng(4)
    etas, nus = rng.uniform(-0.5, 0.5, size=(3, 6)), rng.normal(scale=0.2, size=(3, 6))
    x = batch.initial_state(etas, nus)
    states = [VehicleState.from_pose(e, n).as_list() for e, n in zip(etas, nus, strict=True)]
    integrators = [Integrator(m) for m in models]
    for _ in range(400):  # 2 s
        u = rng.normal(scale=1.0, size=(3, 4))
        x = batch.step(x, u.T, 0.005)
        states = [i.step_list(s, ui.tolist(), 0.005) for i, s, ui in zip(integrators, states, u, strict=True)]
    np.testing.assert_allclose(x[:13].T, np.array(states), rtol=0, atol=1e-12)
    np.testing.assert_allclose(batch.etas(x).T, [VehicleState.from_list(s).eta() for s in states], atol=1e-12)


def test_the_batch_derivative_is_the_real_vehicles_in_and_out_of_the_water() -> None:
    n = 40
    models = [VehicleModel(PARAMETER_SETS[j % 3]) for j in range(n)]
    realism = [REALISM[j % len(REALISM)] for j in range(n)]
    batch = BatchModel(models, realism)
    scalars = scalar_plants(models, realism)
    rng = np.random.default_rng(5)
    kinds = set()
    for _ in range(10):
        _, x = _random_states(rng, n, scalars[0].plant.v_cyl)
        u = rng.normal(scale=3.0, size=(n, 4))
        current = rng.normal(scale=0.1, size=(n, 3))
        got = batch.derivative(x.T, u.T, current.T)
        for j, integrator in enumerate(scalars):
            plant = integrator.plant
            if plant.screws is not None:
                plant.screws.rates = list(x[j, 15:17])
            produced = plant.model.produced(u[j].tolist())
            expected = integrator.derivative(x[j, :15].tolist(), produced, tuple(current[j]))
            np.testing.assert_allclose(got[:, j], expected, rtol=1e-11, atol=1e-12)
            if plant.hull is not None:
                kinds.add(plant.hull.immersion(x[j, 2], world_up(x[j]), 0.0).volume_fraction > 0.5)
    assert kinds == {True, False}  # both mostly wet and mostly dry vehicles were checked


def test_what_the_batch_cannot_run_is_refused() -> None:
    with pytest.raises(ValueError, match="sea floor"):
        BatchModel([VehicleModel()], [RealismSettings(floor=SeaFloorSettings(-5.0))])
    with pytest.raises(ValueError, match="1 realism settings for 2 models"):
        BatchModel([VehicleModel()] * 2, [RealismSettings()])
    with pytest.raises(ValueError, match="at least one"):
        BatchModel([])
