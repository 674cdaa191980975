"""The screw drives (docs/realism.md): thrust from rotation and slip, no ROS."""

import math

import numpy as np
import pytest

from maarco_sim.model import VehicleModel
from maarco_sim.model.realism import RealismSettings
from maarco_sim.model.screw_drives import ScrewDrives, ScrewSettings, drum_inertia
from maarco_sim.simulator import Simulator

SETTINGS = ScrewSettings()
INERTIA = drum_inertia(1.2914, 0.0318)  # the paper's drive: m_hd [kg], r_hd [m]
SCREWS = ScrewDrives(SETTINGS, thrust_max=10.0, inertia=INERTIA)


@pytest.mark.parametrize("axial_speed", [-0.3, 0.0, 0.2])
def test_zero_thrust_at_zero_slip_and_none_at_rest(axial_speed: float) -> None:
    slip_free = axial_speed / SETTINGS.lead
    assert SCREWS.thrust(slip_free, axial_speed) == 0.0
    assert SCREWS.thrust(0.0, axial_speed) == 0.0  # no singularity at n = 0


def test_full_thrust_at_full_rate_standing_still() -> None:
    assert SCREWS.thrust(SETTINGS.n_max, 0.0) == pytest.approx(10.0)
    assert SCREWS.thrust(-SETTINGS.n_max, 0.0) == pytest.approx(-10.0)


def test_equal_thrusts_give_equal_and_opposite_reaction_torques() -> None:
    q_l, q_r = SCREWS.torques((3.0, 3.0), (0.1, 0.1))
    assert q_l == -q_r and q_l > 0.0
    assert q_l == pytest.approx(SCREWS.thrust(3.0, 0.1) * SETTINGS.lead / (2 * math.pi * SETTINGS.efficiency))
    turning = SCREWS.torques((4.0, 2.0), (0.1, 0.1))
    assert turning[0] + turning[1] > 0.0  # in a turn they do not cancel


@pytest.mark.parametrize("thrust", [-8.0, -0.5, 0.0, 0.3, 6.0])
@pytest.mark.parametrize("axial_speed", [-0.2, 0.0, 0.15])
def test_the_set_point_gives_the_commanded_thrust(thrust: float, axial_speed: float) -> None:
    n = SCREWS.set_point(thrust, axial_speed)
    if abs(n) < SETTINGS.n_max:
        assert SCREWS.thrust(n, axial_speed) == pytest.approx(thrust, abs=1e-12)
    else:  # beyond the motor: the most it can give
        assert abs(SCREWS.thrust(n, axial_speed)) < abs(thrust)


def test_the_motor_follows_its_set_point_with_its_time_constant_whatever_the_step() -> None:
    for h, steps in ((0.005, 30), (0.15, 1)):
        rates = (0.0, 0.0)
        for _ in range(steps):
            rates = SCREWS.next_rates(h, rates, (10.0, -10.0), (0.0, 0.0))
        assert rates[0] == pytest.approx(SETTINGS.n_max * (1 - math.exp(-1)), rel=1e-12)
        assert rates[1] == pytest.approx(-SETTINGS.n_max * (1 - math.exp(-1)), rel=1e-12)
    assert SCREWS.next_rates(0.1, rates, (5.0, 5.0), (0.0, 0.0), stopped=(True, False))[0] == 0.0


def test_the_screws_cap_the_speed_at_their_slip_free_rate() -> None:
    sim = Simulator(VehicleModel(), np.zeros(6), 0, 0.005, 100.0, None, RealismSettings(screws=SETTINGS))
    sim.command([10.0, 10.0, 0.0, 0.0])
    sim.advance(20_000_000_000)
    assert sim.screw_rates == pytest.approx([SETTINGS.n_max] * 2)
    assert sim.state.velocity[0] < SETTINGS.n_max * SETTINGS.lead  # 0.5 m/s at the defaults


