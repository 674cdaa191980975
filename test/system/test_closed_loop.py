"""The control law, allocation and reference (no ROS), and the closed loop on all five scenarios."""

import numpy as np
import pytest

from maarco_sim.model import VehicleModel
from maarco_sim.model.kinematics import wrap_angle
from maarco_twin.closed_loop import run_closed_loop, scenario_configs
from maarco_twin.scenarios import PAPER_SCENARIO_NAMES, get_scenario

RNG = np.random.default_rng(3)
MODEL = VehicleModel()


def _errors(name: str, preset: str = "default") -> tuple[float, float, float, float, bool]:
    scenario = get_scenario(name)
    log = run_closed_loop(scenario, *scenario_configs(scenario, preset))
    etas = log.etas()
    desired = np.array([scenario.pose(t - 1.0) for t in log.times])
    position = np.linalg.norm(etas[:, :3] - desired[:, :3], axis=1)
    heading = np.array([abs(wrap_angle(a - b)) for a, b in zip(etas[:, 5], desired[:, 5], strict=True)])
    saturated = any(any(step.allocation.saturated) for step in log.steps)
    return (
        float(np.sqrt(np.mean(position**2))),
        float(position.max()),
        float(heading.max()),
        float(np.abs(etas[:, 4]).max()),
        saturated,
    )


@pytest.mark.parametrize("name", list(PAPER_SCENARIO_NAMES))
def test_closed_loop_tracks_every_scenario(name: str) -> None:
    rms, worst, heading, _, saturated = _errors(name)
    assert rms <= 1e-3 and worst <= 3e-3 and heading <= 2e-3
    assert not saturated


def test_paper_preset_loses_pitch_in_sink_surge_heave() -> None:
    _, _, _, pitch, _ = _errors("sink-surge-heave", "paper")
    assert pitch > 0.5  # the paper's z_b = 0 leaves pitch unstable in forward motion
