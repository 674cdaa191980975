"""Physics facts of the model and its integrator (no ROS)."""

import math

import numpy as np
import pytest

from maarco_sim.model import (
    Integrator,
    NonFiniteStateError,
    VehicleModel,
    VehicleParams,
    VehicleState,
)
from maarco_sim.model.kinematics import jacobian

RNG = np.random.default_rng(7)
NO_DRAG = VehicleParams(c_dn=0.0, c_ao=0.0, c_d_hd=0.0)


def _random_state() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    eta = np.concatenate([RNG.normal(size=3), RNG.uniform(-0.6, 0.6, size=3)])
    return eta, RNG.normal(scale=0.3, size=6), RNG.normal(scale=2.0, size=4)


def test_mass_matrix_symmetric_positive_definite() -> None:
    mass = VehicleModel().mass_matrix()
    np.testing.assert_array_equal(mass, mass.T)
    assert np.all(np.linalg.eigvalsh(mass) > 0)


def test_coriolis_matrix_skew_symmetric() -> None:
    model = VehicleModel()
    for _ in range(20):
        c = model.coriolis_matrix(RNG.normal(size=6))
        np.testing.assert_allclose(c + c.T, 0.0, atol=1e-15)


def test_scalar_acceleration_equals_the_matrix_equation() -> None:
    model = VehicleModel(VehicleParams(linear_damping=(-0.1, -0.2, -0.3, -0.01, -0.02, -0.03)))
    for _ in range(50):
        eta, nu, u = _random_state()
        rhs = (
            model.input_matrix(eta) @ u
            - model.coriolis_matrix(nu) @ nu
            - model.damping_matrix(nu) @ nu
            - model.restoring_forces(eta)
        )
        np.testing.assert_allclose(
            model.acceleration(eta, nu, u), np.linalg.solve(model.mass_matrix(), rhs), rtol=1e-12, atol=1e-12
        )


def test_scalar_inverse_dynamics_equals_the_matrix_equation() -> None:
    model = VehicleModel(VehicleParams(linear_damping=(-0.1, -0.2, -0.3, -0.01, -0.02, -0.03), z_b=0.01))
    for _ in range(50):
        eta, nu, _ = _random_state()
        nu_r, nu_r_dot = RNG.normal(size=6), RNG.normal(size=6)
        expected = (
            model.mass_matrix() @ nu_r_dot
            + model.coriolis_matrix(nu) @ nu_r
            + model.damping_matrix(nu) @ nu
            + model.restoring_forces(eta)
        )
        ct = math.cos(eta[4])
        up = (-math.sin(eta[4]), ct * math.sin(eta[3]), ct * math.cos(eta[3]))
        tau = model.inverse_dynamics(up, nu.tolist(), nu_r.tolist(), nu_r_dot.tolist())
        np.testing.assert_allclose(tau, expected, rtol=1e-12, atol=1e-12)


def _energy(model: VehicleModel, state: VehicleState) -> float:
    nu = state.velocity
    return 0.5 * nu @ model.mass_matrix() @ nu + model.potential_energy(state.eta())


@pytest.mark.parametrize("z_b", [0.0, 0.01])
def test_energy_conserved_without_drag_and_input(z_b: float) -> None:
    model = VehicleModel(NO_DRAG.replace(z_b=z_b))
    integrator = Integrator(model, dt=0.005)
    state = VehicleState.from_pose([0, 0, 0, 0.3, -0.2, 1.0], [0.2, -0.1, 0.05, 0.3, -0.2, 0.4])
    start = _energy(model, state)
    for _ in range(40):  # 40 x 0.5 s = 20 s
        state = integrator.step(state, [0, 0, 0, 0], duration=0.5)
        assert _energy(model, state) == pytest.approx(start, rel=1e-6)


def test_energy_only_decreases_with_drag() -> None:
    model = VehicleModel()
    integrator = Integrator(model)
    state = VehicleState.from_pose([0, 0, 0, 0.3, -0.2, 1.0], [0.2, -0.1, 0.05, 0.3, -0.2, 0.4])
    energy = _energy(model, state)
    for _ in range(400):
        state = integrator.step(state, [0, 0, 0, 0], duration=0.05)
        new_energy = _energy(model, state)
        assert new_energy <= energy + 1e-15
        energy = new_energy
    assert energy < 0.1 * _energy(
        model, VehicleState.from_pose([0, 0, 0, 0.3, -0.2, 1.0], [0.2, -0.1, 0.05, 0.3, -0.2, 0.4])
    )


def test_neutral_vehicle_at_rest_stays_at_rest() -> None:
    integrator = Integrator(VehicleModel())
    state = VehicleState.from_pose([1.0, -2.0, -3.0, 0.0, 0.0, 0.7])
    after = integrator.step(state, [0, 0, 0, 0], duration=10.0)
    np.testing.assert_allclose(after.eta(), state.eta(), atol=1e-14)
    np.testing.assert_allclose(after.velocity, 0.0, atol=1e-14)


def test_terminal_surge_speed_matches_closed_form() -> None:
    model = VehicleModel()
    thrust = (1.0, 1.0)
    state = Integrator(model).step(VehicleState.from_pose([0] * 6), [*thrust, 0, 0], duration=30.0)
    expected = math.sqrt(sum(thrust) / -model.coefficients()["X_uu"])
    assert state.velocity[0] == pytest.approx(expected, rel=1e-6)
    np.testing.assert_allclose(state.velocity[1:], 0.0, atol=1e-9)


