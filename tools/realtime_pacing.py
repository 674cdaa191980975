"""The benchmark's realtime figures: sim_node and controller_node in realtime mode (separate
processes, a domain of their own), and this process timing the odometry as it arrives.

`pacing(surface=True)` runs them with every topic on (TF, the five sensors, markers, diagnostics);
`surface=False` with the sensors and /tf off, as before the ROS surface (the markers stay), for a
baseline in the same run. Returns the sim seconds per wall second over the window and the
odometry's wall intervals.
"""

from __future__ import annotations

import dataclasses
import itertools
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from nav_msgs.msg import Odometry
from pingpong import benchmark_node  # tools/, beside this script

from maarco_bringup_scripts.ros_env import reserved_domain_id, ros_environment, use_in_this_process
from maarco_ros import qos
from maarco_sim.conversions import SENSOR_TOPICS

WARM_UP = 2.0  # wall [s] left out at the start


@dataclasses.dataclass(frozen=True)
class Pacing:
    real_time_factor: float  # sim s per wall s over the window
    interval_ms: float  # median wall interval between odometry messages
    jitter_ms: float  # standard deviation of the intervals
    worst_ms: float  # longest interval


def pacing(surface: bool, seconds: float = 15.0) -> Pacing:
    """Realtime run of `seconds` wall after the warm-up; the odometry's timing as received here."""
    with reserved_domain_id() as domain, tempfile.TemporaryDirectory(prefix="maarco-realtime-") as tmp:
        env = ros_environment(domain, Path(tmp))
        use_in_this_process(env)
        params = Path(tmp) / "params.yaml"
        lines = ["/**/controller_node:", "  ros__parameters:", "    use_sim_time: true",
                 "/**/sim_node:", "  ros__parameters:", "    time_mode: realtime"]  # fmt: skip
        if not surface:
            lines += ["    publish_tf: false", *(f"    {sensor}_rate: 0.0" for sensor in SENSOR_TOPICS)]
        params.write_text("\n".join(lines) + "\n")
        children = [
            subprocess.Popen(
                [sys.executable, "-m", module, "--ros-args", "-r", "__ns:=/maarco", "--params-file", str(params)],
                env=env,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
            )
            for module in ("maarco_control.controller_node", "maarco_sim.sim_node")
        ]
        try:
            with benchmark_node("pacing", domain) as (node, executor):
                arrivals: list[tuple[float, float]] = []  # (wall [s], stamp [s])

                def on_odometry(msg: Odometry) -> None:
                    arrivals.append((time.perf_counter(), msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9))

                node.create_subscription(Odometry, "/maarco/odom", on_odometry, qos.SUBSCRIBE)
                deadline = time.monotonic() + 60.0
                while not arrivals and time.monotonic() < deadline:
                    executor.spin_once(timeout_sec=0.05)
                if not arrivals:
                    raise RuntimeError("no odometry from the realtime twin within 60 s")
                end = time.monotonic() + WARM_UP + seconds
                while time.monotonic() < end:
                    executor.spin_once(timeout_sec=0.05)
        finally:
            for child in children:
                child.send_signal(signal.SIGINT)
            for child in children:
                child.wait(timeout=15)
    start = arrivals[0][0] + WARM_UP
    window = [(wall, stamp) for wall, stamp in arrivals if wall >= start]
    intervals = [(b[0] - a[0]) * 1e3 for a, b in itertools.pairwise(window)]
    rtf = (window[-1][1] - window[0][1]) / (window[-1][0] - window[0][0])
    return Pacing(rtf, statistics.median(intervals), statistics.pstdev(intervals), max(intervals))


if __name__ == "__main__":
    for on in (False, True):
        print(on, pacing(on))
