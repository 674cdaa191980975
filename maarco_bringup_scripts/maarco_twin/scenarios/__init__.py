"""Scenarios (docs/scenarios.md): the type, the file format and the built-in library.

- `scenario`: `Scenario` (a reference, an initial state, the water, faults, parameters), `Segment`,
  `FaultEvent`, `PATH_RATE`;
- `files`: YAML scenario files read into a `Scenario`, errors naming the key and the line;
- `library`: the built-ins (`get_scenario`, `builtin_scenarios`, `paper_scenarios`).

Layered in that order: each module imports only those before it.
"""

from maarco_twin.scenarios.files import ScenarioFileError, load_scenario, read_scenario
from maarco_twin.scenarios.library import PAPER_SCENARIO_NAMES, builtin_scenarios, get_scenario, paper_scenarios
from maarco_twin.scenarios.scenario import PATH_RATE, FaultEvent, Scenario, Segment

__all__ = [
    "PAPER_SCENARIO_NAMES",
    "PATH_RATE",
    "FaultEvent",
    "Scenario",
    "ScenarioFileError",
    "Segment",
    "builtin_scenarios",
    "get_scenario",
    "load_scenario",
    "paper_scenarios",
    "read_scenario",
]
