"""Sweeps and Monte Carlo (ROS-free): a spec, its seeded samples, and one chunk of them run as a
batch (maarco_twin.batch). `maarco sweep` (maarco_bringup_scripts.sweep) spreads the chunks
over processes or a Dask cluster; docs/sweeps.md describes the spec:

    name: drag-and-gains
    scenario: sink-yaw-surge           # or scenario: {choice: [surge, sink-yaw-surge]}
    sampling: random                   # random (samples, seed) or grid (every combination)
    samples: 1000
    seed: 1
    parameters:
      vehicle.c_dn: {uniform: [0.8, 1.6]}         # plant and controller model alike
      plant.coefficients.X_uu: {normal: [-2.6, 0.3]}
      plant.z_b: {loguniform: [0.005, 0.02]}
      k_gain: {grid: [5, 10, 20]}                   # all six; k_gain.yaw one of them
      initial_offset.x: {normal: [0, 0.05]}
      actuator.thrust_time_constant: {uniform: [0, 0.3]}
      current.y: {normal: [0, 0.03]}                # the current's mean in odom [m/s]
      current_sigma.y: {uniform: [0, 0.02]}         # its fluctuation (seeded with the run's number)
      world.material: {choice: [snow, sandy_loam]}  # a world scenario's ground (sim_node's world_material)
      world.tilt.x: {uniform: [0, 0.2]}             # added to its plane's slope (world_tilt) [-]
      tow_force: {uniform: [0, 20]}                 # a load towed behind on the ground [N]
    thresholds: {pos_max_m: 0.05, heading_max_rad: 0.05}
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numba
import numpy as np
import yaml

from maarco_control.controller_config import ControllerConfig
from maarco_sim.model import ActuatorDynamics, ParameterError
from maarco_sim.model.params import OVERRIDE_PREFIX, PARAMETER_NAMES, PRESETS, VEHICLE_PARAMETERS
from maarco_sim.sim_config import SimConfig
from maarco_twin.batch import VehicleConfig, check_batchable, run_batch
from maarco_twin.closed_loop import scenario_configs
from maarco_twin.scenarios import Scenario, get_scenario

DOFS = ("x", "y", "z", "roll", "pitch", "yaw")
DISTRIBUTIONS = ("uniform", "normal", "loguniform", "grid", "choice")
SCORES = (
    "pos_rms_m",
    "pos_max_m",
    "heading_max_rad",
    "roll_max_rad",
    "pitch_max_rad",
    "peak_thrust_left_n",
    "peak_thrust_right_n",
    "peak_ballast_left_n",
    "peak_ballast_right_n",
    "saturated_steps",
    "clipped_steps",
    "flipped",
    "non_finite",
    "diverged",
)
TOP_KEYS = {
    "name",
    "scenario",
    "preset",
    "sampling",
    "samples",
    "seed",
    "parameters",
    "thresholds",
    "chunk",
    "integrator_dt",
}
# sim_node's realism parameters a spec may sweep as sim.<name> (docs/realism.md)
REALISM_KEYS = (
    "water_ballast",
    "surface",
    "screw_drives",
    "fill_time_constant",
    "pump_flow_max",
    "surface_z",
    "hydrostatic_slices",
    "screw_n_max",
    "screw_motor_time_constant",
    "screw_lead",
    "screw_efficiency",
    "screw_torque_max",
)


class SweepSpecError(ValueError):
    """A sweep spec that cannot be run (the message names the key)."""


@dataclasses.dataclass(frozen=True)
class Distribution:
    kind: str
    values: tuple[Any, ...]

    def sample(self, rng: np.random.Generator, count: int) -> list[Any]:
        a = self.values
        if self.kind == "uniform":
            return list(rng.uniform(a[0], a[1], count).tolist())
        if self.kind == "normal":
            return list(rng.normal(a[0], a[1], count).tolist())
        if self.kind == "loguniform":
            return list(np.exp(rng.uniform(math.log(a[0]), math.log(a[1]), count)).tolist())
        return [a[i] for i in rng.integers(0, len(a), count)]  # grid or choice, drawn at random


@dataclasses.dataclass(frozen=True)
class SweepSpec:
    name: str
    scenario: Distribution  # choice of scenario names
    preset: Distribution | None  # choice of presets; None: each scenario's own (else default)
    sampling: str
    samples: int
    seed: int
    parameters: dict[str, Distribution]
    thresholds: dict[str, float]
    chunk: int
    integrator_dt: float

    def fingerprint(self) -> str:
        """What a resumed sweep must match (everything that changes its rows)."""
        data = dataclasses.asdict(self)
        data.pop("thresholds")
        return hashlib.sha256(json.dumps(data, sort_keys=True, default=str).encode()).hexdigest()[:16]


def _fail(key: str, message: str) -> SweepSpecError:
    return SweepSpecError(f"{key}: {message}")


def _distribution(key: str, raw: Any) -> Distribution:
    if not isinstance(raw, Mapping) or len(raw) != 1 or next(iter(raw)) not in DISTRIBUTIONS:
        raise _fail(key, f"expected one of {{{', '.join(DISTRIBUTIONS)}: [...]}}, got {raw!r}")
    kind, values = next(iter(raw.items()))
    if not isinstance(values, list) or not values:
        raise _fail(key, f"{kind} needs a list, got {values!r}")
    if kind in ("grid", "choice"):
        return Distribution(kind, tuple(values))
    if len(values) != 2 or not all(isinstance(v, int | float) and math.isfinite(v) for v in values):
        raise _fail(key, f"{kind} needs two finite numbers, got {values!r}")
    low, high = (float(v) for v in values)
    if kind == "uniform" and not low < high:
        raise _fail(key, f"uniform needs low < high, got [{low:g}, {high:g}]")
    if kind == "normal" and not high > 0.0:
        raise _fail(key, f"normal needs a standard deviation > 0, got {high:g}")
    if kind == "loguniform" and not 0.0 < low < high:
        raise _fail(key, f"loguniform needs 0 < low < high, got [{low:g}, {high:g}]")
    return Distribution(kind, (low, high))


def _names(key: str, raw: Any) -> Distribution:
    """A name, or {choice: [...]} / {grid: [...]} of names (the scenario, the preset)."""
    names = _distribution(key, raw) if isinstance(raw, dict) else Distribution("choice", (raw,))
    if names.kind not in ("choice", "grid"):
        raise _fail(key, f"a {key} is a name, or {{choice: [...]}} / {{grid: [...]}} of names")
    return names


def _check_parameter(key: str) -> None:
    """SweepSpecError unless `key` names something a batch vehicle has."""
    head, _, rest = key.partition(".")
    if head in ("plant", "controller", "vehicle"):
        name = rest
        if name.startswith(OVERRIDE_PREFIX) and name in VEHICLE_PARAMETERS:
            return
        if name in PARAMETER_NAMES and name != "coefficients":
            return
        known = sorted(n for n in VEHICLE_PARAMETERS.specs if n != "preset")
        raise _fail(key, f"{head}.{name} is not a vehicle parameter; known: {', '.join(known)}")
    if head in ("lambda_gain", "k_gain", "initial_offset"):
        if (rest == "" and head != "initial_offset") or rest in DOFS:
            return
        raise _fail(key, f"give {head}" + ("" if head == "initial_offset" else " or") + f" {head}.<{'|'.join(DOFS)}>")
    if head == "actuator" and rest in {f.name for f in dataclasses.fields(ActuatorDynamics)}:
        return
    if head in ("current", "current_sigma") and rest in ("x", "y", "z"):
        return
    if head == "sim" and rest in REALISM_KEYS:
        return
    if key in ("current_time_constant", "tow_force", "world.material", "world.tilt.x", "world.tilt.y"):
        return
    raise _fail(
        key,
        "unknown sweep parameter; give plant.<name>, controller.<name>, vehicle.<name>, "
        "lambda_gain[.dof], k_gain[.dof], initial_offset.<dof>, actuator.<name>, "
        "current[_sigma].<x|y|z>, current_time_constant, world.material, world.tilt.<x|y>, tow_force or sim.<"
        + "|".join(REALISM_KEYS)
        + ">",
    )


def read_spec(text: str, source: str = "<spec>") -> SweepSpec:
    """The spec of a YAML document; SweepSpecError naming the key of what is wrong."""
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise SweepSpecError(f"{source}: not valid YAML: {error}") from None
    if not isinstance(data, dict):
        raise SweepSpecError(f"{source}: expected a mapping")
    unknown = set(data) - TOP_KEYS
    if unknown:
        raise SweepSpecError(
            f"{source}: unknown key(s) {', '.join(sorted(unknown))}; known: {', '.join(sorted(TOP_KEYS))}"
        )
    scenario = _names("scenario", data.get("scenario", "sink-yaw-surge"))
    for name in scenario.values:
        try:
            found = get_scenario(str(name))
        except KeyError as error:
            raise _fail("scenario", str(error.args[0])) from None
        if found.inputs is not None or found.faults:
            raise _fail(
                "scenario",
                f"{name} is not a tracked scenario without faults (the batch has no faults or open-loop inputs)",
            )
    preset = _names("preset", data["preset"]) if "preset" in data else None
    if preset is not None and not set(preset.values) <= set(PRESETS):
        raise _fail(
            "preset", f"a preset is one of {', '.join(PRESETS)}, or {{choice: [...]}} of them, got {data['preset']!r}"
        )
    sampling = data.get("sampling", "random")
    if sampling not in ("random", "grid"):
        raise _fail("sampling", f"random or grid, got {sampling!r}")
    parameters = {}
    for key, raw in (data.get("parameters") or {}).items():
        _check_parameter(str(key))
        parameters[str(key)] = _distribution(f"parameters.{key}", raw)
        if sampling == "grid" and parameters[str(key)].kind != "grid":
            raise _fail(f"parameters.{key}", "a grid sweep takes only {grid: [...]} values")
    samples = data.get("samples", 100)
    if sampling == "random" and (not isinstance(samples, int) or samples < 1):
        raise _fail("samples", f"a positive integer, got {samples!r}")
    thresholds = {}
    for key, value in (data.get("thresholds") or {}).items():
        if key not in SCORES or not isinstance(value, int | float):
            raise _fail(f"thresholds.{key}", f"a score ({', '.join(SCORES[:5])}, ...) with a number")
        thresholds[str(key)] = float(value)
    chunk = data.get("chunk", 250)
    if not isinstance(chunk, int) or chunk < 1:
        raise _fail("chunk", f"a positive integer, got {chunk!r}")
    integrator_dt = data.get("integrator_dt", 0.005)
    if not isinstance(integrator_dt, int | float) or not integrator_dt > 0:
        raise _fail("integrator_dt", f"a positive number of seconds, got {integrator_dt!r}")
    seed = data.get("seed", 0)
    if not isinstance(seed, int):
        raise _fail("seed", f"an integer, got {seed!r}")
    return SweepSpec(
        str(data.get("name", Path(source).stem)),
        scenario,
        preset,
        sampling,
        int(samples),
        seed,
        parameters,
        thresholds,
        chunk,
        float(integrator_dt),
    )


def samples(spec: SweepSpec) -> list[dict[str, Any]]:
    """The runs: {"run": index, "scenario": name, <parameter>: value, ...}, seeded (the same spec
    gives the same rows)."""
    keys = list(spec.parameters)
    fixed = {"scenario": spec.scenario} | ({"preset": spec.preset} if spec.preset is not None else {})
    if spec.sampling == "grid":
        axes = [*(d.values for d in fixed.values()), *(spec.parameters[k].values for k in keys)]
        rows = [dict(zip([*fixed, *keys], combo, strict=True)) for combo in itertools.product(*axes)]
    else:
        rng = np.random.default_rng(spec.seed)
        columns = {name: d.sample(rng, spec.samples) for name, d in fixed.items()}
        columns |= {k: spec.parameters[k].sample(rng, spec.samples) for k in keys}
        rows = [{k: columns[k][i] for k in columns} for i in range(spec.samples)]
    return [{"run": i, **row} for i, row in enumerate(rows)]


def vehicle_config(row: Mapping[str, Any], integrator_dt: float | None = None) -> VehicleConfig:
    """The batch vehicle of one sample row, as a single run of its scenario and preset builds it
    (the scenario's initial state, environment and node parameters, then the row's values, then
    the spec's `integrator_dt` if given); SweepSpecError if its values are out of range."""
    scenario = get_scenario(str(row["scenario"]))
    sim: dict[str, Any] = {} if integrator_dt is None else {"integrator_dt": integrator_dt}
    ctrl: dict[str, Any] = {}
    base_sim, base_ctrl = SimConfig(), ControllerConfig()  # the per-DOF axes change these
    lam, k = list(base_ctrl.lambda_gain), list(base_ctrl.k_gain)
    offset = [0.0] * 6
    current: dict[str, list[float | None]] = {}  # the row's axes of the current's mean and sigma
    for key, value in row.items():
        head, _, rest = key.partition(".")
        if head in ("plant", "vehicle", "sim"):
            sim[rest] = value
        if head in ("controller", "vehicle"):
            ctrl[rest] = value
        if head in ("lambda_gain", "k_gain"):
            gains = lam if head == "lambda_gain" else k
            for i in range(6) if rest == "" else [DOFS.index(rest)]:
                gains[i] = float(value)
        elif head == "initial_offset":
            offset[DOFS.index(rest)] = float(value)
        elif head == "actuator":
            sim[rest] = float(value)
        elif head in ("current", "current_sigma"):
            current.setdefault(head, [None, None, None])["xyz".index(rest)] = float(value)
        elif head in ("current_time_constant", "tow_force"):
            sim[head] = float(value)
        elif key == "world.material":
            sim["world_material"] = str(value)
        elif key in ("world.tilt.x", "world.tilt.y"):
            tilt = sim.setdefault("world_tilt", list(scenario.sim_parameters().get("world_tilt", (0.0, 0.0))))
            tilt["xy".index(key[-1])] = float(value)
    for head, name in (("current", "current_mean"), ("current_sigma", "current_sigma")):
        if head in current:  # the row's axes replace the scenario's
            base = scenario.sim_parameters().get(name, getattr(base_sim, name))
            sim[name] = [b if v is None else v for b, v in zip(base, current[head], strict=True)]
    sim["current_seed"] = int(row.get("run", 0))  # each run's own fluctuation
    if min(lam) <= 0.0 or min(k) <= 0.0:
        raise SweepSpecError(f"run {row.get('run')}: the gains must be > 0, got lambda {lam}, k {k}")
    ctrl |= {"lambda_gain": lam, "k_gain": k}
    preset = row.get("preset") or None
    try:
        sim_config, controller_config = scenario_configs(scenario, preset, sim, ctrl)
        pose = [a + b for a, b in zip(sim_config.initial_pose, offset, strict=True)]
        config = VehicleConfig(dataclasses.replace(sim_config, initial_pose=tuple(pose)), controller_config)
        check_batchable(scenario, [config])
        config.realism  # noqa: B018 (its world: a material or tilt it cannot take fails here, naming the run)
    except (ParameterError, ValueError) as error:
        raise SweepSpecError(f"run {row.get('run')}: {error}") from None
    return config


def node_parameters(config: VehicleConfig) -> dict[str, Any]:
    """The params file document of one batch vehicle, for a run of it through the nodes: each node's
    preset and what its config changes of that preset's defaults."""
    document = {}
    for node, values, defaults in (
        ("sim_node", config.sim.values(), SimConfig.from_values({"preset": config.sim.preset}).values()),
        (
            "controller_node",
            config.controller.values(),
            ControllerConfig.from_values({"preset": config.controller.preset}).values(),
        ),
    ):
        changed = {key: value for key, value in values.items() if key == "preset" or defaults.get(key) != value}
        document[f"/**/{node}"] = {
            "ros__parameters": {k: list(v) if isinstance(v, tuple) else v for k, v in changed.items()}
        }
    return document


def typed(spec: SweepSpec, row: Mapping[str, Any]) -> dict[str, Any]:
    """A row read back from a CSV (strings) with its inputs as the spec made them."""
    out: dict[str, Any] = {"run": int(row["run"]), "scenario": str(row["scenario"])}
    if spec.preset is not None:
        out["preset"] = str(row["preset"])
    for key, distribution in spec.parameters.items():
        value = row[key]
        if distribution.kind in ("grid", "choice"):  # the listed value it was (a bool, an integer, a name)
            out[key] = next((v for v in distribution.values if str(v) == str(value)), value)
            continue
        out[key] = float(value)
    return out


def chunks(spec: SweepSpec, rows: Sequence[dict[str, Any]]) -> list[list[dict[str, Any]]]:
    """The rows in batches of at most spec.chunk, each of one scenario, in run order."""
    out: list[list[dict[str, Any]]] = []
    for name in dict.fromkeys(row["scenario"] for row in rows):
        same = [row for row in rows if row["scenario"] == name]
        out += [same[i : i + spec.chunk] for i in range(0, len(same), spec.chunk)]
    return out


def run_chunk(rows: Sequence[dict[str, Any]], integrator_dt: float, threads: int | None = None) -> list[dict[str, Any]]:
    """Run one chunk (one scenario) as a batch: each row with its scores added; on `threads` of
    Numba's threads if given (else as many as the process has)."""
    if threads is not None:
        numba.set_num_threads(max(1, min(threads, getattr(numba.config, "NUMBA_NUM_THREADS"))))  # noqa: B009
    scenario: Scenario = get_scenario(str(rows[0]["scenario"]))
    result = run_batch(scenario, [vehicle_config(row, integrator_dt) for row in rows])
    out = []
    for j, row in enumerate(rows):
        scores = {name: result.scores[name][j].item() for name in SCORES}
        for flag in ("flipped", "non_finite", "diverged"):
            scores[flag] = int(scores[flag])  # 0 or 1 in a CSV
        out.append({**row, **scores})
    return out


def summary(spec: SweepSpec, rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Aggregates of each score (mean, median, 95th percentile, max) and the pass rates."""
    aggregates = {}
    for name in SCORES:
        values = np.array([float(row[name]) for row in rows])
        aggregates[name] = {
            "mean": float(values.mean()),
            "median": float(np.median(values)),
            "p95": float(np.percentile(values, 95)),
            "max": float(values.max()),
        }
    passes = {
        name: float(np.mean([float(row[name]) <= limit for row in rows])) for name, limit in spec.thresholds.items()
    }
    every = float(np.mean([all(float(row[n]) <= lim for n, lim in spec.thresholds.items()) for row in rows]))
    return {
        "name": spec.name,
        "runs": len(rows),
        "scores": aggregates,
        "thresholds": spec.thresholds,
        "pass_rate": passes,
        "pass_rate_all": every if spec.thresholds else None,
        "diverged": int(sum(float(row["diverged"]) for row in rows)),
        "flipped": int(sum(float(row["flipped"]) for row in rows)),
        "non_finite": int(sum(float(row["non_finite"]) for row in rows)),
    }
