"""A sweep's spec: seeded sampling, the rows as vehicle configurations, and bad specs named (no
runs; test/system/test_sweep.py runs sweeps)."""

import pytest
from support import SWEEP_SPEC as SPEC

from maarco_twin.sweep import SweepSpecError, read_spec, samples, vehicle_config


def test_seeded_sampling_is_reproducible_and_the_seed_changes_it() -> None:
    spec = read_spec(SPEC)
    assert samples(spec) == samples(read_spec(SPEC))
    assert samples(spec) != samples(read_spec(SPEC.replace("seed: 4", "seed: 5")))
    grid = read_spec("scenario: {grid: [surge, heave]}\nsampling: grid\nparameters:\n  k_gain: {grid: [5, 10, 20]}\n")
    assert len(samples(grid)) == 6 and {r["scenario"] for r in samples(grid)} == {"surge", "heave"}


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("parameters:\n  plant.nonsense: {uniform: [0, 1]}\n", "plant.nonsense is not a vehicle parameter"),
        ("parameters:\n  gains: {uniform: [0, 1]}\n", "gains: unknown sweep parameter"),
        ("parameters:\n  plant.c_dn: {uniform: [2, 1]}\n", "uniform needs low < high, got [2, 1]"),
        ("parameters:\n  plant.c_dn: {normal: [1, 0]}\n", "normal needs a standard deviation > 0"),
        ("parameters:\n  plant.z_b: {loguniform: [0, 0.02]}\n", "loguniform needs 0 < low < high"),
        ("parameters:\n  plant.c_dn: {beta: [1, 2]}\n", "expected one of {uniform, normal"),
        ("scenario: nowhere\n", "unknown scenario 'nowhere'"),
        ("scenario: drive-fault\n", "drive-fault is not a tracked scenario without faults"),
        ("preset: sunny\n", "preset: a preset is one of default, paper, realistic"),
        ("parameters:\n  sim.sea_floor_depth: {uniform: [1, 2]}\n", "sim.sea_floor_depth: unknown sweep parameter"),
        ("sampling: grid\nparameters:\n  plant.c_dn: {uniform: [1, 2]}\n", "a grid sweep takes only {grid"),
        ("samples: 0\n", "samples: a positive integer"),
        ("colour: red\n", "unknown key(s) colour"),
    ],
)
def test_a_bad_spec_names_what_is_wrong(text: str, message: str) -> None:
    with pytest.raises(
        SweepSpecError,
        match=message.replace("(", r"\(")
        .replace(")", r"\)")
        .replace("[", r"\[")
        .replace("]", r"\]")
        .replace("{", r"\{"),
    ):
        read_spec(text)


def test_a_current_axis_out_of_range_fails_its_run_by_sim_nodes_own_check() -> None:
    """A row's current axis goes through sim_node's table like any parameter: a negative sigma is
    refused with the run named, the scenario's other axes kept."""
    with pytest.raises(SweepSpecError, match=r"run 7: current_sigma: -0\.1 is invalid; it must be each >= 0"):
        vehicle_config({"run": 7, "scenario": "current-hold", "current_sigma.y": -0.1})
    kept = vehicle_config({"run": 7, "scenario": "current-hold", "current.x": 0.2}).realism.current
    assert kept.mean == (0.2, 0.1, 0.0) and kept.sigma == (0.02, 0.02, 0.0) and kept.seed == 7


def test_a_worlds_material_and_tilt_are_sweep_keys_of_sim_nodes_world_material_and_world_tilt() -> None:
    spec = read_spec(
        "scenario: snow-traverse\nsampling: grid\nparameters:\n"
        "  world.material: {grid: [snow, clay]}\n  world.tilt.x: {grid: [0.0, 0.1]}\n"
    )
    rows = samples(spec)
    assert [(r["world.material"], r["world.tilt.x"]) for r in rows] == [
        ("snow", 0.0),
        ("snow", 0.1),
        ("clay", 0.0),
        ("clay", 0.1),
    ]
    ground = vehicle_config(rows[3]).realism.ground
    assert ground is not None and ground.material.name == "clay" and ground.plane.slope == (0.1, 0.0)
    with pytest.raises(SweepSpecError, match="run 0: world_material: 'slush' is not a material of"):
        vehicle_config({"run": 0, "scenario": "snow-traverse", "world.material": "slush"})
    with pytest.raises(SweepSpecError, match=r"run 0: world_tilt: .* is not a plane"):
        vehicle_config({"run": 0, "scenario": "under-ice", "world.tilt.y": 0.1})
    with pytest.raises(SweepSpecError, match="run 0: world_material, world_tilt and tow_force are a world's"):
        vehicle_config({"run": 0, "scenario": "surge", "world.material": "snow"})
