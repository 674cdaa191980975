"""When the simulator steps and publishes: the lockstep / realtime / pause / start / stop policy of
`sim_node`, as a pure class (no ROS, no clock of its own) that the node feeds with events.

- **Start gate:** the first odometry goes out once `wait_for_subscribers` subscribers have matched
  for `start_settle` wall seconds, so nobody misses the start of a run; never while paused.
- **lockstep:** a command stamped with the current sim time steps one `period`. Commands stamped
  otherwise answer an earlier (re-published) step and are ignored. With `wait_for_mass_command`
  (a controller that drives the sliding mass too) the step waits for both, the drive command and
  the sliding mass's, stamped with it, whichever comes first. Without a command for
  `lockstep_timeout` wall seconds the odometry is re-published (a late controller gets the current
  state) or, once a controller has answered, the simulation steps on at real-time pace.
- **realtime:** sim time follows the wall clock times `real_time_factor`, in whole publish periods,
  so the odometry stays on the publish-rate grid of sim time.
- **paused:** no sim time passes in either mode; a lockstep command that arrives meanwhile is
  answered by a step on resume.
- **stop time:** no step goes past it (the final state is held).

Every method takes the wall time `now` [s] (monotonic) and returns a `Decision`.
"""

from __future__ import annotations

import dataclasses
from typing import NamedTuple

from maarco_sim.parameters import TimeMode


class Decision(NamedTuple):
    """What the node does now: advance sim time by `step_ns` and publish, or only publish."""

    step_ns: int = 0  # > 0: advance by this much, then publish the state
    publish: bool = False  # publish the current state (when not stepping)
    warning: str | None = None


NOTHING = Decision()


@dataclasses.dataclass
class SteppingPolicy:
    mode: TimeMode
    period_ns: int  # lockstep: sim time per answered command [ns]
    publish_period_ns: int  # realtime: odometry period in sim time [ns]
    real_time_factor: float  # realtime: sim s per wall s
    lockstep_timeout: float  # wall [s]
    stop_time_ns: int | None  # none: never stop
    wait_for_subscribers: int
    paused: bool
    start_settle: float = 0.3  # wall [s] the subscribers must have matched before the first odometry
    wait_for_mass_command: bool = False  # lockstep: a step needs the sliding mass's command too

    started: bool = False
    had_controller: bool = False
    step_on_resume: bool = False
    overdue: bool = False  # lockstep: stepping on at real-time pace without commands
    subscribed_since: float | None = None
    last_publish: float = 0.0  # wall [s]
    realtime_anchor: tuple[float, int] = (0.0, 0)  # (wall [s], sim [ns]) the realtime pace counts from
    drive_stamp_ns: int | None = None  # lockstep: the step the last held drive command answers
    mass_stamp_ns: int | None = None  # and the last held sliding mass command

    # --- events -------------------------------------------------------------------------------
    def on_command(self, stamp_ns: int, sim_time_ns: int) -> tuple[bool, Decision]:
        """A drive command stamped stamp_ns arrived: (hold it?, what to do)."""
        if self.mode == "realtime":
            self.had_controller = True
            return True, NOTHING
        if stamp_ns != sim_time_ns:
            return False, NOTHING  # answers an earlier step (a re-published odometry): already stepped
        self.had_controller = True
        self.drive_stamp_ns = stamp_ns
        return True, self._answered(sim_time_ns)

    def on_mass_command(self, stamp_ns: int, sim_time_ns: int) -> tuple[bool, Decision]:
        """A sliding mass command stamped stamp_ns arrived: (hold it?, what to do). Only a lockstep
        run with wait_for_mass_command ties it to a step; otherwise it is held as it comes."""
        if self.mode == "realtime" or not self.wait_for_mass_command:
            return True, NOTHING
        if stamp_ns != sim_time_ns:
            return False, NOTHING  # answers an earlier step
        self.mass_stamp_ns = stamp_ns
        return True, self._answered(sim_time_ns) if self.drive_stamp_ns == sim_time_ns else NOTHING

    def _answered(self, sim_time_ns: int) -> Decision:
        """The current step has what it waits for, unless the sliding mass's command is still due."""
        if self.wait_for_mass_command and self.mass_stamp_ns != sim_time_ns:
            return NOTHING
        if self.paused:
            self.step_on_resume = True
            return NOTHING
        self.overdue = False
        return self._step(self.period_ns, sim_time_ns)

    def on_lockstep_tick(self, now: float, subscribers: int, sim_time_ns: int) -> Decision:
        """The lockstep watchdog timer fired."""
        if self.paused:
            return NOTHING
        if not self.started:
            return self.try_start(now, subscribers, sim_time_ns)
        if self.stop_time_ns is not None and sim_time_ns >= self.stop_time_ns:
            return NOTHING  # the run is over: no command is due, the node waits to be stopped
        if not self.overdue and now - self.last_publish < self.lockstep_timeout:
            return NOTHING
        if not self.had_controller:
            return Decision(publish=True)  # a late controller gets the current odometry
        self.overdue = True
        return self._step(self.period_ns, sim_time_ns)._replace(
            warning="no command for the current step: stepping on at real-time pace"
        )

    def on_realtime_tick(self, now: float, subscribers: int, sim_time_ns: int) -> Decision:
        """The realtime timer fired: advance to the wall clock in whole publish periods."""
        if not self.started or self.paused:
            self.realtime_anchor = (now, sim_time_ns)
            return self.try_start(now, subscribers, sim_time_ns)
        wall0, sim0 = self.realtime_anchor
        elapsed_ns = (now - wall0) * self.real_time_factor * 1e9
        target = sim0 + int(elapsed_ns // self.publish_period_ns) * self.publish_period_ns
        return self._step(target - sim_time_ns, sim_time_ns) if target > sim_time_ns else NOTHING

    def set_paused(self, paused: bool, now: float, subscribers: int, sim_time_ns: int) -> Decision:
        """`paused` was set (from a parameter)."""
        if paused == self.paused:
            return NOTHING
        self.paused = paused
        if paused:
            return NOTHING
        self.last_publish = now  # no lockstep timeout for the time spent paused
        self.realtime_anchor = (now, sim_time_ns)
        if not self.started:
            return self.try_start(now, subscribers, sim_time_ns)
        if self.step_on_resume:
            self.step_on_resume = False
            return self._step(self.period_ns, sim_time_ns)
        return NOTHING

    def published(self, now: float) -> None:
        """The node published the state at wall time now."""
        self.last_publish = now

    # --- rules --------------------------------------------------------------------------------
    def try_start(self, now: float, subscribers: int, sim_time_ns: int) -> Decision:
        """The start gate (see the module); also called once when the node is up."""
        if self.started or self.paused:
            return NOTHING
        if subscribers < self.wait_for_subscribers:
            self.subscribed_since = None
            return NOTHING
        if self.subscribed_since is None:
            self.subscribed_since = now
        if self.wait_for_subscribers == 0 or now - self.subscribed_since >= self.start_settle:
            self.started = True
            self.realtime_anchor = (now, sim_time_ns)  # realtime counts from the start
            return Decision(publish=True)
        return NOTHING

    def _step(self, duration_ns: int, sim_time_ns: int) -> Decision:
        if self.stop_time_ns is not None:
            duration_ns = min(duration_ns, self.stop_time_ns - sim_time_ns)
        return Decision(step_ns=duration_ns) if duration_ns > 0 else NOTHING
