"""The `default` and `paper` presets do not change by one bit, on any x86-64 CPU: every scenario's
odometry (pose and velocity at each control cycle of the ROS-free closed loop, which lockstep and
headless reproduce bit for bit) hashed against recorded values.

The values were recorded on 2026-12-15, before the realism work. `paper`/`sink-surge-heave` was
recorded again on 2026-12-16, when the allocation's damped solution near the singularity went from
LAPACK (whose kernels differ in the last bit between AVX2 and AVX-512 CPUs) to closed-form scalar
arithmetic; docs/runtime.md says what is bit-identical where.

A failure here means the paper's physics or controller changed. Realism belongs behind its own
switches, off in these presets; change a value below only for a deliberate, documented change of
the default model.
"""

import hashlib
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import maarco_control.allocation
from maarco_control.allocation import DAMPING
from maarco_twin.closed_loop import run_closed_loop, scenario_configs
from maarco_twin.scenarios import get_scenario

FINGERPRINTS = {
    ("default", "surge"): "4215bf2d151f22b58bf3fa462551ec69",
    ("default", "heave"): "6d95f7a7914754bd99b6dd6fba14f03c",
    ("default", "yaw"): "fbeb5e666265e8fabdfd7ab3db77ca68",
    ("default", "sink-surge-heave"): "cc9c0ec19db505a26ddd50cf640d9db4",
    ("default", "sink-yaw-surge"): "df1f26166f3037c156d5fbf617196db8",
    ("paper", "surge"): "4215bf2d151f22b58bf3fa462551ec69",
    ("paper", "heave"): "6d95f7a7914754bd99b6dd6fba14f03c",
    ("paper", "yaw"): "fbeb5e666265e8fabdfd7ab3db77ca68",
    ("paper", "sink-surge-heave"): "33da094322fcff36f88facd21dbc7890",
    ("paper", "sink-yaw-surge"): "5bcc8e7243a399d60e5ed455a2c3322a",
}
# The least a CPU does: numpy's dispatch to its baseline (no AVX2, no AVX-512) and OpenBLAS's most
# basic x86-64 kernels. Naming a feature the CPU lacks is allowed, so this holds on any machine.
PORTABLE_DISPATCH = {
    "NPY_DISABLE_CPU_FEATURES": "X86_V3 X86_V4 AVX512_ICL AVX512_SPR",
    "OPENBLAS_CORETYPE": "Prescott",
}
ENVELOPE = 0.5  # [rad]: |pitch| past which a run has flipped (scoring's attitude envelope)


def odometry(preset: str, scenario: str) -> tuple[np.ndarray, np.ndarray]:
    """The control cycles' times [s] and [eta, nu] at each (rows), float64."""
    log = run_closed_loop(get_scenario(scenario), *scenario_configs(get_scenario(scenario), preset))
    return np.array(log.times), np.array([[*state.eta(), *state.velocity] for state in log.states])


def fingerprint(preset: str, scenario: str) -> str:
    """sha256 (first 32 hex digits) of the odometry's bytes, in order."""
    return hashlib.sha256(odometry(preset, scenario)[1].tobytes()).hexdigest()[:32]


@pytest.mark.parametrize(("preset", "scenario"), list(FINGERPRINTS))
def test_odometry_is_bit_identical_to_the_recorded_fingerprint(preset: str, scenario: str) -> None:
    assert fingerprint(preset, scenario) == FINGERPRINTS[(preset, scenario)]


def test_the_fingerprints_hold_with_the_cpus_vector_extensions_and_blas_kernels_switched_off() -> None:
    """The same hashes from a process whose numpy and OpenBLAS use only their portable code paths:
    what an AVX2 machine computes, an AVX-512 machine computes, and the reverse."""
    script = (
        "import json, sys; sys.path.insert(0, sys.argv[1]); from test_fingerprints import FINGERPRINTS, fingerprint;"
        "print(json.dumps([fingerprint(*key) for key in FINGERPRINTS]))"
    )
    env = {**os.environ, **PORTABLE_DISPATCH}
    done = subprocess.run(
        [sys.executable, "-c", script, os.path.dirname(__file__)],
        env=env,
        capture_output=True,
        text=True,
        timeout=240,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert dict(zip(FINGERPRINTS, json.loads(done.stdout), strict=True)) == FINGERPRINTS


def _lapack_damped_allocation(
    X: float, Z: float, K: float, N: float, e1: float, e3: float, d: float
) -> tuple[float, ...]:
    """allocation.damped_allocation as LAPACK solves it (the code before 2026-12-16): equal in exact
    arithmetic, different in the last bits."""
    rows = np.array([[1.0, 1.0, e1, e1], [0.0, 0.0, e3, e3], [0.0, 0.0, d * e3, -d * e3], [-d, d, -d * e1, d * e1]])
    normal = rows.T @ rows + DAMPING**2 * np.eye(4)
    return tuple(np.linalg.solve(normal, rows.T @ np.array([X, Z, K, N])).tolist())


def test_the_papers_flip_is_the_physics_and_not_the_rounding(monkeypatch: pytest.MonkeyPatch) -> None:
    """`paper`/`sink-surge-heave` flips; past its onset the motion is chaotic and any last-bit
    difference (another CPU's LAPACK, another order of operations) grows to centimetres. What holds
    across roundings: the run up to the onset, sample by sample, and the onset's time."""
    times, ours = odometry("paper", "sink-surge-heave")
    monkeypatch.setattr(maarco_control.allocation, "damped_allocation", _lapack_damped_allocation)
    _, theirs = odometry("paper", "sink-surge-heave")
    onset_ours = int(np.argmax(np.abs(ours[:, 4]) > ENVELOPE))
    onset_theirs = int(np.argmax(np.abs(theirs[:, 4]) > ENVELOPE))
    assert onset_ours > 0 and abs(times[onset_ours] - times[onset_theirs]) <= 0.1
    before = min(onset_ours, onset_theirs)
    assert np.max(np.linalg.norm(ours[:before, :3] - theirs[:before, :3], axis=1)) <= 1e-9
    assert np.max(np.abs(ours[:, 4])) > 1.5 and np.max(np.abs(theirs[:, 4])) > 1.5  # both flip over
    assert not np.array_equal(ours, theirs)  # the two roundings do differ after the onset
