"""The typed configs: generated from the tables and up to date, their defaults the tables', values
there and back, checked like the tables, and the objects they configure."""

import dataclasses
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from maarco_control.controller_config import ControllerConfig
from maarco_control.parameters import CONTROLLER_NODE_PARAMETERS
from maarco_control.tracker import Tracker
from maarco_sim.model import ParameterError, VehicleParams
from maarco_sim.parameters import SIM_NODE_PARAMETERS
from maarco_sim.sim_config import SimConfig
from maarco_sim.simulator import Simulator

REPO = Path(__file__).resolve().parents[2]


def test_the_generated_modules_are_up_to_date() -> None:
    command = [sys.executable, "tools/generate_configs.py", "--check"]
    done = subprocess.run(command, cwd=REPO, capture_output=True, text=True, check=False)
    assert done.returncode == 0, f"{done.stdout}{done.stderr} (run `make configs`)"


@pytest.mark.parametrize("preset", ["default", "paper", "realistic"])
def test_a_config_holds_every_parameter_of_its_table_and_gives_them_back(preset: str) -> None:
    for config_type, table in ((SimConfig, SIM_NODE_PARAMETERS), (ControllerConfig, CONTROLLER_NODE_PARAMETERS)):
        config = config_type.from_values({"preset": preset})
        values = config.values()
        resolved = table.resolve({"preset": preset})
        unset = {k for k, v in resolved.items() if k.startswith("coefficients.") and v is None}  # derived
        assert values == {k: v for k, v in resolved.items() if k not in unset}
        assert config_type.from_values(values) == config


def test_the_defaults_are_the_tables() -> None:
    assert SimConfig() == SimConfig.from_values({}) and ControllerConfig() == ControllerConfig.from_values({})
    assert SimConfig().vehicle == VehicleParams.preset("default")
    assert SimConfig.from_values({"preset": "paper"}).vehicle.z_b == 0.0
    assert SimConfig.from_values({"preset": "realistic"}).water_ballast


def test_a_bad_value_is_a_parameter_error_naming_it() -> None:
    with pytest.raises(ParameterError, match=r"integrator_dt: -1\.0 is invalid"):
        SimConfig.from_values({"integrator_dt": -1})
    with pytest.raises(ParameterError, match="integrator_dt"):
        SimConfig(integrator_dt=-1.0)
    with pytest.raises(ParameterError, match="k_gain: expected 6 values"):
        dataclasses.replace(ControllerConfig(), k_gain=(1.0, 2.0))
    with pytest.raises(ParameterError, match="fault_schedule"):
        Simulator.from_config(SimConfig(fault_schedule="[1, 2"))


def test_the_simulator_and_the_tracker_are_the_configs() -> None:
    values = {"preset": "realistic", "integrator_dt": 0.0025, "initial_pose": [1, 2, 3, 0, 0, 0.5], "cmd_timeout": 2}
    sim = Simulator.from_config(SimConfig.from_values(values))
    assert sim.integrator.dt == 0.0025 and sim.realistic and sim.cmd_timeout_ns == 2_000_000_000
    assert sim.state.eta()[:3].tolist() == [1.0, 2.0, 3.0] and sim.time_ns == 1_000_000_000
    tracker = Tracker.from_config(ControllerConfig.from_values({"k_gain": [5, 5, 5, 1, 1, 1], "preset": "paper"}))
    assert tracker.model.params.z_b == 0.0 and np.diag(tracker.law.k_matrix).tolist() == [5.0, 5.0, 5.0, 1.0, 1.0, 1.0]
