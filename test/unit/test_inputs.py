"""The controller's direct inputs without ROS: the goal planner, the velocity reference, the
tracker's modes and the input checks, and a goal and a velocity command followed in closed loop."""

import math

import numpy as np
import pytest

from maarco_control import inputs
from maarco_control.allocation import allocate
from maarco_control.conversions import plan_path_bytes
from maarco_control.goal_planner import MINIMUM_JERK_PEAK, GoalLimits, plan_to_goal
from maarco_control.tracker import Mode, Tracker
from maarco_control.velocity_reference import BodyVelocity, VelocityReference
from maarco_sim.model import VehicleModel
from maarco_sim.model.kinematics import jacobian, wrap_angle
from maarco_sim.simulator import Simulator

LIMITS = GoalLimits(max_speed=0.2, max_angular_rate=0.2, min_duration=1.0, turn_distance=0.05, sample_period=0.1)
MODEL = VehicleModel()
CONTROL_PERIOD_NS = 20_000_000


def _rates(times: np.ndarray, etas: np.ndarray) -> np.ndarray:
    return np.diff(etas, axis=0) / np.diff(times)[:, None]


def test_a_goal_ahead_and_deeper_is_one_minimum_jerk_leg_within_the_speed_limit() -> None:
    goal = np.array([0.5, 0.0, -0.3, 0.0, 0.0, 0.0])
    plan = plan_to_goal(10.0, np.zeros(6), np.zeros(6), goal, LIMITS)
    assert len(plan.legs) == 1
    assert plan.duration == pytest.approx(MINIMUM_JERK_PEAK * math.hypot(0.5, 0.3) / 0.2)
    np.testing.assert_allclose(plan.etas[0], np.zeros(6), atol=1e-15)
    np.testing.assert_allclose(plan.etas[-1], goal, atol=1e-12)
    speeds = np.linalg.norm(_rates(plan.times, plan.etas)[:, :3], axis=1)
    assert speeds.max() <= 0.2 and speeds.max() > 0.19  # the peak reaches the limit, and no more
    assert np.all(np.diff(plan.times) <= LIMITS.sample_period + 1e-12) and plan.times[0] == 10.0


def test_a_goal_to_the_side_turns_to_face_it_goes_and_turns_to_its_heading() -> None:
    goal = np.array([0.0, 1.0, 0.0, 0.0, 0.0, math.pi])
    plan = plan_to_goal(0.0, np.zeros(6), np.zeros(6), goal, LIMITS)
    assert len(plan.legs) == 3
    facing, arrived = plan.legs[0].end, plan.legs[1].end
    assert facing[5] == pytest.approx(math.pi / 2) and facing[:3].tolist() == [0.0, 0.0, 0.0]
    np.testing.assert_allclose(arrived[:3], goal[:3])
    assert wrap_angle(plan.etas[-1][5] - math.pi) == pytest.approx(0.0, abs=1e-12)
    # on every leg the motion is along the heading: no sway is asked for
    for eta, rate in zip(plan.etas[:-1], _rates(plan.times, plan.etas), strict=True):
        sway = -math.sin(eta[5]) * rate[0] + math.cos(eta[5]) * rate[1]
        assert abs(sway) < 0.02
    assert max(abs(r) for r in _rates(plan.times, plan.etas)[:, 5]) <= 0.2


def test_a_goal_behind_is_reached_reversing_and_a_plan_from_speed_starts_at_that_speed() -> None:
    plan = plan_to_goal(0.0, np.zeros(6), np.zeros(6), np.array([-1.0, 0.0, 0.0, 0.0, 0.0, 0.0]), LIMITS)
    assert len(plan.legs) == 1  # no turn: it backs up
    moving = np.array([0.1, 0.0, 0.0, 0.0, 0.0, 0.0])
    plan = plan_to_goal(0.0, np.zeros(6), moving, np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]), LIMITS)
    assert _rates(plan.times[:2], plan.etas[:2])[0][0] == pytest.approx(0.1, rel=0.05)
    here = plan_to_goal(0.0, np.zeros(6), np.zeros(6), np.zeros(6), LIMITS)
    assert len(here.legs) == 0 and len(here.times) == 1  # the goal is where it is: a hold
    nearly_ahead = np.array([0.5, 1e-5, 0.0, 0.0, 0.0, 0.0])  # a 20 urad turn is folded into the leg
    assert len(plan_to_goal(0.0, np.zeros(6), np.zeros(6), nearly_ahead, LIMITS).legs) == 1


def test_a_plan_is_followed_as_its_path_carries_it() -> None:
    plan = plan_to_goal(1.0, np.zeros(6), np.zeros(6), np.array([0.5, 0.2, -0.3, 0.0, 0.0, 1.0]), LIMITS)
    data, reference, poses = plan_path_bytes(plan)
    assert poses.frame_id == "odom" and len(poses.stamps_ns) == len(plan.times)
    np.testing.assert_allclose(reference.sample(plan.times[-1] + 1.0)[0], plan.etas[-1], atol=1e-9)
    assert reference.start_time == pytest.approx(1.0) and len(data) > 64 * len(plan.times)


