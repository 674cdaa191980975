"""sim_node's stepping policy as a pure class (no ROS): start gate, lockstep, realtime, pause, stop."""

from typing import Any

from maarco_sim.stepping import Decision, SteppingPolicy

MS = 1_000_000  # [ns]
START = 1_000 * MS


def policy(**changes: Any) -> SteppingPolicy:
    values: dict[str, Any] = {
        "mode": "lockstep",
        "period_ns": 20 * MS,
        "publish_period_ns": 20 * MS,
        "real_time_factor": 1.0,
        "lockstep_timeout": 1.0,
        "stop_time_ns": None,
        "wait_for_subscribers": 0,
        "paused": False,
    }
    values.update(changes)
    return SteppingPolicy(**values)


def test_start_gate_waits_for_subscribers_to_settle() -> None:
    p = policy(wait_for_subscribers=2)
    assert p.try_start(0.0, 1, START) == Decision()
    assert p.try_start(0.1, 2, START) == Decision()  # matched, settling
    assert p.on_lockstep_tick(0.2, 2, START) == Decision()
    assert p.on_lockstep_tick(0.45, 2, START) == Decision(publish=True)
    assert p.started


def test_start_gate_restarts_its_settle_time_when_a_subscriber_leaves() -> None:
    p = policy(wait_for_subscribers=2)
    p.try_start(0.0, 2, START)
    p.try_start(0.2, 1, START)
    assert p.try_start(0.35, 2, START) == Decision()
    assert p.try_start(0.7, 2, START) == Decision(publish=True)


def test_no_start_while_paused_then_start_on_resume() -> None:
    p = policy(paused=True)
    assert p.try_start(0.0, 0, START) == Decision()
    assert p.set_paused(False, 1.0, 0, START) == Decision(publish=True)


def test_lockstep_steps_once_per_command_of_the_current_stamp() -> None:
    p = policy()
    p.try_start(0.0, 0, START)
    assert p.on_command(START, START) == (True, Decision(step_ns=20 * MS))
    assert p.on_command(START - 20 * MS, START) == (False, Decision())  # answers an earlier step


def test_lockstep_timeout_republishes_before_a_controller_then_steps_on() -> None:
    p = policy(lockstep_timeout=1.0)
    p.try_start(0.0, 0, START)
    p.published(0.0)
    assert p.on_lockstep_tick(0.5, 0, START) == Decision()
    assert p.on_lockstep_tick(1.0, 0, START) == Decision(publish=True)  # no controller yet
    p.on_command(START, START)
    p.published(1.1)
    assert p.on_lockstep_tick(1.5, 1, START + 20 * MS) == Decision()
    decision = p.on_lockstep_tick(2.2, 1, START + 20 * MS)
    assert decision.step_ns == 20 * MS and decision.warning is not None
    p.published(2.2)
    assert p.on_lockstep_tick(2.22, 1, START + 40 * MS).step_ns == 20 * MS  # steps on at every tick
    p.on_command(START + 60 * MS, START + 60 * MS)  # a command again: back to lockstep
    p.published(2.25)
    assert p.on_lockstep_tick(2.27, 1, START + 80 * MS) == Decision()


def test_a_command_while_paused_is_answered_on_resume() -> None:
    p = policy()
    p.try_start(0.0, 0, START)
    p.set_paused(True, 0.1, 1, START)
    assert p.on_command(START, START) == (True, Decision())
    assert p.on_lockstep_tick(5.0, 1, START) == Decision()  # no timeout while paused
    assert p.set_paused(False, 6.0, 1, START) == Decision(step_ns=20 * MS)
    assert p.on_lockstep_tick(6.5, 1, START + 20 * MS) == Decision()  # the pause did not count


def test_no_step_past_the_stop_time() -> None:
    p = policy(stop_time_ns=START + 30 * MS)
    p.try_start(0.0, 0, START)
    assert p.on_command(START, START)[1] == Decision(step_ns=20 * MS)
    assert p.on_command(START + 20 * MS, START + 20 * MS)[1] == Decision(step_ns=10 * MS)
    assert p.on_command(START + 30 * MS, START + 30 * MS)[1] == Decision()


def test_realtime_follows_the_wall_clock_on_the_publish_grid() -> None:
    p = policy(mode="realtime", real_time_factor=2.0, publish_period_ns=20 * MS)
    assert p.on_realtime_tick(10.0, 0, START) == Decision(publish=True)  # started, anchored
    assert p.on_realtime_tick(10.015, 0, START) == Decision(step_ns=20 * MS)  # 30 ms of sim time: one period
    assert p.on_realtime_tick(10.016, 0, START + 20 * MS) == Decision()
    assert p.on_realtime_tick(10.105, 0, START + 20 * MS) == Decision(step_ns=180 * MS)  # 210 ms: 10 periods
    assert p.on_command(0, START) == (True, Decision())  # commands are held, never step


def test_realtime_pause_holds_sim_time_and_reanchors() -> None:
    p = policy(mode="realtime")
    p.on_realtime_tick(0.0, 0, START)
    p.set_paused(True, 0.0, 0, START)
    assert p.on_realtime_tick(5.0, 0, START) == Decision()
    p.set_paused(False, 5.0, 0, START)
    assert p.on_realtime_tick(5.05, 0, START) == Decision(step_ns=40 * MS)


def test_realtime_started_at_once_counts_from_its_start() -> None:
    """A simulator that starts unpaused in realtime steps by the wall time since its start."""
    p = policy(mode="realtime")
    assert p.try_start(500.0, 0, START) == Decision(publish=True)
    assert p.on_realtime_tick(500.05, 0, START) == Decision(step_ns=40 * MS)


def test_at_the_stop_time_the_lockstep_timeout_neither_steps_nor_warns() -> None:
    """A finished run waits to be stopped (the recorder catching up): nothing is overdue."""
    stop = START + 40 * MS
    p = policy(stop_time_ns=stop)
    p.try_start(0.0, 0, START)
    p.on_command(START, START)
    p.on_command(START + 20 * MS, START + 20 * MS)  # the last step, to the stop time
    p.published(0.1)
    assert p.on_lockstep_tick(5.0, 0, stop) == Decision()
    assert not p.overdue
