"""System tier: round trips that take seconds, with no DDS: identification fits, the batch
against single runs on full scenarios, sweeps on process pools and a Dask LocalCluster, kill and
resume, the fingerprints, replay."""

from pathlib import Path

import pytest
from support import mark_tier


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    mark_tier(items, Path(__file__).parent, "system")
