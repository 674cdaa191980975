"""The sliding mass in closed loop (docs/realism.md, docs/control.md): the paper's flip prevented,
and pitch tracked as the issue asks; single headless runs, no ROS."""

import numpy as np
import pytest

from maarco_twin.closed_loop import run_closed_loop, scenario_configs
from maarco_twin.scenarios import get_scenario


def _run(name: str, preset: str | None, sliding_mass: bool) -> tuple[np.ndarray, np.ndarray, list[bool]]:
    """(etas, desired poses, mass saturated) at the control cycles of a run."""
    scenario = get_scenario(name)
    switch = {"sliding_mass": True} if sliding_mass else {}
    sim, controller = scenario_configs(scenario, preset, switch, switch)
    log = run_closed_loop(scenario, sim, controller)
    desired = np.array([step.desired[0] for step in log.steps])
    return log.etas(), desired, [step.allocation.mass_saturated for step in log.steps]


def test_the_papers_flip_is_prevented_by_the_sliding_mass() -> None:
    """With CM = CB (preset paper) sink-surge-heave loses pitch and flips at about 28 s; with the
    mass in the console it stays level and on its path."""
    etas, _, _ = _run("sink-surge-heave", "paper", sliding_mass=False)
    assert np.abs(etas[:, 4]).max() > 1.0
    etas, desired, saturated = _run("sink-surge-heave", "paper", sliding_mass=True)
    assert np.abs(etas[:, 4]).max() <= 0.05
    assert np.linalg.norm(etas[:, :3] - desired[:, :3], axis=1).max() <= 5e-3
    assert not any(saturated)


def test_pitch_track_follows_its_pitch_waypoints_within_two_hundredths_of_a_radian() -> None:
    etas, desired, saturated = _run("pitch-track", None, sliding_mass=True)
    assert desired[:, 4].max() == pytest.approx(0.3) and desired[:, 4].min() == pytest.approx(-0.3)  # (the spline)
    assert np.abs(etas[:, 4] - desired[:, 4]).max() <= 0.02
    assert np.linalg.norm(etas[:, :3] - desired[:, :3], axis=1).max() <= 5e-3 and not any(saturated)
