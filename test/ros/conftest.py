"""ROS tier: real nodes as separate processes over Fast DDS, each test on its own ROS domain."""

from pathlib import Path

import pytest
from support import mark_tier


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    mark_tier(items, Path(__file__).parent, "ros")
