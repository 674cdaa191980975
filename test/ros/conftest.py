"""ROS tier: real nodes as separate processes over Fast DDS, each test on its own ROS domain.

Each test here runs once more if it fails (pytest-rerunfailures, on a new domain with new
processes): about one pairing in 250 to 500 of this process's rclpy participant with a node
started beside it exchanged nothing at all for 20 s, on an idle machine too (docs/development.md,
Flaky DDS pairings). The run's summary counts the reruns; a test that fails twice fails."""

from pathlib import Path

import pytest
from support import mark_tier

RERUNS = 1  # a second try for a ROS test that failed (its first failure is reported as a rerun)


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    mark_tier(items, Path(__file__).parent, "ros")
    if not config.pluginmanager.hasplugin("rerunfailures"):  # `-p no:rerunfailures`: one try each
        return
    for item in items:
        if item.get_closest_marker("ros") is not None and item.get_closest_marker("flaky") is None:
            item.add_marker(pytest.mark.flaky(reruns=RERUNS, reruns_delay=1))


def pytest_terminal_summary(terminalreporter: pytest.TerminalReporter) -> None:
    """Each rerun's first failure in full: a test that passed on its rerun must not hide what
    went wrong the first time."""
    for report in terminalreporter.stats.get("rerun", []):
        terminalreporter.write_sep("-", f"first try of {report.nodeid}, which ran again")
        terminalreporter.write_line(report.longreprtext)
