"""Shared fixtures: every test that starts ROS processes gets its own ROS domain (reserved, so a
second copy of the suite running at once never shares it), localhost-only discovery and its own
log folder."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from maarco_bringup_scripts.ros_env import reserved_domain_id, ros_environment

TEST_DIR = Path(__file__).parent


@pytest.fixture
def ros_env(tmp_path: Path) -> Iterator[dict[str, str]]:
    """Environment for child ROS processes of one test."""
    with reserved_domain_id() as domain:
        log_dir = tmp_path / "ros_log"
        log_dir.mkdir()
        yield ros_environment(domain, log_dir)


def run_python(script: str, *args: str, env: dict[str, str], timeout: float = 60.0) -> subprocess.Popen[str]:
    """Start `python <test>/nodes/<script>` with args as a separate OS process."""
    return subprocess.Popen(
        [sys.executable, str(TEST_DIR / "nodes" / script), *args],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