def test_heeled_vehicle_rights_itself() -> None:
    integrator = Integrator(VehicleModel())
    state = VehicleState.from_pose([0, 0, 0, 0.4, -0.3, 0.0])
    attitudes = []
    for _ in range(600):  # 60 s; quadratic drag damps the oscillation about upright
        state = integrator.step(state, [0, 0, 0, 0], duration=0.1)
        attitudes.append(state.eta()[3:5])
    last_10_s = np.abs(np.array(attitudes[-100:]))
    assert last_10_s[:, 0].max() < 0.25 * 0.4 and last_10_s[:, 1].max() < 0.25 * 0.3


def test_positions_follow_the_body_velocity_in_world_frame() -> None:
    # Yawed by +90 deg, surging forward moves the vehicle along world +y (ENU, z up).
    state = VehicleState.from_pose([0, 0, 0, 0, 0, math.pi / 2], [0.1, 0, 0, 0, 0, 0])
    after = Integrator(VehicleModel(NO_DRAG)).step(state, [0, 0, 0, 0], duration=1.0)
    np.testing.assert_allclose(after.position, [0.0, 0.1, 0.0], atol=1e-12)
    # Positive ballast on both drives lifts the vehicle (world +z).
    lifted = Integrator(VehicleModel()).step(VehicleState.from_pose([0] * 6), [0, 0, 1, 1], duration=1.0)
    assert lifted.position[2] > 0.01


def test_rk4_error_falls_at_fourth_order() -> None:
    # Smooth dynamics (|v| v drag has a kink at zero speed, which caps any method's order there).
    model = VehicleModel(NO_DRAG.replace(linear_damping=(-1.0, -2.0, -2.0, -0.1, -0.1, -0.1)))
    start = VehicleState.from_pose([0, 0, 0, 0.3, -0.2, 1.0], [0.3, -0.1, 0.1, 0.5, -0.4, 0.6])
    u = [2.0, -1.0, 1.5, -0.5]
    reference = Integrator(model, dt=0.5e-3).step(start, u, duration=2.0).as_list()
    errors = []
    for dt in (0.04, 0.02, 0.01):
        result = Integrator(model, dt=dt).step(start, u, duration=2.0).as_list()
        errors.append(np.max(np.abs(np.subtract(result, reference))))
    orders = [math.log2(errors[i] / errors[i + 1]) for i in range(2)]
    assert all(3.6 < order < 4.4 for order in orders), (errors, orders)


def test_non_finite_input_or_state_raises() -> None:
    integrator = Integrator(VehicleModel())
    state = VehicleState.from_pose([0] * 6)
    with pytest.raises(NonFiniteStateError, match="finite"):
        integrator.step(state, [float("nan"), 0, 0, 0])
    with pytest.raises(NonFiniteStateError, match="non-finite"):
        integrator.step(VehicleState.from_pose([0] * 6, [1e200, 0, 0, 0, 0, 0]), [0, 0, 0, 0])
    with pytest.raises(ValueError, match="eta"):
        VehicleState.from_pose([0, 0, float("nan"), 0, 0, 0])


def test_jacobian_maps_body_to_world_rates() -> None:
    eta = np.array([0, 0, 0, 0.1, 0.2, 0.3])
    j = jacobian(eta)
    assert j.shape == (6, 6)
    np.testing.assert_allclose(j[:3, :3] @ j[:3, :3].T, np.eye(3), atol=1e-15)


def test_actuator_lag_and_rate_limit() -> None:
    from maarco_sim.model import ActuatorDynamics, Actuators

    coeff = VehicleModel().coeff
    lagged = Actuators(coeff, ActuatorDynamics(thrust_time_constant=0.5, ballast_time_constant=2.0))
    for _ in range(100):  # 0.5 s = one thrust time constant
        applied = lagged.update([1.0, -1.0, 1.0, 1.0], 0.005)
    assert applied[0] == pytest.approx(1.0 - math.exp(-1.0), rel=1e-9)
    assert applied[1] == pytest.approx(-(1.0 - math.exp(-1.0)), rel=1e-9)
    assert applied[2] == pytest.approx(1.0 - math.exp(-0.25), rel=1e-9)
    limited = Actuators(coeff, ActuatorDynamics(thrust_rate_limit=2.0))
    for _ in range(50):  # 0.25 s at 2 N/s
        applied = limited.update([5.0, 0.0, 3.0, 0.0], 0.005)
    assert applied[0] == pytest.approx(0.5) and applied[2] == 3.0  # ballast has no rate limit here
    assert Actuators(coeff).update([1.0, 2.0, 3.0, 4.0], 0.005) == [1.0, 2.0, 3.0, 4.0]  # ideal by default
    with pytest.raises(ValueError, match="thrust_time_constant"):
        ActuatorDynamics(thrust_time_constant=-1.0)


def test_a_step_that_is_not_finite_holds_the_state_and_time_moves_on() -> None:
    """sim_node's policy, in Simulator.step: the state kept, the clock advanced, the error returned."""
    from maarco_sim.simulator import Simulator

    sim = Simulator(VehicleModel(), [0.0] * 6, 1_000_000_000, initial_velocity=[1e200, 0, 0, 0, 0, 0])
    before = sim.state.as_list()
    error = sim.step(20_000_000)
    assert isinstance(error, NonFiniteStateError) and sim.failed_steps == 1
    assert sim.state.as_list() == before and sim.time_ns == 1_020_000_000
    healthy = Simulator(VehicleModel(), [0.0] * 6, 0)
    assert healthy.step(20_000_000) is None and healthy.failed_steps == 0 and healthy.time_ns == 20_000_000
