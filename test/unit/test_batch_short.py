"""The cheap half of test/system/test_batch_loop.py: the compiled batch closed loop against single
headless runs on a 3 s scenario (surge, yaw and heave at once), each vehicle different."""

import numpy as np

from maarco_control.tracker import Tracker
from maarco_sim.model import ActuatorDynamics, VehicleModel, VehicleParams
from maarco_twin.batch import VehicleConfig, run_batch
from maarco_twin.closed_loop import run_closed_loop
from maarco_twin.scenarios import Scenario, Segment

SHORT = Scenario("short", "3 s of surge, heave and yaw at once", (Segment(3.0, (0.3, 0.0, -0.2, 0.4)),))
CONFIGS = [
    VehicleConfig(),
    VehicleConfig(plant=VehicleParams(c_dn=0.9, z_b=0.02), initial_offset=(0.05, -0.03, 0.02, 0.05, -0.02, 0.1)),
    VehicleConfig(controller=VehicleParams(), actuator_dynamics=ActuatorDynamics(0.2, 0.5, 5.0, 1.0)),
    VehicleConfig(plant=VehicleParams(thrust_max=0.05)),  # saturates
]


def test_a_short_batch_follows_each_single_run_to_a_nanometre() -> None:
    result = run_batch(SHORT, CONFIGS, keep_trajectories=True)
    assert result.etas is not None
    for j, config in enumerate(CONFIGS):
        tracker = Tracker(VehicleModel(config.controller or config.plant), config.lambda_gain, config.k_gain)
        pose = np.asarray(SHORT.initial_pose, dtype=float) + config.initial_offset
        single = run_closed_loop(SHORT, VehicleModel(config.plant), tracker, actuator_dynamics=config.actuator_dynamics,
                                 initial_pose=pose).etas()  # fmt: skip
        assert single.shape == result.etas[:, :, j].shape
        np.testing.assert_allclose(result.etas[:, :, j], single, rtol=0, atol=1e-9)
    assert np.ptp(result.etas[:, 0, 0]) > 0.01  # it moved
