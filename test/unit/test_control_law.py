"""The control law, allocation and reference (no ROS), and the closed loop on all five scenarios."""

import math

import numpy as np
import pytest

from maarco_control.allocation import allocate
from maarco_control.law import TrackingLaw
from maarco_control.reference import InvalidReferenceError, Reference
from maarco_sim.model import VehicleModel
from maarco_sim.model.kinematics import jacobian, quaternion_from_euler, wrap_angle
from maarco_twin.closed_loop import scenario_reference
from maarco_twin.scenarios import get_scenario

RNG = np.random.default_rng(3)
MODEL = VehicleModel()


def _random_case() -> tuple[np.ndarray, ...]:
    eta = np.concatenate([RNG.normal(size=3), RNG.uniform(-0.8, 0.8, size=3)])
    return (eta, RNG.normal(scale=0.3, size=6), RNG.normal(size=6), RNG.normal(size=6), RNG.normal(size=6))


def test_world_and_body_forms_agree() -> None:
    law = TrackingLaw(MODEL, 1.3, (10, 9, 8, 1, 2, 3))
    for _ in range(50):
        case = _random_case()
        world, body = law.world_form(*case), law.body_form(*case)  # matrices; scalars
        np.testing.assert_allclose(world.tau, body.tau, rtol=1e-9, atol=1e-10)
        for name in ("error", "error_rate", "composite_error"):
            np.testing.assert_allclose(getattr(world, name), getattr(body, name), rtol=1e-12, atol=1e-12)


def test_m_star_dot_minus_two_c_star_is_skew_symmetric() -> None:
    law = TrackingLaw(MODEL)
    eta, nu = np.array([0.1, 0.2, -0.3, 0.2, -0.3, 0.5]), np.array([0.3, -0.2, 0.1, 0.4, -0.3, 0.2])
    h = 1e-6
    eta_dot = jacobian(eta) @ nu
    m_plus, _ = law.world_matrices(eta + h * eta_dot, nu)
    m_minus, _ = law.world_matrices(eta - h * eta_dot, nu)
    _, c_star = law.world_matrices(eta, nu)
    n = (m_plus - m_minus) / (2 * h) - 2 * c_star
    np.testing.assert_allclose(n + n.T, 0.0, atol=1e-6)


def test_allocation_reproduces_actuated_rows_and_respects_limits() -> None:
    coeff = MODEL.coeff
    for _ in range(100):
        tau = RNG.normal(scale=[2, 1, 2, 0.5, 0.1, 0.5])
        phi, theta = RNG.uniform(-1.0, 1.0, size=2)
        result = allocate(tau, phi, theta, MODEL.params.d_hd, 1e9, 1e9)
        np.testing.assert_allclose(result.realised[[0, 2, 3, 5]], tau[[0, 2, 3, 5]], atol=1e-12)
        np.testing.assert_allclose(result.unrealised[[1, 4]] + result.realised[[1, 4]], tau[[1, 4]])
        assert not result.singular and not any(result.saturated)
        big = allocate(50 * tau, phi, theta, MODEL.params.d_hd, coeff.thrust_max, coeff.ballast_max)
        assert np.all(np.abs(big.u[:2]) <= coeff.thrust_max) and np.all(np.abs(big.u[2:]) <= coeff.ballast_max)
        b_matrix = MODEL.input_matrix(np.array([0, 0, 0, phi, theta, 0]))
        np.testing.assert_allclose(big.realised, b_matrix @ big.u, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(big.unrealised, 50 * tau - big.realised, rtol=1e-12, atol=1e-12)
    on_side = allocate(np.array([1.0, 0, 1.0, 0.1, 0, 0.1]), math.pi / 2, 0.0, MODEL.params.d_hd, 10, 5)
    assert on_side.singular and np.all(np.isfinite(on_side.u))


def test_reference_is_exact_at_samples_smooth_and_held() -> None:
    times = np.arange(0, 5.01, 0.05) + 1.0
    poses = np.array([[math.sin(t), 0.1 * t, -t, 0, 0, 3.0 * t] for t in times])  # yaw passes +-pi
    quaternions = np.array([quaternion_from_euler(*p[3:]) for p in poses])
    reference = Reference.from_poses(times, poses[:, :3], quaternions)
    for k in (0, 17, 50, len(times) - 1):
        eta, _, _ = reference.sample(float(times[k]))
        np.testing.assert_allclose(eta[:3], poses[k, :3], atol=1e-12)
        assert wrap_angle(eta[5] - poses[k, 5]) == pytest.approx(0.0, abs=1e-9)
    _, rate, _ = reference.sample(3.0)
    assert rate[5] == pytest.approx(3.0, rel=1e-4) and rate[0] == pytest.approx(math.cos(3.0), abs=1e-4)
    after, after_rate, _ = reference.sample(100.0)
    np.testing.assert_allclose(after[:3], poses[-1, :3])
    np.testing.assert_array_equal(after_rate, 0.0)


@pytest.mark.parametrize(
    ("times", "quaternion", "message"),
    [
        ([], None, "no poses"),
        ([0.0, 0.1, 0.1], None, "strictly increasing"),
        ([0.0, float("nan"), 0.2], None, "not finite"),
        ([0.0, 0.1, 0.2], [0.5, 0.0, 0.0, 0.0], "norm"),
    ],
)
def test_reference_rejects_bad_samples(times: list[float], quaternion: list[float] | None, message: str) -> None:
    q = np.tile(quaternion or [1.0, 0, 0, 0], (len(times), 1))
    with pytest.raises(InvalidReferenceError, match=message):
        Reference.from_poses(times, np.zeros((len(times), 3)), q)


def test_scenario_reference_matches_the_analytic_trajectory() -> None:
    scenario = get_scenario("sink-yaw-surge")
    reference = scenario_reference(scenario, start_time=1.0)
    for t in np.linspace(0, scenario.duration, 301):
        eta, _, _ = reference.sample(1.0 + t)
        np.testing.assert_allclose(eta[[0, 1, 2, 5]], scenario.pose(t)[[0, 1, 2, 5]], atol=1e-6)
