"""Benchmarks of the libraries (no ROS): prints microseconds per call and simulated seconds per
wall second. Run with `make bench`."""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from maarco_bringup_scripts.closed_loop import run_closed_loop, scenario_reference
from maarco_bringup_scripts.scenarios import SCENARIOS
from maarco_control.tracker import Tracker
from maarco_sim.model import Integrator, VehicleModel, VehicleState


def per_call_us(function: Callable[[], object], calls: int = 20000) -> float:
    best = float("inf")
    for _ in range(5):
        start = time.perf_counter()
        for _ in range(calls):
            function()
        best = min(best, (time.perf_counter() - start) / calls * 1e6)
    return best


def main() -> None:
    model = VehicleModel()
    eta = np.array([0.1, -0.2, -0.5, 0.05, 0.02, 0.3])
    nu = np.array([0.1, 0.01, -0.02, 0.01, 0.0, 0.05])
    u = np.array([0.5, 0.4, 0.1, 0.1])
    integrator = Integrator(model, dt=0.005)
    x, u_list = VehicleState.from_pose(eta, nu).as_list(), u.tolist()
    tracker = Tracker(VehicleModel())
    tracker.set_reference(scenario_reference(SCENARIOS["sink-yaw-surge"], start_time=0.0))
    print(f"acceleration():              {per_call_us(lambda: model.acceleration(eta, nu, u)):8.2f} us/call")
    print(f"RK4 step (dt = 5 ms):        {per_call_us(lambda: integrator.step_list(x, u_list)):8.2f} us/step")
    steps = 20000
    start = time.perf_counter()
    state = x
    for _ in range(steps):
        state = integrator.step_list(state, u_list)
    wall = time.perf_counter() - start
    print(f"bare integrator, 5 ms step:  {steps * 0.005 / wall:8.0f} sim s per wall s")
    print(
        f"controller update:           {per_call_us(lambda: tracker.update(20.0, eta, nu), 5000):8.2f} us/update"
        "  (reference + law + allocation)"
    )
    for name, scenario in SCENARIOS.items():
        start = time.perf_counter()
        run_closed_loop(scenario, VehicleModel(), Tracker(VehicleModel()))
        wall = time.perf_counter() - start
        print(f"closed loop {name:<17} {scenario.duration / wall:8.0f}x real time (no DDS, no bag)")


if __name__ == "__main__":
    main()
