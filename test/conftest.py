"""The test tiers and the shared fixtures: every test that starts ROS processes gets its own ROS
domain (reserved, so a second copy of the suite running at once never shares it), localhost-only
discovery and its own log folder."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from support import RosPeer

from maarco_bringup_scripts.ros_env import reserved_domain_id, ros_environment

MARKERS = {
    "unit": "pure and fast (test/unit): no processes, no DDS, each test within UNIT_BUDGET_S; `make unit`",
    "system": "round trips in this process or its children, no DDS (test/system): fits, sweeps, full runs",
    "ros": "starts real ROS 2 processes on their own ROS_DOMAIN_ID, localhost discovery (test/ros)",
    "slow": "builds or installs something (test/slow: the native colcon workspace); `make native`",
    "both_spinners": "a ros test of the nodes run under NodeSpinner and under rclpy's executor",
}


def pytest_configure(config: pytest.Config) -> None:
    """The test tiers, registered here so that they hold under any pytest configuration (the
    repository's pyproject.toml, or colcon's run from a package folder). Each tier's folder has a
    conftest.py that marks its tests."""
    for name, description in MARKERS.items():
        config.addinivalue_line("markers", f"{name}: {description}")


@pytest.fixture
def ros_env(tmp_path: Path) -> Iterator[dict[str, str]]:
    """Environment for child ROS processes of one test."""
    with reserved_domain_id() as domain:
        log_dir = tmp_path / "ros_log"
        log_dir.mkdir()
        yield ros_environment(domain, log_dir)


SPINNERS = ("lean", "rclpy")  # maarco_ros.runtime's NodeSpinner, and rclpy's own executor (the fallback)


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    """A test that uses `executor` runs its nodes under NodeSpinner; marked `both_spinners`, under
    rclpy's executor too (each callback kind: subscriptions, timers, services, latched topics)."""
    if "executor" in metafunc.fixturenames:
        both = metafunc.definition.get_closest_marker("both_spinners") is not None
        metafunc.parametrize("executor", SPINNERS if both else SPINNERS[:1], indirect=True)


@pytest.fixture
def executor(request: pytest.FixtureRequest, ros_env: dict[str, str]) -> str:
    """The spinner the test's nodes run under (MAARCO_EXECUTOR)."""
    ros_env["MAARCO_EXECUTOR"] = request.param
    return str(request.param)


@pytest.fixture
def ros_peer(ros_env: dict[str, str]) -> Iterator[RosPeer]:
    peer = RosPeer(ros_env)
    yield peer
    peer.close()
