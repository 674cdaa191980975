"""Slow tier: builds the packages as a native colcon workspace (`make native`)."""

from pathlib import Path

import pytest
from support import mark_tier


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    mark_tier(items, Path(__file__).parent, "slow")