def test_velocity_reference_integrates_the_command_exactly_and_stops_at_the_timeout() -> None:
    reference = VelocityReference(0.0, np.array([1.0, 2.0, -1.0, 0.1, 0.2, 0.5]), timeout=0.5)
    eta_d, rate, _ = reference.sample(0.0)
    assert eta_d.tolist() == [1.0, 2.0, -1.0, 0.0, 0.0, 0.5] and not rate.any()  # levelled, holding
    reference.command(0.0, BodyVelocity(surge=0.1, heave=-0.05, yaw_rate=0.2))
    for k in range(1, 11):
        reference.command(0.1 * k, BodyVelocity(surge=0.1, heave=-0.05, yaw_rate=0.2))
    eta_d, rate, acceleration = reference.sample(1.0)
    psi = 0.5 + 0.2 * 1.0
    assert eta_d[5] == pytest.approx(psi)
    assert eta_d[0] == pytest.approx(1.0 + 0.1 / 0.2 * (math.sin(psi) - math.sin(0.5)))
    assert eta_d[1] == pytest.approx(2.0 - 0.1 / 0.2 * (math.cos(psi) - math.cos(0.5)))
    assert eta_d[2] == pytest.approx(-1.0 - 0.05)
    assert rate.tolist() == pytest.approx([0.1 * math.cos(psi), 0.1 * math.sin(psi), -0.05, 0, 0, 0.2])
    assert acceleration[:2].tolist() == pytest.approx([-0.02 * math.sin(psi), 0.02 * math.cos(psi)])
    held, held_rate, _ = reference.sample(3.0)  # timed out at 1.5 s
    assert held[5] == pytest.approx(0.5 + 0.2 * 1.5) and not held_rate.any() and not reference.active
    assert reference.sample(10.0)[0].tolist() == held.tolist()


def test_a_wrench_is_allocated_until_it_times_out_then_the_tracker_holds_where_it_is() -> None:
    tracker = Tracker(MODEL, input_timeout=0.5)
    eta, nu = np.array([0.1, 0.0, -0.2, 0.05, -0.02, 0.3]), np.zeros(6)
    assert tracker.update(0.0, eta, nu).mode == Mode.HOLD
    wrench = np.array([2.0, 0.0, 0.5, 0.01, 0.0, -0.05])
    tracker.command_wrench(0.0, wrench)
    step = tracker.update(0.2, eta, nu)
    coeff = MODEL.coeff
    expected = allocate(wrench, eta[3], eta[4], MODEL.params.d_hd, coeff.thrust_max, coeff.ballast_max)
    assert step.mode == Mode.WRENCH and step.u.tolist() == expected.u.tolist()
    assert step.law.tau.tolist() == wrench.tolist() and not step.law.error.any()
    moved = eta + 0.1
    step = tracker.update(0.6, moved, nu)  # 0.6 s after the wrench: timed out
    assert step.mode == Mode.HOLD and step.desired[0].tolist() == moved.tolist() and step.has_reference


def test_the_newest_input_wins() -> None:
    tracker = Tracker(MODEL)
    eta, nu = np.zeros(6), np.zeros(6)
    tracker.command_velocity(0.0, BodyVelocity(0.1, 0.0, 0.0))
    assert tracker.update(0.0, eta, nu).mode == Mode.VELOCITY
    _, reference, _ = plan_path_bytes(plan_to_goal(0.02, eta, nu, np.array([0.5, 0, 0, 0, 0, 0]), LIMITS))
    tracker.set_reference(reference, Mode.GOAL)
    assert tracker.update(0.04, eta, nu).mode == Mode.GOAL
    tracker.command_wrench(0.06, np.zeros(6))
    assert tracker.update(0.06, eta, nu).mode == Mode.WRENCH


def _closed_loop(tracker: Tracker, seconds: float, before_step=None) -> Simulator:  # type: ignore[no-untyped-def]
    sim = Simulator(MODEL, np.zeros(6), 0, 0.01, 0.5, None)
    for _ in range(round(seconds * 1e9 / CONTROL_PERIOD_NS)):
        t = sim.time_ns * 1e-9
        if before_step is not None:
            before_step(t)
        state = sim.state
        sim.command(tracker.update(t, state.eta(), state.velocity).u.tolist())
        sim.advance(CONTROL_PERIOD_NS)
    return sim


def test_a_goal_half_a_metre_ahead_and_30_cm_deeper_is_reached_by_its_end_plus_2_s() -> None:
    goal = np.array([0.5, 0.0, -0.3, 0.0, 0.0, 0.0])
    _, reference, _ = plan_path_bytes(plan_to_goal(0.0, np.zeros(6), np.zeros(6), goal, LIMITS))
    tracker = Tracker(MODEL)
    tracker.set_reference(reference, Mode.GOAL)
    eta = _closed_loop(tracker, reference.end_time + 2.0).state.eta()
    assert np.linalg.norm(eta[:3] - goal[:3]) < 0.01
    assert np.max(np.abs(eta[3:])) < 0.01


