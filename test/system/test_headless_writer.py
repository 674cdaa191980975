"""Headless runs write their bag from a second process (maarco_bringup_scripts.headless_writer):
the same bag as written in the loop's own process, the writer's errors raised in the loop, and a
loop that dies leaves a finished bag (test_cli_signals.py kills one)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from maarco_bringup_scripts.bag_reader import open_bag
from maarco_bringup_scripts.bag_writer import BagExistsError
from maarco_bringup_scripts.headless import run_headless
from maarco_bringup_scripts.headless_writer import HeadlessWriter, StepFrame
from maarco_bringup_scripts.orchestrator import TwinConfig
from maarco_sim.sim_config import SimConfig
from maarco_twin.scenarios import get_scenario

Recorded = list[tuple[str, int, bytes]]


def _messages(bag: Path) -> Recorded:
    reader = open_bag(bag)
    try:
        return [(connection.topic, stamp, bytes(data)) for connection, stamp, data in reader.messages()]
    finally:
        reader.close()


@pytest.mark.parametrize(("scenario", "preset"), [("drive-fault", "default"), ("ice-roll", "realistic")])
def test_the_writer_process_writes_the_bag_of_the_loops_own_process(scenario: str, preset: str, tmp_path: Path) -> None:
    """Faults, the paper's model and its IMU; the real vehicle on the ground, its rate commands."""
    recorded, series = {}, {}
    for process in (True, False):
        bag = tmp_path / f"process-{process}"
        timing = run_headless(TwinConfig(bag, get_scenario(scenario), preset=preset), writer_process=process)
        assert timing.series is not None
        recorded[process], series[process] = _messages(bag), timing.series
    # /diagnostics carry the wall clock (step rate, real-time factor); the reference's Path and its
    # marker are serialized by rclpy, whose alignment padding is not zeroed
    wall_or_padded = {"/diagnostics", "/maarco/reference", "/maarco/reference_marker"}
    for process in (True, False):
        assert len(recorded[process]) > 10_000
    assert [m for m in recorded[True] if m[0] not in wall_or_padded] == [
        m for m in recorded[False] if m[0] not in wall_or_padded
    ]
    assert [m[:2] for m in recorded[True]] == [m[:2] for m in recorded[False]]  # every message, in order
    assert np.array_equal(series[True].eta, series[False].eta) and series[True].counts == series[False].counts


def test_an_existing_bag_is_refused_as_in_the_loops_process(tmp_path: Path) -> None:
    bag = tmp_path / "bag"
    bag.mkdir()
    with pytest.raises(BagExistsError, match="exists already"):
        run_headless(TwinConfig(bag, get_scenario("surge")), writer_process=True)
    assert list(bag.iterdir()) == []


def test_an_error_in_the_writer_is_raised_in_the_loop_and_the_bag_keeps_what_it_was_sent(tmp_path: Path) -> None:
    bag = tmp_path / "bag"
    writer = HeadlessWriter(SimConfig(), bag, "mcap", process=True)
    try:
        writer.ready()
        writer.send(StepFrame(None, [], 0.0, [("/maarco/reference", 1_000_000_000, b"\x00\x01\x00\x00")]))
        writer.send(StepFrame(None, [], 0.0, [("/not/recorded", 1_000_000_000, b"")]))
        with pytest.raises(KeyError, match="/not/recorded") as raised:
            writer.finish()
        assert "in the bag writer process" in "".join(raised.value.__notes__)
    finally:
        writer.close()
    assert _messages(bag) == [("/maarco/reference", 1_000_000_000, b"\x00\x01\x00\x00")]
