"""The paper's pitch actuator, a mass sliding in the console (docs/realism.md), against closed
forms computed here: the static trim, the energy balance with the servo's work, and the commands'
limits; no ROS."""

import math

import numpy as np
import pytest

from maarco_sim.model import VehicleModel, VehicleParams
from maarco_sim.model.batch import CompiledVehicle
from maarco_sim.model.realism import RealismSettings
from maarco_sim.model.sliding_mass import SlidingMassSettings
from maarco_sim.model.water_ballast import PumpSettings, WaterBallastModel
from maarco_sim.simulator import Simulator

SERVO = SlidingMassSettings()
DAMPED = VehicleParams(linear_damping=(-2.0, -2.0, -2.0, -0.5, -0.5, -0.5))  # settles in seconds


def _simulator(params: VehicleParams = DAMPED) -> Simulator:
    return Simulator(VehicleModel(params), np.zeros(6), 0, 0.005, 1000.0, None, RealismSettings(sliding_mass=SERVO))


@pytest.mark.parametrize("x_s", [0.02, 0.05, 0.08, -0.08])
def test_at_rest_the_vehicle_pitches_to_put_the_cg_under_the_cb(x_s: float) -> None:
    """tan(theta) = (m_s x_s / m) / z_b: about 26 degrees nose down at x_max with z_b = 1 cm."""
    sim = _simulator()
    assert sim.command_sliding_mass(x_s)
    sim.advance(60_000_000_000)
    p, m = DAMPED, VehicleModel(DAMPED).coeff.m_T
    expected = math.atan((p.m_s * x_s / m) / p.z_b)
    assert sim.state.eta()[4] == pytest.approx(expected, abs=1e-6)
    assert sim.sliding_mass[0] == pytest.approx(x_s, abs=1e-9)
    if abs(x_s) == p.x_s_max:
        assert math.degrees(abs(expected)) == pytest.approx(26.4, abs=0.1)


def test_with_drag_off_the_energy_changes_by_the_servos_work() -> None:
    """E(t) - E(0) = the integral of F_s v_s, F_s = m_s (a_x + g e_x): the force the servo puts on the
    mass along body x, a_x the mass's absolute acceleration along it (sliding_mass.py)."""
    params = VehicleParams(c_dn=0.0, c_ao=0.0, c_d_hd=0.0)
    model = VehicleModel(params)
    realism = RealismSettings(sliding_mass=SERVO)
    vehicle = CompiledVehicle(model, realism)
    plant = WaterBallastModel(model, PumpSettings(), water=False, sliding_mass=SERVO)
    half = np.array([0.5, 0.5]) * plant.v_cyl
    x = vehicle.initial_state(np.array([0.0, 0.0, 0.0, 0.1, -0.2, 0.3]), np.array([0.1, 0.0, 0.05, 0.2, -0.1, 0.3]))
    u, still, h = np.zeros(4), np.zeros(3), 0.001

    def energy_and_power(x: np.ndarray) -> tuple[float, float]:
        up = np.array(
            [2 * (x[4] * x[6] - x[3] * x[5]), 2 * (x[5] * x[6] + x[3] * x[4]), 1 - 2 * (x[4] ** 2 + x[5] ** 2)]
        )
        d = vehicle.derivative(x, u, still)
        _, _, w, _, q, r = x[7:13]
        x_s, v_s, a_s = x[17], x[18], d[18]
        a_x = d[7] + (q * w - r * x[8]) - x_s * (q * q + r * r) + a_s
        force = params.m_s * (a_x + params.g * up[0])
        return plant.energy(x[2], up, x[7:13], half, x_s, v_s), force * v_s

    start, _ = energy_and_power(x)
    work = 0.0
    for k in range(0, 4000, 2):  # 4 s: out to the front end, then back past the middle
        vehicle.set_mass_command(0.08 if k < 1500 else -0.05)  # Simpson's rule over two steps of one set-point
        powers = [energy_and_power(x)[1]]
        for _ in range(2):
            x = vehicle.step(x, u, h, still)
            energy, power = energy_and_power(x)
            powers.append(power)
        work += h / 3.0 * (powers[0] + 4.0 * powers[1] + powers[2])
    assert abs(work) > 1e-4  # the servo did work
    assert energy - start == pytest.approx(work, rel=1e-4)  # (Simpson across the rate limit's kinks)


def test_set_points_beyond_the_travel_are_clipped_and_bad_ones_rejected() -> None:
    sim = _simulator()
    assert sim.command_sliding_mass(0.5) and sim.mass_command == DAMPED.x_s_max and sim.mass_saturated
    assert not sim.command_sliding_mass(math.nan) and sim.rejected_mass_commands == 1
    assert sim.mass_command == DAMPED.x_s_max  # the last valid one kept
    assert sim.command_sliding_mass(-0.03) and not sim.mass_saturated
    sim.advance(100_000_000)
    x_s, v_s = sim.sliding_mass
    assert -0.03 < x_s < 0.0 and v_s >= -SERVO.rate_max  # on its way, at most at the rate limit
    assert not _simulator_without_mass().command_sliding_mass(0.01)


def _simulator_without_mass() -> Simulator:
    return Simulator(VehicleModel(), np.zeros(6), 0, 0.005, 1000.0, None, RealismSettings(water_ballast=True))


def test_the_servo_reaches_its_set_point_at_its_rate_then_as_its_time_constant() -> None:
    """From 0 to x_max: the rate limit, v_max, until within v_max tau_s of it; no overshoot."""
    sim = _simulator()
    sim.command_sliding_mass(DAMPED.x_s_max)
    positions = []
    for _ in range(200):  # 4 s
        sim.advance(20_000_000)
        positions.append(sim.sliding_mass[0])
    assert positions[49] == pytest.approx(
        SERVO.rate_max * 1.0 - SERVO.rate_max * SERVO.velocity_time_constant, rel=0.02
    )
    assert max(positions) <= DAMPED.x_s_max + 1e-12 and positions[-1] == pytest.approx(DAMPED.x_s_max, abs=1e-5)


def test_a_bad_servo_is_refused() -> None:
    with pytest.raises(ValueError, match="quarter"):
        SlidingMassSettings(time_constant=0.2, velocity_time_constant=0.1)
    with pytest.raises(ValueError, match="positive"):
        SlidingMassSettings(rate_max=0.0)
