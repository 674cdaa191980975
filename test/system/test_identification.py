"""Identification round trips (maarco_twin.identification), no ROS: excitation runs of a plant whose
coefficients differ from the defaults (drag +-30 %, added mass +-20 %, z_b 1.5 cm), identified
from the default starting values, noise-free and with the twin's sensor noise on every channel."""

import dataclasses
import math

import numpy as np
import pytest

from maarco_control.input_schedule import Excitation, excitation
from maarco_control.tracker import Tracker
from maarco_sim.model import VehicleModel, VehicleParams
from maarco_twin.closed_loop import run_closed_loop, scenario_configs
from maarco_twin.identification import (
    IdentificationError,
    Recording,
    Settings,
    identify,
    parameter_values,
    with_values,
)
from maarco_twin.replay import divergence, replay
from maarco_twin.scenarios import get_scenario

FIT = ("X_uu", "Z_ww", "K_pp", "N_rr", "X_udot", "Z_wdot", "K_pdot", "N_rdot", "z_b")
FACTORS = (1.3, 0.7, 1.2, 0.75, 1.2, 0.85, 1.15, 1.2)  # of the defaults; then z_b = 1.5 cm
DEFAULT = VehicleParams()
SCALED = [f * v for f, v in zip(FACTORS, parameter_values(DEFAULT, FIT), strict=False)]
TRUTH = with_values(DEFAULT, FIT, [*SCALED, 0.015])
POSE, VELOCITY = ("x", "y", "z", "roll", "pitch", "yaw"), ("u", "v", "w", "p", "q", "r")
# the twin's sensor noise (sim_node's figures): depth from 20 Pa, orientation, DVL, gyro density at 100 Hz
SIGMAS = {
    "x": 0.002,
    "y": 0.002,
    "z": 0.002,
    "roll": 0.01,
    "pitch": 0.01,
    "yaw": 0.01,
    "u": 0.005,
    "v": 0.005,
    "w": 0.005,
    "p": 3.4e-3,
    "q": 3.4e-3,
    "r": 3.4e-3,
}


def _excite(params: VehicleParams, seed: int, duration: float = 60.0, spec: Excitation | None = None) -> Recording:
    spec = spec or Excitation(duration=duration, seed=seed)
    schedule = excitation(spec, 10.0, 4.9)
    scenario = get_scenario("excite").with_inputs(schedule)
    tracker = Tracker(VehicleModel(params))
    tracker.play_schedule(schedule)
    sim, controller = scenario_configs(scenario)
    log = run_closed_loop(scenario, dataclasses.replace(sim, vehicle=params), controller, tracker=tracker)
    times = np.array(log.times)
    etas = log.etas()
    nus = np.array([s.velocity for s in log.states])
    inputs = np.array([s.u for s in log.steps])
    # the command sent at t_k is held over (t_k, t_k+1]: stamped at the end of that step, as DriveState is
    return Recording.from_states(f"excite-{seed}", times, etas, nus, times[1:], inputs[:-1])


@pytest.fixture(scope="module")
def recording() -> Recording:
    return _excite(TRUTH, seed=1)


def _noisy(recording: Recording, seed: int) -> Recording:
    rng = np.random.default_rng(seed)
    channels = {c: (t, v + rng.normal(0.0, SIGMAS[c], size=v.shape)) for c, (t, v) in recording.channels.items()}
    return dataclasses.replace(recording, channels=channels)


def _relative_errors(estimates: dict[str, float]) -> dict[str, float]:
    truth = dict(zip(FIT, parameter_values(TRUTH, FIT), strict=True))
    return {name: abs(estimates[name] / truth[name] - 1.0) for name in estimates}


def test_noise_free_ground_truth_recovers_every_coefficient_within_2_percent(recording: Recording) -> None:
    result = identify([recording], FIT, DEFAULT)
    errors = _relative_errors(result.estimates)
    assert max(errors.values()) < 0.02, errors
    assert max(_relative_errors(result.equation_error).values()) < 0.1  # the first estimate is close already
    assert not result.warnings
    assert all(after < 1e-3 * before for before, after in result.residual_rms.values())
    assert 1.0 <= result.condition_number < 100.0
    np.testing.assert_allclose(np.diag(result.correlation), 1.0)


def test_with_the_sensor_noise_model_every_coefficient_within_10_percent(recording: Recording) -> None:
    result = identify([_noisy(recording, seed=5)], FIT, DEFAULT)
    errors = _relative_errors(result.estimates)
    assert max(errors.values()) < 0.10, errors
    for name in FIT:  # the standard errors are honest: the truth within 4 of them
        truth = dict(zip(FIT, parameter_values(TRUTH, FIT), strict=True))[name]
        assert abs(result.estimates[name] - truth) < 4.0 * result.std_errors[name] + 1e-12, name


def test_a_held_out_run_replays_closer_with_the_fitted_parameters(recording: Recording) -> None:
    fitted = identify([_noisy(recording, seed=6)], FIT, DEFAULT).params
    held_out = _excite(TRUTH, seed=2, duration=20.0)
    t = held_out.grid
    eta, nu = (np.column_stack([held_out.channels[c][1] for c in group]) for group in (POSE, VELOCITY))
    off = {}
    for name, params in (("default", DEFAULT), ("fitted", fitted)):
        replayed = replay(VehicleModel(params), t, eta, nu, t[1:], held_out.inputs)
        off[name] = divergence(t, eta, replayed, 0.05).position_rms
    assert off["fitted"] < 0.2 * off["default"], off


def test_a_coefficient_the_data_does_not_excite_is_named() -> None:
    """Surge and heave only: the yaw damping is not determined by it."""
    surge_only = _excite(TRUTH, 1, spec=Excitation(duration=20.0, yaw=0.0, roll=0.0))
    result = identify([surge_only], ("X_uu", "N_rr"), TRUTH, Settings(max_evaluations=5))
    assert any(w.startswith("N_rr is not excited") for w in result.warnings), result.warnings
    assert not any(w.startswith("X_uu") for w in result.warnings)


@pytest.mark.parametrize(
    ("names", "message"),
    [
        (("X_uu", "Q_qq"), "cannot fit Q_qq: not a coefficient"),
        (("thrust_max",), "cannot fit thrust_max"),
        (("X_uu", "X_uu"), "give each quantity to fit once"),
        ((), "give each quantity to fit once, at least one"),
    ],
)
def test_a_bad_name_is_a_clear_error(recording: Recording, names: tuple[str, ...], message: str) -> None:
    with pytest.raises(IdentificationError, match=message):
        identify([recording], names, DEFAULT)


def test_too_little_data_is_a_clear_error(recording: Recording) -> None:
    eta, nu = (np.column_stack([recording.channels[c][1][:200] for c in group]) for group in (POSE, VELOCITY))
    short = Recording.from_states("short", recording.grid[:200], eta, nu, recording.grid[1:200], recording.inputs[:199])
    with pytest.raises(IdentificationError, match=r"too little data: 4.0 s; .* at least two windows of 5 s"):
        identify([short], ("X_uu",), DEFAULT)
    missing = dataclasses.replace(recording, channels={c: v for c, v in recording.channels.items() if c != "q"})
    with pytest.raises(IdentificationError, match="no q measurement"):
        identify([missing], ("X_uu",), DEFAULT)
    assert math.isfinite(recording.duration)
