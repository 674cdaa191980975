"""The `default` and `paper` presets do not change by one bit: every scenario's odometry (pose and
velocity at each control cycle of the ROS-free closed loop, which lockstep and headless reproduce
bit for bit) hashed against the values recorded on 2026-12-15, before the realism work.

A failure here means the paper's physics or controller changed. Realism belongs behind its own
switches, off in these presets; change a value below only for a deliberate, documented change of
the default model.
"""

import hashlib

import numpy as np
import pytest

from maarco_control.closed_loop import run_closed_loop
from maarco_control.scenarios import SCENARIOS
from maarco_control.tracker import Tracker
from maarco_sim.model import VehicleModel, VehicleParams

FINGERPRINTS = {
    ("default", "surge"): "4215bf2d151f22b58bf3fa462551ec69",
    ("default", "heave"): "6d95f7a7914754bd99b6dd6fba14f03c",
    ("default", "yaw"): "fbeb5e666265e8fabdfd7ab3db77ca68",
    ("default", "sink-surge-heave"): "cc9c0ec19db505a26ddd50cf640d9db4",
    ("default", "sink-yaw-surge"): "df1f26166f3037c156d5fbf617196db8",
    ("paper", "surge"): "4215bf2d151f22b58bf3fa462551ec69",
    ("paper", "heave"): "6d95f7a7914754bd99b6dd6fba14f03c",
    ("paper", "yaw"): "fbeb5e666265e8fabdfd7ab3db77ca68",
    ("paper", "sink-surge-heave"): "69b40f9fee18b8a71ca083a7100a5aa2",
    ("paper", "sink-yaw-surge"): "5bcc8e7243a399d60e5ed455a2c3322a",
}


def odometry_fingerprint(preset: str, scenario: str) -> str:
    """sha256 (first 32 hex digits) of [eta, nu] at every control cycle, float64, in order."""
    params = VehicleParams.preset(preset)
    log = run_closed_loop(SCENARIOS[scenario], VehicleModel(params), Tracker(VehicleModel(params)), start_time=1.0)
    data = np.array([[*state.eta(), *state.velocity] for state in log.states]).tobytes()
    return hashlib.sha256(data).hexdigest()[:32]


@pytest.mark.parametrize(("preset", "scenario"), list(FINGERPRINTS))
def test_odometry_is_bit_identical_to_the_recorded_fingerprint(preset: str, scenario: str) -> None:
    assert odometry_fingerprint(preset, scenario) == FINGERPRINTS[(preset, scenario)]
