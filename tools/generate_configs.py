"""Write the nodes' typed configs from their parameter tables (`make configs`):
maarco_sim/maarco_sim/sim_config.py (SimConfig) and maarco_control/maarco_control/controller_config.py
(ControllerConfig). test/unit/test_configs.py checks that they are up to date."""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

from maarco_control.parameters import CONTROLLER_NODE_PARAMETERS
from maarco_ros.typed_config import NestedGroup, config_source
from maarco_sim.model.params import VEHICLE_PARAMETERS
from maarco_sim.parameters import SIM_NODE_PARAMETERS

REPO = Path(__file__).resolve().parents[1]
VEHICLE = NestedGroup(
    "vehicle",
    "VehicleParams",
    VEHICLE_PARAMETERS,
    "from maarco_sim.model.params import VehicleParams",
    "The vehicle: geometry, masses, coefficients and their overrides (VEHICLE_PARAMETERS).",
)
CONFIGS = {
    REPO / "maarco_sim/maarco_sim/sim_config.py": config_source(
        SIM_NODE_PARAMETERS,
        "SimConfig",
        "from maarco_sim.parameters import SIM_NODE_PARAMETERS",
        "SIM_NODE_PARAMETERS",
        VEHICLE,
        "sim_node's parameters as one frozen, typed value: `SimConfig.from_values`.",
    ),
    REPO / "maarco_control/maarco_control/controller_config.py": config_source(
        CONTROLLER_NODE_PARAMETERS,
        "ControllerConfig",
        "from maarco_control.parameters import CONTROLLER_NODE_PARAMETERS",
        "CONTROLLER_NODE_PARAMETERS",
        VEHICLE,
        "controller_node's parameters as one frozen, typed value: `ControllerConfig.from_values`.",
    ),
}


def formatted(path: Path, source: str) -> str:
    """The source as ruff writes it (the repository's style: imports sorted, then formatted)."""
    for command in (["check", "--fix", "--select", "I", "--quiet"], ["format"]):
        source = subprocess.run(
            [sys.executable, "-m", "ruff", *command, "--stdin-filename", str(path), "-"],
            input=source,
            capture_output=True,
            text=True,
            check=True,
            cwd=REPO,
        ).stdout
    return source


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--check", action="store_true", help="only say which files are out of date (exit 1)")
    args = parser.parse_args()
    stale = []
    for path, source in CONFIGS.items():
        text = formatted(path, source)
        if path.exists() and path.read_text() == text:
            continue
        stale.append(path)
        if not args.check:
            path.write_text(text)
    for path in stale:
        print(f"{'out of date' if args.check else 'wrote'}: {path.relative_to(REPO)}")
    sys.exit(1 if stale and args.check else 0)


if __name__ == "__main__":
    main()