def test_the_simulator_with_screws_settles_on_the_commanded_thrust() -> None:
    model = VehicleModel()
    sim = Simulator(model, np.zeros(6), 0, 0.005, 100.0, None, RealismSettings(screws=SETTINGS))
    sim.command([0.05, 0.05, 0.0, 0.0])
    sim.advance(60_000_000_000)  # to the terminal speed: thrust = drag
    assert sim.applied[:2] == pytest.approx([0.05, 0.05], rel=5e-3)  # (still closing in as 1/t)
    drag = -model.coeff.X_uu * sim.state.velocity[0] ** 2
    assert drag == pytest.approx(0.1, rel=1e-2)
    n = sim.screw_rates
    assert n[0] == n[1] and n[0] > sim.state.velocity[0] / SETTINGS.lead  # it slips
    assert abs(sim.state.velocity[3]) < 1e-9  # the reaction torques cancel


def test_the_set_point_moves_continuously_through_zero_thrust() -> None:
    """Moving forward at 0.2 m/s (slip-free at 2 rev/s), a small braking thrust slows the screw."""
    rates = [SCREWS.set_point(thrust, 0.2) for thrust in (-0.01, 0.0, 0.01)]
    assert rates[0] < rates[1] < rates[2] and rates[1] == pytest.approx(2.0) and rates[2] - rates[0] < 0.05


def test_without_a_torque_limit_the_motor_follows_its_lag_whatever_the_load() -> None:
    free = SCREWS.next_rates(0.005, (0.0, 1.0), (10.0, -10.0), (0.0, 0.0), loads=(5.0, -5.0))
    assert free == SCREWS.next_rates(0.005, (0.0, 1.0), (10.0, -10.0), (0.0, 0.0))


def test_at_its_torque_limit_the_motor_spins_up_no_faster_and_a_load_beyond_it_slows_the_screw() -> None:
    """A drum J = m_hd r_hd^2 / 2 spun from rest toward n_max: within 0.05 N m it gains at most
    0.05 / (2 pi J) = 12 rev/s^2, where the lag alone would ask 5 / 0.15 = 33; held at 3 rev/s
    against 0.08 N m it slows at (0.08 - 0.05) / (2 pi J)."""
    h, limit = 0.005, 0.05
    screws = ScrewDrives(ScrewSettings(torque_max=limit), thrust_max=10.0, inertia=INERTIA)
    most = h * limit / (2 * math.pi * INERTIA)  # [rev/s] a step
    rates = (0.0, 0.0)
    for _ in range(20):
        before = rates
        rates = screws.next_rates(h, rates, (0.0, 0.0), (0.0, 0.0), rate_commands=(5.0, -5.0))
        assert rates[0] - before[0] == pytest.approx(most, rel=1e-12) and before[1] - rates[1] == pytest.approx(most)
    held = screws.next_rates(h, (3.0, 3.0), (0.0, 0.0), (0.0, 0.0), rate_commands=(3.0, 3.0), loads=(0.08, 0.03))
    assert held[0] == pytest.approx(3.0 - h * 0.03 / (2 * math.pi * INERTIA), rel=1e-12)
    assert held[1] == 3.0  # within its torque: the lag's rate, exactly


def test_sim_nodes_screw_torque_max_reaches_the_screws_and_a_bad_one_is_refused() -> None:
    from maarco_sim.model import ParameterError
    from maarco_sim.settings import realism_settings
    from maarco_sim.sim_config import SimConfig

    unset = realism_settings(SimConfig.from_values({"preset": "realistic"})).screws
    assert unset is not None and unset.torque_max is None
    limited = realism_settings(SimConfig.from_values({"preset": "realistic", "screw_torque_max": 0.6})).screws
    assert limited is not None and limited.torque_max == 0.6
    with pytest.raises(ParameterError, match="screw_torque_max"):
        SimConfig.from_values({"preset": "realistic", "screw_torque_max": -0.1})
