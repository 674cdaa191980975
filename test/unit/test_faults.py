"""Injected drive faults (maarco_sim.faults) in the ROS-free simulator: each acts on the applied
input as documented, from the step after it is set, and a healthy set changes nothing."""

import math

import numpy as np
import pytest

from maarco_sim.faults import HEALTHY, DriveFaults
from maarco_sim.model import VehicleModel
from maarco_sim.simulator import Simulator

MODEL = VehicleModel()
STEP_NS = 20_000_000


def _sim() -> Simulator:
    return Simulator(MODEL, np.zeros(6), 0, 0.01, 10.0)


def test_efficiency_and_a_stopped_drive_scale_the_thrust() -> None:
    sim = _sim()
    sim.command([2.0, 2.0, 0.5, -0.5])
    sim.set_faults(DriveFaults(thrust_efficiency=(0.5, 1.0)))
    sim.advance(STEP_NS)
    assert sim.applied == [1.0, 2.0, 0.5, -0.5]
    sim.set_faults(DriveFaults(thrust_efficiency=(0.5, 1.0), drive_stopped=(False, True)))
    sim.advance(STEP_NS)
    assert sim.applied == [1.0, 0.0, 0.5, -0.5]
    sim.set_faults(HEALTHY)
    sim.advance(STEP_NS)
    assert sim.applied == [2.0, 2.0, 0.5, -0.5] and not sim.faults.active


def test_stuck_ballast_holds_and_a_leak_makes_the_drive_heavier_at_rho_g_q() -> None:
    sim = _sim()
    sim.command([0.0, 0.0, 0.5, 0.5])
    sim.advance(STEP_NS)
    leak = 1e-5  # [m^3/s]: 0.0981 N/s
    sim.set_faults(DriveFaults(ballast_stuck=(True, False), ballast_leak=(0.0, leak)))
    sim.command([0.0, 0.0, -0.5, 0.5])
    sim.advance(1_000_000_000)
    left, right = sim.applied[2:]
    assert left == 0.5  # stuck where it was
    assert right == pytest.approx(0.5 - MODEL.params.rho * MODEL.params.g * leak * 1.0, rel=1e-12)
    sim.advance(100 * 1_000_000_000)  # the drum fills up (5.4 N at 0.098 N/s: 55 s)
    assert sim.applied[3] == -MODEL.coeff.ballast_max


def test_faults_act_from_their_time_on() -> None:
    healthy, faulty = _sim(), _sim()
    for k in range(100):
        if k == 50:
            faulty.set_faults(DriveFaults(thrust_efficiency=(0.5, 1.0)))
        for sim in (healthy, faulty):
            sim.command([1.0, 1.0, 0.0, 0.0])
            sim.advance(STEP_NS)
        same = healthy.state.as_list() == faulty.state.as_list()
        assert same == (k < 50)
    assert faulty.state.eta()[5] > healthy.state.eta()[5] + 1e-3  # the stronger right drive turns it to port
    assert faulty.faults.describe(0) == ["thrust efficiency 0.5"] and faulty.faults.describe(1) == []


def test_a_healthy_set_leaves_the_vehicle_bit_identical() -> None:
    plain, cleared = _sim(), _sim()
    cleared.set_faults(DriveFaults(drive_stopped=(True, True)))
    cleared.set_faults(HEALTHY)
    for sim in (plain, cleared):
        sim.command([1.0, -0.5, 0.2, 0.1])
        sim.advance(50 * STEP_NS)
    assert plain.state.as_list() == cleared.state.as_list()


@pytest.mark.parametrize(
    ("faults", "message"),
    [
        ({"thrust_efficiency": (1.5, 1.0)}, "thrust_efficiency must be in"),
        ({"thrust_efficiency": (math.nan, 1.0)}, "thrust_efficiency must be in"),
        ({"ballast_leak": (-1e-6, 0.0)}, "ballast_leak must be a flow"),
        ({"drive_stopped": (True,)}, "drive_stopped: expected"),
    ],
)
def test_bad_faults_are_a_clear_error(faults: dict[str, tuple[float, ...]], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        DriveFaults(**faults)  # type: ignore[arg-type]
