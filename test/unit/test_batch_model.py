"""The compiled kernel (maarco_sim.model.batch, batch_kernel) against the paper's scalar model
(dynamics, integrator) and the real vehicle's slow reference (water_ballast.ReferenceVehicle, with
hydrostatics, screw_drives and sea_floor); no ROS."""

import numpy as np
import pytest
from support import PARAMETER_SETS, REALISM, reference_vehicles, world_up

from maarco_sim.model import Integrator, VehicleModel, VehicleState
from maarco_sim.model.batch import BatchModel, CompiledVehicle
from maarco_sim.model.batch_kernel import STATE_ROWS
from maarco_sim.model.ground_layout import SHEAR_ROW
from maarco_sim.model.realism import RealismSettings
from maarco_sim.model.water_ballast import PumpSettings, SurfaceSettings


def _random_states(rng: np.random.Generator, n: int, v_cyl: float) -> tuple[np.ndarray, np.ndarray]:
    """(n, 6) poses near the surface z = 0 (some dry, some wet, some cut) and (n, STATE_ROWS) full
    states (the ground's shear states 0: no ground here, test_ground_contact.py has it)."""
    etas = np.column_stack([rng.uniform(-1, 1, (n, 2)), rng.uniform(-0.4, 0.3, n), rng.uniform(-0.8, 0.8, (n, 3))])
    nus = rng.normal(scale=0.3, size=(n, 6))
    states = [VehicleState.from_pose(e, nu).as_list() for e, nu in zip(etas, nus, strict=True)]
    fills = rng.uniform(0.0, v_cyl, (n, 2))
    screws = rng.normal(scale=2.0, size=(n, 2))
    masses = np.column_stack([rng.uniform(-0.08, 0.08, n), rng.normal(scale=0.05, size=n)])  # x_s, v_s
    ground = np.zeros((n, STATE_ROWS - SHEAR_ROW))
    return etas, np.column_stack([np.array(states), fills, screws, masses, ground])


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
    n = 48
    models = [VehicleModel(PARAMETER_SETS[j % 3]) for j in range(n)]
    realism = [REALISM[j % len(REALISM)] for j in range(n)]
    batch = BatchModel(models, realism)
    references = reference_vehicles(models, realism)
    rng = np.random.default_rng(5)
    kinds, touching = set(), 0
    for _ in range(10):
        _, x = _random_states(rng, n, references[0].plant.v_cyl)
        u = rng.normal(scale=3.0, size=(n, 4))
        current = rng.normal(scale=0.1, size=(n, 3))
        got = batch.derivative(x.T, u.T, current.T)
        for j, reference in enumerate(references):
            plant = reference.plant
            produced = plant.model.produced(u[j].tolist())
            expected = reference.derivative(x[j].tolist(), produced, tuple(current[j]))
            np.testing.assert_allclose(got[:, j], expected, rtol=1e-10, atol=1e-11)
            if plant.hull is not None:
                kinds.add(plant.hull.immersion(x[j, 2], world_up(x[j]), 0.0).volume_fraction > 0.5)
            if plant.floor is not None:
                touching += plant.floor.wrench(x[j, 2], world_up(x[j]), x[j, 7:13].tolist()) is not None
    assert kinds == {True, False}  # both mostly wet and mostly dry vehicles were checked
    assert touching >= 5  # and vehicles on the sea floor


def test_the_faults_act_in_the_kernel_as_in_the_reference() -> None:
    """A stuck drum, a leak and a stopped screw, near the surface with the screws and the water."""
    realism = RealismSettings(
        water_ballast=True, pumps=PumpSettings(0.3, 2e-4), surface=SurfaceSettings(0.0, 12), screws=REALISM[2].screws
    )
    vehicle = CompiledVehicle(VehicleModel(), realism)
    (reference,) = reference_vehicles([VehicleModel()], [realism])
    faults = ((True, False), (0.0, 3e-5), (False, True))
    vehicle.set_faults(*faults)
    rng = np.random.default_rng(8)
    x = vehicle.initial_state(np.array([0.0, 0.0, -0.3, 0.1, -0.1, 0.2]), np.zeros(6))
    expected = x.tolist()
    for _ in range(200):  # 1 s
        u, current = rng.normal(scale=[0.4, 0.4, 2.0, 2.0]), np.array([0.05, -0.02, 0.0])
        x = vehicle.step(x, u, 0.005, current)
        expected = reference.step(expected, u.tolist(), 0.005, tuple(current), *faults)
    np.testing.assert_allclose(x, expected, rtol=0, atol=1e-10)
    assert x[13] == pytest.approx(0.5 * vehicle.v_cyl, abs=1e-15) and x[16] == 0.0  # stuck, stopped
    assert x[14] > 0.5 * vehicle.v_cyl and x[15] != 0.0


def test_what_the_batch_cannot_run_is_refused() -> None:
    with pytest.raises(ValueError, match="1 realism settings for 2 models"):
        BatchModel([VehicleModel()] * 2, [RealismSettings()])
    with pytest.raises(ValueError, match="at least one"):
        BatchModel([])
