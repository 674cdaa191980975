"""Unit tier: the math, the parameter tables, the stepping policy, the sensors, the codec; no ROS
processes, no DDS, each test within UNIT_BUDGET_S (its cheap halves of the system round trips
stay here: spec parsing, short batch-versus-single runs, the compiled derivative)."""

from pathlib import Path

import pytest
from support import UNIT_BUDGET_S, mark_tier


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    mark_tier(items, Path(__file__).parent, "unit", timeout=UNIT_BUDGET_S)
