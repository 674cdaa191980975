"""Drive faults injected into the simulated vehicle (ROS-free), for testing autonomy stacks: the
controller is not told, the drives just stop doing what they are asked.

    faults = DriveFaults(thrust_efficiency=(0.5, 1.0))       # the left drive gives half its thrust
    simulator.set_faults(faults)                             # from the next step on

Per drive, [left, right], acting on the input the drives apply (after limits and actuator lag):

- thrust efficiency eta in [0, 1]: T_i <- eta_i T_i;
- drive stopped: T_i <- 0 (the screw does not turn);
- ballast stuck: b_i stays at the value it had when the fault came;
- ballast leak Q_i >= 0 [m^3/s]: water runs into the drum, so the ballast force falls by rho g Q_i
  every second, from whatever the pump sets, until the drum is full (b_i = -ballast_max).

With no fault active the simulator does not call this at all: the healthy vehicle is the paper's,
bit for bit.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Sequence
from typing import Any

Pair = tuple[float, float]


@dataclasses.dataclass(frozen=True)
class DriveFaults:
    """The faults of both drives, [left, right] (maarco_msgs/DriveFaults)."""

    thrust_efficiency: Pair = (1.0, 1.0)  # [-]
    drive_stopped: tuple[bool, bool] = (False, False)
    ballast_stuck: tuple[bool, bool] = (False, False)
    ballast_leak: Pair = (0.0, 0.0)  # [m^3/s]

    def __post_init__(self) -> None:
        for name in ("thrust_efficiency", "drive_stopped", "ballast_stuck", "ballast_leak"):
            if len(getattr(self, name)) != 2:
                raise ValueError(f"{name}: expected [left, right], got {getattr(self, name)!r}")
        for value in self.thrust_efficiency:
            if not (math.isfinite(value) and 0.0 <= value <= 1.0):
                raise ValueError(f"thrust_efficiency must be in [0, 1], got {value!r}")
        for value in self.ballast_leak:
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"ballast_leak must be a flow >= 0 m^3/s, got {value!r}")

    @property
    def active(self) -> bool:
        """Any drive is faulty."""
        return self != HEALTHY

    def describe(self, drive: int) -> list[str]:
        """The faults of drive 0 (left) or 1 (right), in words."""
        words = []
        if self.drive_stopped[drive]:
            words.append("drive stopped")
        elif self.thrust_efficiency[drive] != 1.0:
            words.append(f"thrust efficiency {self.thrust_efficiency[drive]:g}")
        if self.ballast_stuck[drive]:
            words.append("ballast stuck")
        if self.ballast_leak[drive] > 0.0:
            words.append(f"ballast leak {self.ballast_leak[drive]:g} m^3/s")
        return words


HEALTHY = DriveFaults()


class FaultyDrives:
    """Applies a DriveFaults to the drives' input, step by step (it keeps the stuck fills and the
    water leaked in)."""

    def __init__(self, faults: DriveFaults, applied: list[float], rho: float, g: float, ballast_max: float) -> None:
        """From the input applied when the faults come [T_L, T_R, b_L, b_R] [N]; rho [kg/m^3], g
        [m/s^2], ballast_max [N]."""
        self.faults = faults
        self.stuck_ballast = applied[2:]  # [N]
        self.leaked = [0.0, 0.0]  # the ballast force lost to the leak so far [N]
        self.leak_rate = [rho * g * q for q in faults.ballast_leak]  # [N/s]
        self.ballast_max = ballast_max

    def thrusts(self, u: list[float]) -> list[float]:
        """u with the thrust faults applied and the ballast as commanded (with water ballast the
        stuck fills and the leaks act on the water itself)."""
        f = self.faults
        return [0.0 if f.drive_stopped[i] else u[i] * f.thrust_efficiency[i] for i in (0, 1)] + list(u[2:])

    def apply(self, u: list[float], h: float) -> list[float]:
        """The input [N] the faulty drives give for the healthy input u over the step h [s]."""
        f = self.faults
        out = list(u)
        for i in (0, 1):
            out[i] = 0.0 if f.drive_stopped[i] else u[i] * f.thrust_efficiency[i]
            ballast = self.stuck_ballast[i] if f.ballast_stuck[i] else u[2 + i]
            if self.leak_rate[i]:
                self.leaked[i] = min(self.leaked[i] + self.leak_rate[i] * h, 2.0 * self.ballast_max)
            out[2 + i] = max(ballast - self.leaked[i], -self.ballast_max)
        return out


def fault_schedule_text(events: Sequence[Any]) -> str:
    """sim_node's `fault_schedule`: JSON, a list of [time [s of scenario time], {field: [left, right]}]
    for FaultEvent-like events (a `time` and a DriveFaults `faults`)."""
    return json.dumps([[event.time, dataclasses.asdict(event.faults)] for event in events])


def parse_fault_schedule(text: str) -> list[tuple[float, DriveFaults]]:
    """The events of a `fault_schedule` string, in time order; ValueError naming what is wrong."""
    if not text.strip():
        return []
    try:
        raw = json.loads(text)
    except json.JSONDecodeError as error:
        raise ValueError(f"fault_schedule is not JSON: {error}") from None
    if not isinstance(raw, list):
        raise ValueError("fault_schedule: expected a list of [time, {faults}]")
    events = []
    for k, item in enumerate(raw):
        if not (isinstance(item, list) and len(item) == 2 and isinstance(item[1], dict)):
            raise ValueError(f"fault_schedule[{k}]: expected [time, {{faults}}], got {item!r}")
        time, fields = item
        if not (isinstance(time, int | float) and math.isfinite(time) and time >= 0.0):
            raise ValueError(f"fault_schedule[{k}]: time must be a number of seconds >= 0, got {time!r}")
        unknown = set(fields) - {f.name for f in dataclasses.fields(DriveFaults)}
        if unknown:
            raise ValueError(f"fault_schedule[{k}]: unknown field(s) {', '.join(sorted(unknown))}")
        events.append((float(time), DriveFaults(**{name: tuple(value) for name, value in fields.items()})))
    return sorted(events, key=lambda event: event[0])
