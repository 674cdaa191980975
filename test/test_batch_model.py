"""The batch form of the paper's model (maarco_sim.model.batch) against the scalar one; no ROS."""

import numpy as np

from maarco_sim.model import Integrator, VehicleModel, VehicleParams, VehicleState
from maarco_sim.model.batch import BatchModel

PARAMETER_SETS = [
    VehicleParams(),
    VehicleParams(z_b=0.02, c_dn=0.9, thrust_gain=(0.8, 1.1), coefficients={"N_rdot": -0.05, "X_uu": -3.3}),
    VehicleParams(linear_damping=(-1.0, -2.0, -3.0, -0.1, -0.2, -0.3), ballast_gain=(1.2, 0.9)),
]


def test_the_batch_acceleration_is_the_scalar_models() -> None:
    models = [VehicleModel(p) for p in PARAMETER_SETS]
    batch = BatchModel(models)
    rng = np.random.default_rng(3)
    for _ in range(20):
        eta = rng.uniform(-0.8, 0.8, size=(3, 6))
        nu = rng.normal(scale=0.4, size=(3, 6))
        u = rng.normal(scale=2.0, size=(3, 4))
        up = np.array([[-np.sin(e[4]), np.cos(e[4]) * np.sin(e[3]), np.cos(e[4]) * np.cos(e[3])] for e in eta]).T
        got = batch.body_acceleration(up, nu.T, u.T)
        for j, model in enumerate(models):
            np.testing.assert_allclose(got[:, j], model.acceleration(eta[j], nu[j], u[j]), rtol=1e-13, atol=1e-13)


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
    np.testing.assert_allclose(x.T, np.array(states), rtol=0, atol=1e-12)
    np.testing.assert_allclose(batch.etas(x).T, [VehicleState.from_list(s).eta() for s in states], atol=1e-12)