def test_a_goal_to_the_side_is_reached_too() -> None:
    goal = np.array([0.0, 0.6, -0.2, 0.0, 0.0, -0.5])
    _, reference, _ = plan_path_bytes(plan_to_goal(0.0, np.zeros(6), np.zeros(6), goal, LIMITS))
    tracker = Tracker(MODEL)
    tracker.set_reference(reference, Mode.GOAL)
    eta = _closed_loop(tracker, reference.end_time + 2.0).state.eta()
    assert np.linalg.norm(eta[:3] - goal[:3]) < 0.01 and abs(wrap_angle(eta[5] - goal[5])) < 0.01


def test_cmd_vel_for_5_s_moves_half_a_metre_then_holds() -> None:
    tracker = Tracker(MODEL, input_timeout=0.5)

    def teleop(t: float) -> None:  # 20 Hz for 5 s, then a stop, as a teleop sends
        if round(t * 50) % 2 == 0 and t < 5.0 - 1e-9:
            tracker.command_velocity(t, BodyVelocity(0.1, 0.0, 0.0))
        elif round(t * 50) == 250:
            tracker.command_velocity(t, BodyVelocity(0.0, 0.0, 0.0))

    sim = _closed_loop(tracker, 12.0, teleop)
    eta = sim.state.eta()
    assert eta[0] == pytest.approx(0.5, abs=0.02) and abs(eta[1]) < 0.01 and abs(eta[5]) < 0.01
    assert np.linalg.norm(sim.state.velocity) < 1e-3  # holding


def test_input_checks_name_the_problem() -> None:
    with pytest.raises(inputs.InvalidInputError, match="frame_id is 'map'"):
        inputs.goal_pose("map", (0, 0, 0), (0, 0, 0, 1), "odom")
    with pytest.raises(inputs.InvalidInputError, match="position is not finite"):
        inputs.goal_pose("odom", (math.nan, 0, 0), (0, 0, 0, 1), "odom")
    with pytest.raises(inputs.InvalidInputError, match="norm 0, not 1"):
        inputs.goal_pose("odom", (0, 0, 0), (0, 0, 0, 0), "odom")
    with pytest.raises(inputs.InvalidInputError, match="linear is not finite"):
        inputs.body_velocity((math.inf, 0, 0), (0, 0, 0), 0.2, 0.2)
    velocity, notes = inputs.body_velocity((0.5, 0.1, 0.0), (0.0, 0.0, -0.1), 0.2, 0.2)
    assert velocity == BodyVelocity(0.2, 0.0, -0.1)
    assert notes == ["linear.y ignored (sway, roll and pitch rates are not commanded)", "linear.x 0.5 clipped to 0.2"]
    with pytest.raises(inputs.InvalidInputError, match="torque is not finite"):
        inputs.body_wrench("base_link", (0, 0, 0), (0, math.nan, 0), "base_link")
    with pytest.raises(inputs.InvalidInputError, match="frame_id is 'odom', expected 'base_link'"):
        inputs.body_wrench("odom", (0, 0, 0), (0, 0, 0), "base_link")
    assert inputs.body_wrench("", (1, 2, 3), (4, 5, 6), "base_link").tolist() == [1, 2, 3, 4, 5, 6]


def test_mode_numbers_are_the_messages() -> None:
    from maarco_msgs.msg import TrackingStatus

    for mode in Mode:
        assert getattr(TrackingStatus, f"MODE_{mode.name}") == mode.value


def test_the_plan_starts_from_the_world_rates() -> None:
    eta = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.4])
    nu = np.array([0.1, 0.0, 0.0, 0.0, 0.0, 0.0])
    plan = plan_to_goal(0.0, eta, jacobian(eta) @ nu, np.array([2.0, 1.0, 0.0, 0.0, 0.0, 0.4]), LIMITS)
    assert plan.legs[0].start_rate[:2].tolist() == pytest.approx([0.1 * math.cos(0.4), 0.1 * math.sin(0.4)])


def test_the_controller_can_carry_the_drums_water_in_its_model() -> None:
    tracker = Tracker(MODEL)
    tracker.set_water_fill(0.5)
    assert tracker.law.model.coeff == MODEL.coeff  # half full: the paper's trim
    tracker.set_water_fill(1.0)
    p = MODEL.params
    litre = p.rho * math.pi * p.r_hd**2 * p.l_hd  # a full drum's water [kg]
    heavier = tracker.law.model
    assert heavier.coeff.m_T == pytest.approx(MODEL.coeff.m_T + litre)
    assert heavier.coeff.weight * heavier.params.z_b == pytest.approx(MODEL.coeff.weight * p.z_b)  # B z_b kept
    assert tracker.model is MODEL  # the allocation's limits and arm stay
