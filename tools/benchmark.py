"""Benchmarks of the twin (run with `make bench`): prints its figures, asserts nothing.

- the libraries (no ROS): microseconds per acceleration(), per RK4 step, per controller update,
  and simulated seconds per wall second of the bare integrator with a 5 ms step;
- every scenario through the real nodes in lockstep over DDS with recording, and headless: wall
  time, real-time factor and (lockstep) the wall time of one lockstep step (a round trip
  simulator -> controller -> simulator, with the recorder taking every message).
`--libraries` runs the first part only.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from maarco_bringup_scripts.closed_loop import scenario_reference
from maarco_bringup_scripts.headless import run_headless
from maarco_bringup_scripts.orchestrator import TwinConfig, run
from maarco_bringup_scripts.scenarios import SCENARIOS
from maarco_control.tracker import Tracker
from maarco_sim.model import Integrator, VehicleModel, VehicleState


def per_call_us(function: Callable[[], object], calls: int = 20000) -> float:
    """Best of five: microseconds per call."""
    best = float("inf")
    for _ in range(5):
        start = time.perf_counter()
        for _ in range(calls):
            function()
        best = min(best, (time.perf_counter() - start) / calls * 1e6)
    return best


def libraries() -> None:
    model = VehicleModel()
    eta = np.array([0.1, -0.2, -0.5, 0.05, 0.02, 0.3])
    nu = np.array([0.1, 0.01, -0.02, 0.01, 0.0, 0.05])
    u = np.array([0.5, 0.4, 0.1, 0.1])
    integrator = Integrator(model, dt=0.005)
    x, u_list = VehicleState.from_pose(eta, nu).as_list(), u.tolist()
    tracker = Tracker(VehicleModel())
    tracker.set_reference(scenario_reference(SCENARIOS["sink-yaw-surge"], start_time=0.0))
    print("libraries (no ROS)")
    print(f"  acceleration()                  {per_call_us(lambda: model.acceleration(eta, nu, u)):8.2f} us/call")
    print(f"  RK4 step, dt = 5 ms             {per_call_us(lambda: integrator.step_list(x, u_list)):8.2f} us/step")
    steps = 20000
    start = time.perf_counter()
    state = x
    for _ in range(steps):
        state = integrator.step_list(state, u_list)
    print(f"  bare integrator, 5 ms step      {steps * 0.005 / (time.perf_counter() - start):8.0f} sim s/wall s")
    update_us = per_call_us(lambda: tracker.update(20.0, eta, nu), 5000)
    print(f"  controller update               {update_us:8.2f} us (reference + law + allocation)")


def scenarios() -> None:
    print("scenarios, recorded to mcap bags")
    print(f"  {'scenario':<18}{'lockstep wall':>14}{'RTF':>8}{'step':>10}{'headless wall':>15}{'RTF':>8}")
    with tempfile.TemporaryDirectory(prefix="maarco-bench-") as tmp:
        for name, scenario in SCENARIOS.items():
            lockstep = run(TwinConfig(Path(tmp) / f"{name}-dds", scenario))
            headless = run_headless(TwinConfig(Path(tmp) / f"{name}-headless", scenario))
            steps = round(scenario.duration * 50)
            print(f"  {name:<18}{lockstep.wall_time_s:>12.2f} s{scenario.duration / lockstep.wall_time_s:>7.1f}x"
                  f"{lockstep.wall_time_s / steps * 1e3:>7.2f} ms{headless.wall_time_s:>13.2f} s"
                  f"{scenario.duration / headless.wall_time_s:>7.0f}x")  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--libraries", action="store_true", help="only the library figures (no ROS)")
    args = parser.parse_args(argv)
    libraries()
    if not args.libraries:
        scenarios()
    return 0


if __name__ == "__main__":
    sys.exit(main())
