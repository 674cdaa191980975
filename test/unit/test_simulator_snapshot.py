"""Simulator.snapshot / restore: a replica restored each step reports what the simulator itself
reports (every message of maarco_sim.outputs, byte for byte), given the sensors' samples noted
beside the original. Headless runs write their bags from such a replica in a second process."""

import json
import math
import pickle
from pathlib import Path

import pytest

from maarco_sim.outputs import SimulatorOutputs
from maarco_sim.sim_config import SimConfig
from maarco_sim.simulator import Simulator

FAULTS = json.dumps([[0.3, {"thrust_efficiency": [0.5, 1.0], "ballast_leak": [1e-5, 0.0]}], [0.7, {}]])


def _configs(tmp_path: Path) -> dict[str, SimConfig]:
    world = tmp_path / "loam.yaml"
    world.write_text("ground: {plane: {z0: 5.0}, material: sandy_loam}\n")
    return {
        "default": SimConfig.from_values({"fault_schedule": FAULTS}),
        "realistic, current, sliding mass": SimConfig.from_values(
            {
                "preset": "realistic",
                "fault_schedule": FAULTS,
                "current_mean": [0.05, 0.0, 0.0],
                "current_sigma": [0.02, 0.02, 0.0],
                "sliding_mass": True,
            }
        ),
        "on the ground": SimConfig.from_values(
            {"preset": "realistic", "world": str(world), "initial_pose": [0.0, 0.0, 5.0665, 0.0, 0.0, 0.0]}
        ),
    }


@pytest.mark.parametrize("case", ["default", "realistic, current, sliding mass", "on the ground"])
def test_a_restored_replica_reports_every_message_of_the_original(case: str, tmp_path: Path) -> None:
    config = _configs(tmp_path)[case]
    sim, replica = Simulator.from_config(config), Simulator.from_config(config)
    original = SimulatorOutputs(sim, config, "headless", 0.0)
    restored = SimulatorOutputs(replica, config, "headless", 0.0)
    assert original.static() == restored.static()
    period_ns = round(config.control_period * 1e9)
    on_ground = config.world != ""
    for k in range(60):  # 1.2 s: the markers (10 Hz), a health report (1 Hz) and both fault events
        wall = 0.01 * k
        if k:
            original.stepped()
        samples = pickle.loads(pickle.dumps(original.sensors.schedule.drain()))  # as they cross processes
        expected = list(original.step(wall, paused=False, samples=samples))
        replica.restore(pickle.loads(pickle.dumps(sim.snapshot())))
        if k:
            restored.stepped()
        assert list(restored.step(wall, paused=False, samples=samples)) == expected, f"step {k}"
        if on_ground:
            sim.command_rates([2.0, -1.0 if k > 30 else 2.0, 0.0, 0.0])
        elif k == 20:
            sim.command([math.nan, 0.0, 0.0, 0.0])  # rejected: counted
        else:
            sim.command([0.3, 0.2 + 0.01 * k, 0.5, -2.0])  # the ballast beyond its limit: clipped
        sim.command_sliding_mass(0.01 * k)
        sim.advance(period_ns)
    assert sim.rejected_commands == (0 if on_ground else 1)
