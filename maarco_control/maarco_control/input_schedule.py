"""Open-loop drive schedules (docs/identification.md): drive commands against time, played to the
simulator with no feedback, to excite the vehicle for identification or to repeat a real
vehicle's inputs.

A schedule is a CSV file with the header `time,T_L,T_R,b_L,b_R`: time [s] from the scenario
start, non-decreasing, and the four commands [N]. Each row holds from its time until the next
row's (a zero-order hold); before the first row the commands are zero; the last row's time is
the end of the run. `excitation` makes the built-in `excite` schedule: steps and multisines on the
four actuated motions (surge, yaw, heave, roll), within the drives' limits.
"""

from __future__ import annotations

import csv
import dataclasses
import math
from pathlib import Path

import numpy as np

from maarco_sim.model.kinematics import Array

HEADER = ("time", "T_L", "T_R", "b_L", "b_R")
TIME_TOLERANCE = 1e-9  # a row due within this of a control cycle applies at that cycle [s]


class InputScheduleError(ValueError):
    """A schedule file that cannot be used (the message names the file and the line)."""


@dataclasses.dataclass(frozen=True)
class InputSchedule:
    """Commands u = [T_L, T_R, b_L, b_R] [N] from times [s] after the scenario start."""

    times: Array  # (n,), non-decreasing [s]
    commands: Array  # (n, 4) [N]

    def __post_init__(self) -> None:
        times, commands = np.asarray(self.times, dtype=float), np.asarray(self.commands, dtype=float)
        if times.ndim != 1 or commands.shape != (len(times), 4) or len(times) == 0:
            raise InputScheduleError(
                f"a schedule needs n times and n x 4 commands, got {times.shape}, {commands.shape}"
            )
        if not (np.isfinite(times).all() and np.isfinite(commands).all()):
            raise InputScheduleError("a schedule's times and commands must be finite")
        if times[0] < 0.0 or np.any(np.diff(times) < 0.0):
            raise InputScheduleError("a schedule's times must start at or after 0 and never decrease")
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "commands", commands)

    @property
    def duration(self) -> float:
        """The last row's time: the end of the run [s]."""
        return float(self.times[-1])

    def command_at(self, t: float) -> list[float]:
        """The commands in force at t [s] after the start (zeros before the first row)."""
        k = int(np.searchsorted(self.times, t + TIME_TOLERANCE, side="right")) - 1
        return [0.0, 0.0, 0.0, 0.0] if k < 0 else self.commands[k].tolist()

    def write_csv(self, path: Path) -> None:
        """The schedule as a CSV file that `read_csv` reads back exactly (repr of each float)."""
        with path.open("w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(HEADER)
            for t, row in zip(self.times.tolist(), self.commands.tolist(), strict=True):
                writer.writerow([repr(t), *(repr(v) for v in row)])


def read_csv(path: str | Path) -> InputSchedule:
    """The schedule in a CSV file; InputScheduleError naming the file and line of what is wrong."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as error:
        raise InputScheduleError(f"cannot read input schedule {path}: {error.strerror or error}") from None
    rows = list(csv.reader(text.splitlines()))
    if not rows or tuple(cell.strip() for cell in rows[0]) != HEADER:
        raise InputScheduleError(f"{path}:1: the header must be {','.join(HEADER)}")
    times: list[float] = []
    commands: list[list[float]] = []
    for line, row in enumerate(rows[1:], start=2):
        if not row or all(not cell.strip() for cell in row):
            continue
        if len(row) != len(HEADER):
            raise InputScheduleError(
                f"{path}:{line}: expected {len(HEADER)} values ({','.join(HEADER)}), got {len(row)}"
            )
        try:
            values = [float(cell) for cell in row]
        except ValueError:
            raise InputScheduleError(f"{path}:{line}: not a number in {','.join(row)}") from None
        if not all(math.isfinite(v) for v in values):
            raise InputScheduleError(f"{path}:{line}: values must be finite, got {','.join(row)}")
        if values[0] < 0.0 or (times and values[0] < times[-1]):
            raise InputScheduleError(f"{path}:{line}: time {values[0]:g} s is before the previous row's (or < 0)")
        times.append(values[0])
        commands.append(values[1:])
    if not times:
        raise InputScheduleError(f"{path}: no rows after the header")
    return InputSchedule(np.array(times), np.array(commands))


@dataclasses.dataclass(frozen=True)
class Excitation:
    """Peak amplitudes of the four actuated motions [N] and how the schedule is made."""

    duration: float = 60.0  # [s]
    rate: float = 50.0  # rows per second [Hz]: the control rate
    surge: float = 1.0  # T_L + T_R
    yaw: float = 0.25  # T_R - T_L
    heave: float = 0.6  # b_L + b_R
    roll: float = 0.2  # b_L - b_R
    seed: int = 1


def excitation(spec: Excitation, thrust_max: float, ballast_max: float) -> InputSchedule:
    """The `excite` schedule: on each actuated motion, random steps (held 1.5-5 s, which excite
    added mass and drag over a range of speeds) plus a multisine of four frequencies from 0.05 to
    1.2 Hz with Schroeder phases (which excite the roll and pitch dynamics, and z_b with them);
    each motion's frequencies are its own, so the motions stay apart. Clipped to the limits [N]."""
    if not (spec.duration > 0.0 and spec.rate > 0.0):
        raise InputScheduleError(f"an excitation needs a duration and a rate > 0, got {spec.duration}, {spec.rate}")
    rng = np.random.default_rng(spec.seed)
    t = np.arange(round(spec.duration * spec.rate) + 1) / spec.rate
    motions = []
    for index, amplitude in enumerate((spec.surge, spec.yaw, spec.heave, spec.roll)):
        frequencies = np.geomspace(0.05, 1.2, 16)[index::4]  # interleaved: each motion its own
        phases = np.pi * np.arange(1, 5) ** 2 / 4.0  # Schroeder: a low crest factor
        multisine = np.sum(np.sin(2.0 * np.pi * frequencies[:, None] * t + phases[:, None]), axis=0)
        multisine /= np.abs(multisine).max()
        steps = np.zeros_like(t)
        start = 0.0
        while start < spec.duration:
            hold = rng.uniform(1.5, 5.0)
            steps[(t >= start) & (t < start + hold)] = rng.uniform(-1.0, 1.0)
            start += hold
        motions.append(amplitude * (0.6 * steps + 0.4 * multisine))
    surge, yaw, heave, roll = motions
    commands = np.column_stack([0.5 * (surge - yaw), 0.5 * (surge + yaw), 0.5 * (heave + roll), 0.5 * (heave - roll)])
    limits = np.array([thrust_max, thrust_max, ballast_max, ballast_max])
    return InputSchedule(t, np.clip(commands, -limits, limits))
