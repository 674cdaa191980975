"""The nodes' parameter tables (no ROS): the generated docs and shipped files are current, values
are checked (integers accepted for floats), presets apply, and misspelt keys are named."""

import subprocess
import sys
from pathlib import Path

import pytest

from maarco_bringup_scripts import parameter_docs
from maarco_control.controller_config import ControllerConfig
from maarco_control.parameters import CONTROLLER_NODE_PARAMETERS
from maarco_ros.parameter_table import ParameterError, read_sections, unknown_keys
from maarco_sim.model import VehicleModel, VehicleParams
from maarco_sim.parameters import SIM_NODE_PARAMETERS
from maarco_sim.simulator import Simulator

REPO = Path(__file__).resolve().parents[2]
SHIPPED = {  # node -> its params file in the source tree
    SIM_NODE_PARAMETERS.node: REPO / "maarco_sim" / "config" / "sim.yaml",
    CONTROLLER_NODE_PARAMETERS.node: REPO / "maarco_control" / "config" / "controller.yaml",
}


def test_docs_and_shipped_params_files_are_generated_from_the_tables() -> None:
    assert (REPO / "docs" / "parameters.md").read_text() == parameter_docs.markdown()
    for table in parameter_docs.TABLES:
        assert SHIPPED[table.node].read_text() == parameter_docs.params_yaml(table)


@pytest.mark.parametrize("table", parameter_docs.TABLES, ids=lambda t: t.node)
def test_shipped_params_files_hold_only_known_keys_at_their_defaults(table) -> None:  # type: ignore[no-untyped-def]
    path = SHIPPED[table.node]
    sections = read_sections(path)
    assert unknown_keys(sections, parameter_docs.TABLES, path) == []
    (section,) = sections
    assert section.node_name == table.node and section.parameters
    for name, value in section.parameters.items():
        assert table[name].coerce(value) == table.default(name)


def test_every_entry_has_a_unit_or_none_and_a_description() -> None:
    for table in parameter_docs.TABLES:
        for spec in table:
            assert spec.description, spec.name
            assert spec.unit or spec.kind in ("bool", "string"), spec.name


def test_library_defaults_come_from_the_tables() -> None:
    sim = Simulator(VehicleModel(), [0.0] * 6, 0)
    assert sim.integrator.dt == SIM_NODE_PARAMETERS.default("integrator_dt")
    assert sim.cmd_timeout_ns == round(SIM_NODE_PARAMETERS.default("cmd_timeout") * 1e9)
    assert ControllerConfig().control_rate == CONTROLLER_NODE_PARAMETERS.default("control_rate")


def test_an_integer_is_accepted_where_a_float_is_expected() -> None:
    assert VehicleParams(thrust_max=5).thrust_max == 5.0  # type: ignore[arg-type]
    resolved = SIM_NODE_PARAMETERS.resolve({"thrust_max": 5, "initial_pose": [0, 0, -1, 0, 0, 0], "cmd_timeout": 1})
    assert resolved["thrust_max"] == 5.0 and isinstance(resolved["thrust_max"], float)
    assert resolved["initial_pose"] == (0.0, 0.0, -1.0, 0.0, 0.0, 0.0)
    assert CONTROLLER_NODE_PARAMETERS.resolve({"k_gain": [20, 20, 20, 2, 2, 2]})["k_gain"][0] == 20.0


@pytest.mark.parametrize(
    ("values", "message"),
    [
        ({"integrator_dt": -0.005}, "integrator_dt: -0.005 is invalid; it must be > 0"),
        ({"integrator_dt": "fast"}, "integrator_dt: expected a number"),
        ({"time_mode": "warp"}, "time_mode: 'warp' is invalid; choose one of: lockstep, realtime"),
        ({"initial_pose": [0.0, 0.0]}, "initial_pose: expected 6 values"),
        ({"wait_for_subscribers": 1.5}, "wait_for_subscribers: expected an integer"),
        ({"publish_clock": "yes"}, "publish_clock: expected true or false"),
        ({"preset": "sideways"}, "preset: 'sideways' is invalid"),
        ({"linear_damping": [1, 0, 0, 0, 0, 0]}, "linear_damping: 1.0 is invalid; it must be each <= 0"),
    ],
)
def test_bad_values_name_the_parameter_and_the_rule(values: dict[str, object], message: str) -> None:
    with pytest.raises(ParameterError) as error:
        SIM_NODE_PARAMETERS.resolve(values)
    assert message in str(error.value)


def test_a_preset_changes_the_defaults_and_keys_override_it() -> None:
    assert SIM_NODE_PARAMETERS.resolve({"preset": "paper"})["z_b"] == 0.0
    assert SIM_NODE_PARAMETERS.resolve({"preset": "paper", "z_b": 0.02})["z_b"] == 0.02
    assert VehicleParams.from_mapping(CONTROLLER_NODE_PARAMETERS.resolve({"preset": "paper"})).z_b == 0.0


def test_misspelt_keys_and_unknown_sections_are_named(tmp_path: Path) -> None:
    path = tmp_path / "p.yaml"
    path.write_text(
        "/**:\n  ros__parameters:\n    m_ccc: 4.0\n    use_sim_time: true\n    k_gain: [1, 1, 1, 1, 1, 1]\n"
        "/**/sim_node:\n  ros__parameters:\n    integrator_dtt: 0.01\n    k_gain: [1, 1, 1, 1, 1, 1]\n"
        "/**/sim_nod:\n  ros__parameters:\n    z_b: 0.02\n"
    )
    warnings = unknown_keys(read_sections(path), parameter_docs.TABLES, path)
    assert len(warnings) == 4, warnings
    assert "no MAARCO node has a parameter 'm_ccc' (did you mean m_cc?)" in warnings[0]
    assert "sim_node has no parameter 'integrator_dtt' (did you mean integrator_dt?)" in warnings[1]
    assert "sim_node has no parameter 'k_gain'" in warnings[2]  # a controller key in the simulator's section
    assert "'/**/sim_nod' names no MAARCO node" in warnings[3]


def test_maarco_model_reads_integers_and_says_what_is_wrong(tmp_path: Path) -> None:
    path = tmp_path / "p.yaml"
    path.write_text("/**:\n  ros__parameters:\n    thrust_max: 5\n")
    model = [sys.executable, "-m", "maarco_sim.model.cli", "--params", str(path)]
    result = subprocess.run(model, capture_output=True, text=True, check=False)
    assert result.returncode == 0 and "thrust_max" in result.stdout and "5" in result.stdout
    path.write_text("/**:\n  ros__parameters:\n    thrust_max: -5\n")
    result = subprocess.run(model, capture_output=True, text=True, check=False)
    assert result.returncode == 2 and "thrust_max: -5.0 is invalid; it must be > 0" in result.stderr
