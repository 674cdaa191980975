"""Scenario files (docs/scenarios.md, Scenario files): YAML that users write, read into a `Scenario`,
ROS-free. The built-ins are such files, in `maarco_twin/scenarios/library/`.

    name: drive-fault                       # required
    description: sink-yaw-surge, the left drive at half thrust from t = 30 s
    preset: default                         # default | paper | realistic (a run's --preset wins)
    initial:                                # all optional
      pose: [0, 0, 0, 0, 0, 0]              # [x, y, z, roll, pitch, yaw] in odom [m, rad]
      velocity: [0, 0, 0, 0, 0, 0]          # nu in base_link [m/s, rad/s]
      fill: [0.5, 0.5]                      # the drums' water, 0 empty to 1 full (water ballast)
    world: beach.yaml                       # optional: the ground (docs/terrain.md), relative to this file
    environment:                            # optional: the water current (docs/realism.md)
      current_mean: [0, 0.1, 0]             # [m/s] in odom
      current_sigma: [0.02, 0.02, 0]        # [m/s]
      current_time_constant: 10             # [s]
      current_seed: 0
    waypoints:                              # reached at `time` [s] from the start
      - {time: 15, pose: [0, 0, -1, 0]}     # [x, y, z, yaw]; from the previous one, minimum jerk
      - {time: 17, pose: [0, 0, -1, 0]}     # the same pose again: a hold
      - {time: 27, pose: [0, 0, -1, 0], pitch: 0.3}  # optional: pitch [rad], nose down (sliding mass)
      - {time: 40, pose: [0, 0, -1, 0], roll: pi}    # optional: roll [rad], starboard down (the drums' ballast)
    inputs:                                 # instead of waypoints: drive commands played open loop
      file: schedule.csv                    # time,T_L,T_R,b_L,b_R (relative to this file), or
      excite: {duration: 60, seed: 1}       # the built-in excitation (maarco_control.input_schedule)
    faults:                                 # optional: from `time` on, for `drive` (left | right | both)
      - {time: 30, drive: left, thrust_efficiency: 0.5}   # also drive_stopped, ballast_stuck, ballast_leak
    parameters:                             # optional: any node parameter, by node
      sim_node: {integrator_dt: 0.005}
      controller_node: {k_gain: [10, 10, 10, 1, 1, 1]}

A scenario has `waypoints` (tracked by the controller) or `inputs` (no feedback), not both. The
reference starts at the initial pose's [x, y, z, yaw]. A number may be written as an
expression of pi ("-pi/4"). A bad file raises ScenarioFileError naming the key, with the line.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

from maarco_control.input_schedule import Excitation, InputSchedule, InputScheduleError, excitation, read_csv
from maarco_control.parameters import CONTROLLER_NODE_PARAMETERS
from maarco_ros.parameter_table import ParameterError
from maarco_ros.yaml_document import DocumentReader, read_document, read_text
from maarco_sim.faults import DriveFaults
from maarco_sim.model import VehicleModel
from maarco_sim.model.params import PRESETS
from maarco_sim.parameters import SIM_NODE_PARAMETERS
from maarco_sim.world_file import WorldFileError, load_world
from maarco_twin.scenarios.scenario import FaultEvent, Scenario, Segment

TOP_KEYS = {
    "name",
    "description",
    "preset",
    "initial",
    "environment",
    "world",
    "waypoints",
    "inputs",
    "faults",
    "parameters",
}
INPUT_KEYS = {"file", "excite"}
INITIAL_KEYS = {"pose": 6, "velocity": 6, "fill": 2}
ENVIRONMENT_KEYS = {"current_mean", "current_sigma", "current_time_constant", "current_seed"}
FAULT_FIELDS = {"thrust_efficiency": float, "drive_stopped": bool, "ballast_stuck": bool, "ballast_leak": float}
DRIVES = {"left": (0,), "right": (1,), "both": (0, 1)}
NODE_TABLES = {table.node: table for table in (SIM_NODE_PARAMETERS, CONTROLLER_NODE_PARAMETERS)}


class ScenarioFileError(ValueError):
    """A scenario file that cannot be run; the message names the file, the key and the line."""


def read_scenario(text: str, source: str = "<scenario>", base: Path | None = None) -> Scenario:
    """The scenario of a YAML document; ScenarioFileError naming the key and line if it is bad.
    An `inputs: {file: ...}` is relative to `base` (the scenario file's folder)."""
    document = read_document(text, source, ScenarioFileError)
    r = document.reader
    data = r.mapping(document.data, (), TOP_KEYS)
    if "name" not in data:
        raise r.fail(("name",), "missing (required)")
    if ("waypoints" in data) == ("inputs" in data):
        raise r.fail(("waypoints",), "give waypoints (tracked) or inputs (open loop), one of the two")
    name = data["name"]
    if not isinstance(name, str) or not name:
        raise r.fail(("name",), f"expected a name, got {name!r}")
    description = data.get("description", "")
    preset = data.get("preset")
    if preset is not None and preset not in PRESETS:
        raise r.fail(("preset",), f"unknown preset {preset!r}; known: {', '.join(PRESETS)}")
    initial = r.mapping(data.get("initial", {}), ("initial",), set(INITIAL_KEYS))
    values = {key: r.numbers(initial[key], ("initial", key), n) for key, n in INITIAL_KEYS.items() if key in initial}
    fill = values.get("fill")
    if fill is not None and not all(0.0 <= f <= 1.0 for f in fill):
        raise r.fail(("initial", "fill"), f"each fill must be in [0, 1], got {list(fill)}")
    pose = values.get("pose", (0.0,) * 6)
    environment = r.mapping(data.get("environment", {}), ("environment",), ENVIRONMENT_KEYS)
    for key, value in environment.items():
        try:
            SIM_NODE_PARAMETERS[key].coerce(value)
        except ParameterError as error:
            raise r.fail(("environment", key), str(error)) from None
    inputs = _inputs(r, data["inputs"], base) if "inputs" in data else None
    segments = (Segment(inputs.duration, None),) if inputs is not None else _segments(r, data["waypoints"])
    faults = _faults(r, data.get("faults", []))
    parameters = _parameters(r, data.get("parameters", {}))
    world = _world(r, data["world"], base) if "world" in data else None
    return Scenario(
        name,
        str(description),
        segments,
        start=(pose[0], pose[1], pose[2], pose[5]),
        preset=preset,
        initial_pose=pose,
        initial_velocity=values.get("velocity", (0.0,) * 6),
        initial_fill=None if fill is None else (fill[0], fill[1]),
        environment=dict(environment),
        faults=faults,
        parameters=parameters,
        inputs=inputs,
        world=world,
    )


def _world(r: DocumentReader, value: Any, base: Path | None) -> Path:
    """The scenario's world file, relative to the scenario's folder, read to check it."""
    if not isinstance(value, str) or not value:
        raise r.fail(("world",), f"expected a world file's path, got {value!r}")
    file = Path(value)
    file = file if file.is_absolute() or base is None else base / file
    try:
        load_world(file)
    except WorldFileError as error:
        raise r.fail(("world",), str(error)) from None
    return file.resolve()


def _segments(r: DocumentReader, waypoints: Any) -> tuple[Segment, ...]:
    if not isinstance(waypoints, list) or not waypoints:
        raise r.fail(("waypoints",), "expected a list of {time, pose}")
    segments, previous = [], 0.0
    for k, raw in enumerate(waypoints):
        path = ("waypoints", k)
        item = r.mapping(raw, path, {"time", "pose", "pitch", "roll"})
        for key in ("time", "pose"):
            if key not in item:
                raise r.fail((*path, key), "missing (required)")
        time = r.number(item["time"], (*path, "time"))
        if time <= previous:
            raise r.fail((*path, "time"), f"times must increase from 0: {time} s after {previous} s")
        x, y, z, yaw = r.numbers(item["pose"], (*path, "pose"), 4)
        pitch = r.number(item["pitch"], (*path, "pitch")) if "pitch" in item else 0.0
        if not abs(pitch) < math.pi / 2:
            raise r.fail((*path, "pitch"), f"the pitch must be within (-pi/2, pi/2), got {pitch}")
        roll = r.number(item["roll"], (*path, "roll")) if "roll" in item else 0.0
        segments.append(Segment(time - previous, (x, y, z, yaw), pitch, roll))
        previous = time
    return tuple(segments)


def _faults(r: DocumentReader, events: Any) -> tuple[FaultEvent, ...]:
    if not isinstance(events, list):
        raise r.fail(("faults",), "expected a list of {time, drive, ...}")
    active = DriveFaults()
    out, previous = [], -math.inf
    for k, raw in enumerate(events):
        path = ("faults", k)
        item = r.mapping(raw, path, {"time", "drive", *FAULT_FIELDS})
        if "time" not in item or "drive" not in item:
            raise r.fail((*path, "time" if "time" not in item else "drive"), "missing (required)")
        time = r.number(item["time"], (*path, "time"))
        if time < max(previous, 0.0):
            raise r.fail((*path, "time"), f"fault times must not decrease and start at 0 or later, got {time}")
        drives = DRIVES.get(item["drive"])
        if drives is None:
            raise r.fail((*path, "drive"), f"expected left, right or both, got {item['drive']!r}")
        changes: dict[str, tuple[Any, Any]] = {}
        for field, kind in FAULT_FIELDS.items():
            if field not in item:
                continue
            value = item[field]
            if kind is bool and not isinstance(value, bool):
                raise r.fail((*path, field), f"expected true or false, got {value!r}")
            value = value if kind is bool else r.number(value, (*path, field))
            pair = list(getattr(active, field))
            for drive in drives:
                pair[drive] = value
            changes[field] = (pair[0], pair[1])
        try:
            active = dataclasses.replace(active, **changes)
        except ValueError as error:
            raise r.fail(path, str(error)) from None
        out.append(FaultEvent(time, active))
        previous = time
    return tuple(out)


def _inputs(r: DocumentReader, raw: Any, base: Path | None) -> InputSchedule:
    inputs = r.mapping(raw, ("inputs",), INPUT_KEYS)
    if len(inputs) != 1:
        raise r.fail(("inputs",), "expected one of: file (a CSV schedule) or excite (the built-in excitation)")
    if "file" in inputs:
        file = Path(str(inputs["file"]))
        try:
            return read_csv(file if file.is_absolute() or base is None else base / file)
        except InputScheduleError as error:
            raise r.fail(("inputs", "file"), str(error)) from None
    fields = {f.name: f.type for f in dataclasses.fields(Excitation)}
    spec = r.mapping(inputs["excite"] or {}, ("inputs", "excite"), set(fields))
    values: dict[str, Any] = {}
    for key, value in spec.items():
        if key == "seed":
            if isinstance(value, bool) or not isinstance(value, int):
                raise r.fail(("inputs", "excite", key), f"expected an integer, got {value!r}")
            values[key] = value
        else:
            values[key] = r.number(value, ("inputs", "excite", key))
    limits = VehicleModel().coeff
    try:
        return excitation(Excitation(**values), limits.thrust_max, limits.ballast_max)
    except InputScheduleError as error:
        raise r.fail(("inputs", "excite"), str(error)) from None


def _parameters(r: DocumentReader, parameters: Any) -> dict[str, dict[str, Any]]:
    parameters = r.mapping(parameters, ("parameters",), set(NODE_TABLES))
    out: dict[str, dict[str, Any]] = {}
    for node, raw in parameters.items():
        table = NODE_TABLES[node]
        values = r.mapping(raw, ("parameters", node), set(table.specs))
        for key, value in values.items():
            try:
                table[key].coerce(value)
            except ParameterError as error:
                raise r.fail(("parameters", node, key), str(error)) from None
        out[node] = dict(values)
    return out


def load_scenario(path: str | Path) -> Scenario:
    """The scenario of a file; ScenarioFileError if it is missing or bad."""
    file = Path(path)
    return read_scenario(read_text(file, ScenarioFileError), str(file), file.parent)
