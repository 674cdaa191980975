"""Replay (maarco_twin.replay and `maarco replay`): recorded inputs through the model, open loop."""

import dataclasses
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from maarco_sim.model import VehicleModel, VehicleParams
from maarco_twin.closed_loop import run_closed_loop, scenario_configs
from maarco_twin.replay import ReplayError, divergence, replay
from maarco_twin.scenarios import get_scenario

MODEL = VehicleModel()


def _recorded(model: VehicleModel) -> tuple[np.ndarray, ...]:
    """A closed-loop run's states at the control cycles and the inputs applied over each cycle."""
    scenario = get_scenario("sink-surge-heave")
    sim, controller = scenario_configs(scenario, "default")
    log = run_closed_loop(scenario, dataclasses.replace(sim, vehicle=model.params), controller)
    times = np.array(log.times)
    eta = np.array([s.eta() for s in log.states])
    nu = np.array([s.velocity for s in log.states])
    inputs = np.array([step.u for step in log.steps])  # the command of cycle k is applied until cycle k+1
    return times, eta, nu, times[1:], inputs[:-1]


Recorded = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]


@pytest.fixture(scope="module")
def recorded() -> Recorded:
    """The default model's run, made once for the tests that read it."""
    return _recorded(MODEL)


def test_a_run_replayed_against_its_own_model_follows_it_to_rounding(recorded: Recorded) -> None:
    times, eta, nu, input_t, inputs = recorded
    replayed = replay(MODEL, times, eta, nu, input_t, inputs)
    report = divergence(times, eta, replayed, threshold=0.01)
    assert report.position_max < 1e-9 and report.diverged_at is None and report.duration == pytest.approx(57.0)


def test_a_run_replayed_against_another_model_departs_and_says_when() -> None:
    times, eta, nu, input_t, inputs = _recorded(VehicleModel(VehicleParams(c_dn=0.9)))
    report = divergence(times, eta, replay(MODEL, times, eta, nu, input_t, inputs), threshold=0.01)
    assert report.position_max > 0.01 and report.diverged_at is not None and 0.0 < report.diverged_at < 57.0


@pytest.mark.parametrize(
    ("cut", "message"),
    [("odometry", "at least two odometry"), ("inputs", "no recorded inputs"), ("nan", "non-finite")],
)
def test_what_cannot_be_replayed_is_a_clear_error(cut: str, message: str, recorded: Recorded) -> None:
    times, eta, nu, input_t, inputs = recorded
    if cut == "odometry":
        times, eta, nu = times[:1], eta[:1], nu[:1]
    elif cut == "inputs":
        input_t, inputs = input_t[:0], inputs[:0]
    else:
        inputs = inputs.copy()
        inputs[3, 0] = np.nan
    with pytest.raises(ReplayError, match=message):
        replay(MODEL, times, eta, nu, input_t, inputs)


def test_replay_says_it_models_the_papers_vehicle(tmp_path: Path) -> None:
    """--preset realistic is refused by name, and a bag of the real vehicle replays with a warning
    naming what the paper's model leaves out (it departs: docs/identification.md)."""
    cli = [sys.executable, "-m", "maarco_bringup_scripts.cli"]
    bag = tmp_path / "real"
    made = subprocess.run(
        [*cli, "run", "dive-and-surface", "--until", "8", "--headless", "--no-plots", "--bag", str(bag)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert made.returncode == 0, made.stderr
    refused = subprocess.run(
        [*cli, "replay", str(bag), "--preset", "realistic", "--no-plots"],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert refused.returncode == 2 and "replay models the paper's vehicle only" in refused.stderr
    warned = subprocess.run(
        [*cli, "replay", str(bag), "--no-plots"], capture_output=True, text=True, timeout=120, check=False
    )
    assert warned.returncode == 0, warned.stderr
    assert "warning: the bag shows the real vehicle's water in the drums" in warned.stderr
    assert "screw drives (they turn)" in warned.stderr
