"""Isolated ROS 2 environments for runs and tests: a ROS domain of their own, localhost discovery.

A domain ID is reserved by binding a loopback TCP port (as ROS's `domain_coordinator` does), so
parallel runs and test suites on one machine never share a domain while they hold it.
"""

from __future__ import annotations

import contextlib
import os
import random
import socket
import sys
from collections.abc import Iterator
from pathlib import Path

FAST_DISCOVERY_PROFILE = Path(__file__).with_name("fastdds_discovery.xml")  # see the file for why
FASTDDS_PROFILE_KEYS = ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")
PORT_BASE = 32768 + 200  # above the ports domain_coordinator uses (32769-32868)
FIRST_DOMAIN, LAST_DOMAIN = 101, 232  # Fast DDS accepts 0-232; leave 0-100 to the user


@contextlib.contextmanager
def reserved_domain_id() -> Iterator[int]:
    """A ROS_DOMAIN_ID no other holder of this function uses while the context is open."""
    domain, holder = reserve_domain_id()
    try:
        yield domain
    finally:
        holder.close()


def reserve_domain_id() -> tuple[int, socket.socket]:
    """A ROS_DOMAIN_ID and the socket that reserves it (bound to a port of its own) until it is
    closed; RuntimeError when every ID of the range is held."""
    start = random.randrange(LAST_DOMAIN - FIRST_DOMAIN + 1)  # successive runs avoid stale peers
    for offset in range(LAST_DOMAIN - FIRST_DOMAIN + 1):
        domain = FIRST_DOMAIN + (start + offset) % (LAST_DOMAIN - FIRST_DOMAIN + 1)
        sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        try:
            sock.bind(("127.0.0.1", PORT_BASE + domain))
        except OSError:
            sock.close()
            continue
        return domain, sock
    raise RuntimeError(f"no free ROS domain ID in {FIRST_DOMAIN}-{LAST_DOMAIN}")


def ros_environment(domain_id: int | None, log_dir: Path | None = None) -> dict[str, str]:
    """The environment for child ROS processes: this one's, plus the venv's ament prefix and,
    with a domain ID, that domain, discovery limited to this machine and (unless a Fast DDS
    profile file is set already) the twin's faster discovery announcements."""
    env = dict(os.environ)
    prefixes = [p for p in env.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    if sys.prefix not in prefixes:
        prefixes.insert(0, sys.prefix)
    env["AMENT_PREFIX_PATH"] = os.pathsep.join(prefixes)
    env["PYTHONUNBUFFERED"] = "1"
    if domain_id is not None:
        env["ROS_DOMAIN_ID"] = str(domain_id)
        env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
        env.pop("ROS_LOCALHOST_ONLY", None)
        env.pop("ROS_STATIC_PEERS", None)
        if not any(env.get(key) for key in FASTDDS_PROFILE_KEYS):
            env["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(FAST_DISCOVERY_PROFILE)
    if log_dir is not None:
        env["ROS_LOG_DIR"] = str(log_dir)
    return env


def use_in_this_process(env: dict[str, str]) -> None:
    """Give the ROS participants this process creates from now on the domain, discovery range, log
    folder, ament prefix and Fast DDS profile of `env` (a `ros_environment`)."""
    for key in (
        "ROS_DOMAIN_ID",
        "ROS_AUTOMATIC_DISCOVERY_RANGE",
        "ROS_LOG_DIR",
        "AMENT_PREFIX_PATH",
        *FASTDDS_PROFILE_KEYS,
    ):
        if key in env:
            os.environ[key] = env[key]
