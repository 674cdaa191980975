"""Helpers the test tiers share: child processes of the test's own nodes, this process as a ROS
peer, nodes started with a params file, and the reference the compiled kernel is held to."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pytest

from maarco_bringup_scripts.ros_env import use_in_this_process
from maarco_control.controller_config import ControllerConfig
from maarco_sim.model import VehicleModel, VehicleParams
from maarco_sim.model.current import CurrentSettings
from maarco_sim.model.realism import RealismSettings
from maarco_sim.model.screw_drives import ScrewSettings
from maarco_sim.model.sea_floor import SeaFloorSettings
from maarco_sim.model.sliding_mass import SlidingMassSettings
from maarco_sim.model.water_ballast import PumpSettings, ReferenceVehicle, SurfaceSettings, WaterBallastModel
from maarco_sim.sim_config import SimConfig

if TYPE_CHECKING:
    from maarco_twin.batch import VehicleConfig

TEST_DIR = Path(__file__).parent
# A small sweep over the plant, the controller's model, a gain, the start and the current.
SWEEP_SPEC = """
name: small
scenario: surge
samples: 8
seed: 4
chunk: 4
parameters:
  plant.c_dn: {uniform: [0.8, 1.6]}
  vehicle.coefficients.X_uu: {normal: [-2.6, 0.2]}
  k_gain.x: {grid: [5, 20]}
  initial_offset.x: {normal: [0, 0.03]}
  current.y: {uniform: [-0.02, 0.02]}
thresholds: {pos_max_m: 0.05}
"""
UNIT_BUDGET_S = 5.0  # wall seconds a unit test may take before it fails (pytest-timeout)


def mark_tier(items: list[pytest.Item], folder: Path, marker: str, timeout: float | None = None) -> None:
    """Mark the collected tests under `folder` with the tier `marker` (and a per-test timeout)."""
    for item in items:
        if folder in item.path.parents:
            item.add_marker(getattr(pytest.mark, marker))
            if timeout is not None:
                item.add_marker(pytest.mark.timeout(timeout))


# Vehicles the compiled kernel is held to the reference with: three parameter sets, each realism
# switch alone and then together.
PARAMETER_SETS = [
    VehicleParams(),
    VehicleParams(z_b=0.02, c_dn=0.9, thrust_gain=(0.8, 1.1), coefficients={"N_rdot": -0.05, "X_uu": -3.3}),
    VehicleParams(linear_damping=(-1.0, -2.0, -3.0, -0.1, -0.2, -0.3), ballast_gain=(1.2, 0.9)),
]
SURFACE = SurfaceSettings(surface_z=0.0, slices=12)
REALISM = [  # each switch alone, then together, with the parameter sets above in turn
    RealismSettings(water_ballast=True, initial_fill=(0.3, 0.6)),
    RealismSettings(surface=SURFACE),
    RealismSettings(screws=ScrewSettings()),
    RealismSettings(
        water_ballast=True,
        pumps=PumpSettings(0.3, 2e-4),
        surface=SurfaceSettings(0.0, 24),
        screws=ScrewSettings(n_max=4.0, lead=0.12),
    ),
    RealismSettings(current=CurrentSettings(mean=(0.1, 0.0, 0.0))),
    RealismSettings(floor=SeaFloorSettings(floor_z=-0.2, stiffness=3000.0, damping=150.0)),
    RealismSettings(sliding_mass=SlidingMassSettings()),
    RealismSettings(
        water_ballast=True, initial_fill=(0.3, 0.7), surface=SURFACE, sliding_mass=SlidingMassSettings(0.3, 0.08, 0.05)
    ),
]


MAARCO = [sys.executable, "-m", "maarco_bringup_scripts.cli"]
"""The `maarco` command of this checkout, as a test starts it."""


def maarco(*args: str, env: dict[str, str], timeout: float = 300) -> subprocess.CompletedProcess[str]:
    """Run `maarco ARGS` to its end in the test's environment; its exit code, stdout and stderr."""
    return subprocess.run([*MAARCO, *args], env=env, capture_output=True, text=True, timeout=timeout, check=False)


def run_python(script: str, *args: str, env: dict[str, str], timeout: float = 60.0) -> subprocess.Popen[str]:
    """Start `python test/ros/nodes/<script>` with args as a separate OS process."""
    return subprocess.Popen(
        [sys.executable, str(TEST_DIR / "ros" / "nodes" / script), *args],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


class RosPeer:
    """This test process as a ROS peer (its own rclpy context) on the test's isolated domain."""

    def __init__(self, env: dict[str, str]) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        use_in_this_process(env)
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=int(env["ROS_DOMAIN_ID"]))
        self.node = rclpy.create_node("test_peer", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin_until(self, condition, timeout: float) -> bool:  # type: ignore[no-untyped-def]
        import time

        deadline = time.monotonic() + timeout
        while not condition():
            if time.monotonic() > deadline:
                return False
            self.executor.spin_once(timeout_sec=0.02)
        return True

    def close(self) -> None:
        import rclpy

        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


def start_node(
    module: str, env: dict[str, str], params: dict[str, object], tmp_path: Path, namespace: str = "/maarco"
) -> subprocess.Popen[str]:
    """Start `python -m module --ros-args` with a params file holding `params` for any node."""
    import yaml

    params_file = tmp_path / f"{module.rsplit('.', 1)[-1]}.yaml"
    params_file.write_text(yaml.safe_dump({"/**": {"ros__parameters": params}}))
    return subprocess.Popen(
        [sys.executable, "-m", module, "--ros-args", "-r", f"__ns:={namespace}", "--params-file", str(params_file)],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )


def stop(process: subprocess.Popen[str]) -> str:
    """SIGINT the process, return its output."""
    import signal

    if process.poll() is None:
        process.send_signal(signal.SIGINT)
    try:
        out, _ = process.communicate(timeout=15)
    except subprocess.TimeoutExpired:
        process.kill()
        out, _ = process.communicate()
    return out or ""


def reference_vehicles(models: list[VehicleModel], realism: list[RealismSettings]) -> list[ReferenceVehicle]:
    """The slow reference (water_ballast.ReferenceVehicle) of each vehicle."""
    return [
        ReferenceVehicle(WaterBallastModel(m, r.pumps, r.water_ballast, r.surface, r.screws, r.floor, r.sliding_mass))
        for m, r in zip(models, realism, strict=True)
    ]


def world_up(state: np.ndarray) -> tuple[float, float, float]:
    w, x, y, z = state[3:7]
    return (2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y))


ACTUATOR_LAGS = {
    "thrust_time_constant": 0.2,
    "ballast_time_constant": 0.5,
    "thrust_rate_limit": 5.0,
    "ballast_rate_limit": 1.0,
}


def batch_vehicle(
    plant: VehicleParams | None = None,
    controller: VehicleParams | None = None,
    sim: dict[str, Any] | None = None,
    ctrl: dict[str, Any] | None = None,
) -> VehicleConfig:
    """A batch vehicle: the plant's parameters (default the default vehicle), the controller's model
    (default the plant's) and any other sim_node and controller_node values."""
    from maarco_twin.batch import VehicleConfig  # (Numba: imported where a batch is made)

    plant = plant or VehicleParams()
    sim_config = dataclasses.replace(SimConfig.from_values(sim), vehicle=plant)
    controller_config = dataclasses.replace(ControllerConfig.from_values(ctrl), vehicle=controller or plant)
    return VehicleConfig(sim_config, controller_config)
