"""Shared fixtures: every test that starts ROS processes gets its own ROS domain (reserved, so a
second copy of the suite running at once never shares it), localhost-only discovery and its own
log folder."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from maarco_bringup_scripts.ros_env import reserved_domain_id, ros_environment, use_in_this_process

TEST_DIR = Path(__file__).parent
TIERS = ("ros", "slow")
MARKERS = {
    "unit": "no ROS processes, no DDS (every test marked neither ros nor slow); `make unit`",
    "ros": "starts real ROS 2 processes (own ROS_DOMAIN_ID, localhost discovery)",
    "slow": "builds or installs something (the native colcon workspace); `make native`",
}


def pytest_configure(config: pytest.Config) -> None:
    """The test tiers, registered here so that they hold under any pytest configuration (the
    repository's pyproject.toml, or colcon's run from a package folder)."""
    for name, description in MARKERS.items():
        config.addinivalue_line("markers", f"{name}: {description}")


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """A test marked neither `ros` nor `slow` is a `unit` test (`make unit` runs those)."""
    for item in items:
        if not any(item.get_closest_marker(tier) for tier in TIERS):
            item.add_marker(pytest.mark.unit)


@pytest.fixture
def ros_env(tmp_path: Path) -> Iterator[dict[str, str]]:
    """Environment for child ROS processes of one test."""
    with reserved_domain_id() as domain:
        log_dir = tmp_path / "ros_log"
        log_dir.mkdir()
        yield ros_environment(domain, log_dir)


@pytest.fixture(params=["lean", "rclpy"])
def executor(request: pytest.FixtureRequest, ros_env: dict[str, str]) -> str:
    """Run the test's nodes under NodeSpinner and under rclpy's own executor (the fallback)."""
    ros_env["MAARCO_EXECUTOR"] = request.param
    return str(request.param)


def run_python(script: str, *args: str, env: dict[str, str], timeout: float = 60.0) -> subprocess.Popen[str]:
    """Start `python <test>/nodes/<script>` with args as a separate OS process."""
    return subprocess.Popen(
        [sys.executable, str(TEST_DIR / "nodes" / script), *args],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


class RosPeer:
    """This test process as a ROS peer (its own rclpy context) on the test's isolated domain."""

    def __init__(self, env: dict[str, str]) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        use_in_this_process(env)
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=int(env["ROS_DOMAIN_ID"]))
        self.node = rclpy.create_node("test_peer", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin_until(self, condition, timeout: float) -> bool:  # type: ignore[no-untyped-def]
        import time

        deadline = time.monotonic() + timeout
        while not condition():
            if time.monotonic() > deadline:
                return False
            self.executor.spin_once(timeout_sec=0.02)
        return True

    def close(self) -> None:
        import rclpy

        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


@pytest.fixture
def ros_peer(ros_env: dict[str, str]) -> Iterator[RosPeer]:
    peer = RosPeer(ros_env)
    yield peer
    peer.close()


def start_node(
    module: str, env: dict[str, str], params: dict[str, object], tmp_path: Path, namespace: str = "/maarco"
) -> subprocess.Popen[str]:
    """Start `python -m module --ros-args` with a params file holding `params` for any node."""
    import yaml

    params_file = tmp_path / f"{module.rsplit('.', 1)[-1]}.yaml"
    params_file.write_text(yaml.safe_dump({"/**": {"ros__parameters": params}}))
    return subprocess.Popen(
        [sys.executable, "-m", module, "--ros-args", "-r", f"__ns:={namespace}", "--params-file", str(params_file)],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )


def stop(process: subprocess.Popen[str]) -> str:
    """SIGINT the process, return its output."""
    import signal

    if process.poll() is None:
        process.send_signal(signal.SIGINT)
    try:
        out, _ = process.communicate(timeout=15)
    except subprocess.TimeoutExpired:
        process.kill()
        out, _ = process.communicate()
    return out or ""
