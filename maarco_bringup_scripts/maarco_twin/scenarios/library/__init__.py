"""The built-in scenarios: the YAML files beside this module, read on first use.

    get_scenario("sink-yaw-surge")      # one, by name (KeyError naming the known ones)
    builtin_scenarios()                 # all, by name, in the order of the files' number prefixes
    paper_scenarios()                   # the paper's five tests (ideal model and drives)

A new built-in is a new file here (`NN-name.yaml`, the format of `maarco_twin.scenarios.files`).
"""

from __future__ import annotations

import functools
from pathlib import Path

from maarco_twin.scenarios.files import read_scenario
from maarco_twin.scenarios.scenario import Scenario

PAPER_SCENARIO_NAMES = ("surge", "heave", "yaw", "sink-surge-heave", "sink-yaw-surge")
"""The paper's five tests, the ones the twin tracks to a millimetre with the paper's model."""


@functools.cache
def builtin_scenarios() -> dict[str, Scenario]:
    """Every built-in scenario by name, in the order of the files' number prefixes (read once)."""
    folder = Path(__file__).parent
    files = sorted(folder.glob("*.yaml"))
    scenarios = [read_scenario(f.read_text(), f"scenarios/library/{f.name}", folder) for f in files]
    return {s.name: s for s in scenarios}


def paper_scenarios() -> dict[str, Scenario]:
    """The paper's five tests, by name, in the paper's order."""
    scenarios = builtin_scenarios()
    return {name: scenarios[name] for name in PAPER_SCENARIO_NAMES}


def get_scenario(name: str) -> Scenario:
    """The built-in scenario called `name`; KeyError with the known names otherwise."""
    scenarios = builtin_scenarios()
    try:
        return scenarios[name]
    except KeyError:
        raise KeyError(f"unknown scenario {name!r}; known: {', '.join(scenarios)}") from None
