"""The compiled kernel (maarco_sim.model.batch) integrated against the real vehicle's slow
reference (water_ballast.ReferenceVehicle); no ROS."""

import numpy as np
from support import PARAMETER_SETS, REALISM, reference_vehicles

from maarco_sim.model import VehicleModel
from maarco_sim.model.batch import BatchModel


def test_a_batch_of_real_vehicles_integrates_as_each_alone() -> None:
    """2 s of every switch in turn, near the surface and the sea floor, under random inputs and a
    current, the screws' motors stepped after each step."""
    n = len(REALISM) * 2
    models = [VehicleModel(PARAMETER_SETS[j % 3]) for j in range(n)]
    realism = [REALISM[j % len(REALISM)] for j in range(n)]
    batch = BatchModel(models, realism)
    references = reference_vehicles(models, realism)
    rng = np.random.default_rng(6)
    etas = np.column_stack([np.zeros((n, 2)), rng.uniform(-0.3, -0.1, n), rng.uniform(-0.2, 0.2, (n, 3))])
    x = batch.initial_state(etas, np.zeros((n, 6)))
    states = [list(x[:, j]) for j in range(n)]
    current = np.tile([0.05, -0.02, 0.0], (n, 1))
    for _ in range(400):
        u = rng.normal(scale=[0.4, 0.4, 2.0, 2.0], size=(n, 4))
        before = x
        x = batch.step(x, u.T, 0.005, current.T)
        for j, reference in enumerate(references):
            states[j] = reference.step(states[j], u[j].tolist(), 0.005, tuple(current[j]))
        assert np.isfinite(before).all()
    np.testing.assert_allclose(x.T, np.array(states), rtol=0, atol=1e-10)
    assert not np.allclose(x[13:15], x[13:15, :1])  # the fills moved apart
