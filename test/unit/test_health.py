"""The health reports behind /diagnostics (no ROS): simulator, drives and controller levels."""

import numpy as np

from maarco_control.health import ControllerHealth
from maarco_control.tracker import Tracker
from maarco_sim.health import SimulatorHealth
from maarco_sim.model import VehicleModel
from maarco_sim.simulator import Simulator
from maarco_twin.closed_loop import run_closed_loop, scenario_configs
from maarco_twin.scenarios import get_scenario


def test_the_simulator_reports_once_a_second_and_warns_on_a_timeout_and_clipping() -> None:
    sim = Simulator(VehicleModel(), np.zeros(6), 1_000_000_000, cmd_timeout=0.5)
    health = SimulatorHealth(sim, "lockstep", 0.0)
    sim.command([20.0, 0.0, 0.0, 0.0])  # over the 10 N limit: clipped
    reports = []
    for k in range(100):  # 2 s of 20 ms steps, no command after the first
        sim.advance(20_000_000)
        health.stepped()
        if health.due():
            reports.append(health.report(0.1 * (k + 1), paused=False))
    assert len(reports) == 2
    first = {s.name: s for s in reports[0]}
    assert first["maarco: simulator"].level == "WARN"  # the command timed out after 0.5 s
    assert first["maarco: drive left"].level == "WARN" and "clipped" in first["maarco: drive left"].message
    assert first["maarco: drive right"].level == "OK"
    assert dict(first["maarco: drive left"].values)["ballast fill [-]"] == "0.500"


def test_the_controller_warns_past_its_error_threshold() -> None:
    model = VehicleModel()
    tracker = Tracker(model)
    calm, strict = ControllerHealth(tracker, 0.1), ControllerHealth(tracker, 1e-5)
    statuses: dict[str, list[str]] = {"calm": [], "strict": []}

    def on_step(sim: Simulator, step) -> None:  # type: ignore[no-untyped-def]
        for name, health in (("calm", calm), ("strict", strict)):
            status = health.update(sim.time_ns, step)
            if status is not None:
                statuses[name].append(status.level)

    run_closed_loop(get_scenario("surge"), *scenario_configs(get_scenario("surge")), tracker=tracker, on_step=on_step)
    assert len(statuses["calm"]) == 25 and set(statuses["calm"]) == {"OK"}
    assert "WARN" in statuses["strict"]
