"""The bag writer of a headless run, in a process of its own: the simulator's outputs (sensor
readings, markers, TF, diagnostics), their serialization and the bag's writes take as long as the
physics and the control law together, so on a second core they leave the loop to those.

Each control step the loop sends a `StepFrame`: the simulator's snapshot (Simulator.snapshot), the
sensors' samples it noted, and the controller's messages, serialized. The writer restores a
replica of the simulator from each snapshot and writes what sim_node would publish of it
(maarco_sim.outputs), then the controller's messages: the same bag, message for message, as when
the loop wrote it itself (test_simulator_snapshot.py, test_headless.py).

The writer is forked (it inherits the compiled kernels and the imports) and ignores Ctrl-C: the
loop ends it with `finish()`, and if the loop's process dies, the end of its pipe closes the bag
with what it has. Frames go in batches of BATCH_STEPS (a pipe message costs more than a frame).
With one CPU, or in a sweep's worker, the same frames are written in the loop's own process.
"""

from __future__ import annotations

import multiprocessing
import signal
import traceback
from multiprocessing.connection import Connection
from multiprocessing.process import BaseProcess
from pathlib import Path
from typing import NamedTuple

from maarco_bringup_scripts.bag_reader import RunCollector
from maarco_bringup_scripts.bag_writer import BagWriter
from maarco_bringup_scripts.orchestrator import LATCHED_TOPICS, RECORDED_TOPICS
from maarco_bringup_scripts.processes import RunError
from maarco_ros.names import absolute
from maarco_sim.outputs import SimulatorOutputs
from maarco_sim.sensors import SensorSample
from maarco_sim.sim_config import SimConfig
from maarco_sim.simulator import Simulator, SimulatorSnapshot
from maarco_twin.scoring import RunSeries

BATCH_STEPS = 25  # control steps a pipe message carries (0.5 s of sim time at 50 Hz)
_FINISH, _END = "finish", "end"  # what the loop sends after its frames: answer with the series, or not
Message = tuple[str, int, bytes]  # absolute topic, stamp [ns], serialized message


class StepFrame(NamedTuple):
    """One control step for the writer: what the simulator reports, then the controller's messages."""

    snapshot: SimulatorSnapshot | None  # None: only `messages` (the reference, before the first step)
    samples: list[SensorSample]  # the sensors' samples noted in the step that led here
    wall_now: float  # the loop's time.monotonic() [s], for the simulator's real-time factor
    messages: list[Message]


class _Recorded:
    """The bag being written, and the serialized messages the summary needs kept beside it: the
    run's series are decoded from them at the end (`series`), so that the bag is not read back."""

    def __init__(self, writer: BagWriter) -> None:
        self.writer = writer
        self.collector = RunCollector()
        self.kept: list[tuple[str, str, bytes]] = []  # (topic, type, message) in the order written

    def write(self, topic: str, timestamp_ns: int, data: bytes) -> None:
        self.writer.write(topic, timestamp_ns, data)
        msgtype = RECORDED_TOPICS.get(topic)
        if msgtype is not None and self.collector.wants(topic, msgtype):
            self.kept.append((topic, msgtype, data))

    def series(self, source: Path) -> RunSeries:
        for topic, msgtype, data in self.kept:
            self.collector.add(topic, msgtype, data)
        return self.collector.series(dict(self.writer.counts), source)


class _FrameWriter:
    """A new bag and a replica of the simulator: writes each frame as sim_node and controller_node
    would have published it."""

    def __init__(self, sim_config: SimConfig, bag: Path, storage: str) -> None:
        self.sim_config, self.bag = sim_config, bag
        self.writer = BagWriter(bag, storage)
        try:
            self.recorded = _Recorded(self.writer)
            for topic, msgtype in RECORDED_TOPICS.items():
                self.writer.add_topic(topic, msgtype, topic in LATCHED_TOPICS)
            self.replica = Simulator.from_config(sim_config)
        except BaseException:
            self.writer.close()
            raise
        self.outputs: SimulatorOutputs | None = None

    def write(self, frame: StepFrame) -> None:
        recorded = self.recorded
        if frame.snapshot is not None:
            self.replica.restore(frame.snapshot)
            if self.outputs is None:  # before the first step: the static messages
                self.outputs = SimulatorOutputs(self.replica, self.sim_config, "headless", frame.wall_now)
                for topic, stamp_ns, data in self.outputs.static():
                    recorded.write(absolute(topic), stamp_ns, data)
            else:  # as sim_node counts: after each step it advanced
                self.outputs.stepped()
            for topic, stamp_ns, data in self.outputs.step(frame.wall_now, False, frame.samples):
                recorded.write(absolute(topic), stamp_ns, data)
        for topic, stamp_ns, data in frame.messages:
            recorded.write(topic, stamp_ns, data)
        self.writer.flush_if_due()  # as the recorder does: a killed run keeps all but the last second

    def series(self) -> RunSeries:
        return self.recorded.series(self.bag)

    def close(self) -> None:
        self.writer.close()


class HeadlessWriter:
    """The loop's side: takes the frames, and `finish()` gives the run's series once the last is
    written. With `process` the bag is written by a forked process (started here); without, in
    this one (one CPU, or where the caller's own processes fill the others)."""

    def __init__(self, sim_config: SimConfig, bag: Path, storage: str, process: bool) -> None:
        self._local: _FrameWriter | None = None
        self._process: BaseProcess | None = None
        self._batch: list[StepFrame] = []
        self._finished = False
        self._interrupted = False
        if not process:
            self._local = _FrameWriter(sim_config, bag, storage)
            return
        context = multiprocessing.get_context("fork")
        self._conn, child_end = context.Pipe()
        self._process = context.Process(
            target=_serve, args=(child_end, self._conn, sim_config, bag, storage), name="maarco-bag-writer"
        )
        self._process.start()
        child_end.close()

    def ready(self) -> None:
        """Wait until the writer has opened the bag (its error, e.g. an existing bag, raised here)."""
        if self._local is None:
            self._answer("ready")

    def send(self, frame: StepFrame) -> None:
        if self._local is not None:
            self._local.write(frame)
            return
        self._batch.append(frame)
        if len(self._batch) >= BATCH_STEPS:
            self._flush_batch()

    def finish(self) -> RunSeries:
        """Wait for every frame to be written: the run's series (the bag is closed by `close`)."""
        if self._local is not None:
            self._finished = True
            return self._local.series()
        self._flush_batch()
        self._conn.send(_FINISH)
        self._finished = True  # the writer answers, then ends by itself
        series = self._answer("written")
        assert isinstance(series, RunSeries)
        return series

    def close(self) -> None:
        """End the writer (after finish, or on an error or Ctrl-C in the loop: the bag keeps what it
        was sent) and wait for it to close the bag."""
        if self._local is not None:
            self._local.close()
            return
        assert self._process is not None
        if not self._finished and not self._interrupted:  # (an interrupted send left half a message)
            try:
                self._flush_batch()
                self._conn.send(_END)
            except (BrokenPipeError, OSError):  # the writer has gone: its error was or will be raised
                pass
        self._conn.close()  # the writer ends at this end of file, whatever it was doing
        self._process.join()

    def _flush_batch(self) -> None:
        if self._batch:
            batch, self._batch = self._batch, []
            self._interrupted = True  # until the whole batch is in the pipe
            try:
                self._conn.send(batch)
            except (BrokenPipeError, OSError):
                self._interrupted = False
                self._answer("written")  # the writer failed: raises its error
            self._interrupted = False

    def _answer(self, expected: str) -> object:
        assert self._process is not None
        try:
            kind, value = self._conn.recv()
        except EOFError:
            raise RunError(f"the bag writer ended unexpectedly (exit code {self._process.exitcode})") from None
        if kind == "failed":  # raised here as the loop's own process would have (e.g. BagExistsError)
            error, trace = value
            error.add_note(f"in the bag writer process:\n{trace}")
            raise error
        assert kind == expected, (kind, expected)
        return value


def _serve(conn: Connection, loop_end: Connection, sim_config: SimConfig, bag: Path, storage: str) -> None:
    """The writer process: the frames until the loop's _FINISH or _END (or its end of the pipe closing)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the group: the loop ends this one
    loop_end.close()  # the loop's end: its closing must reach here as an end of file
    frames: _FrameWriter | None = None
    try:
        frames = _FrameWriter(sim_config, bag, storage)
        conn.send(("ready", None))
        while True:
            try:
                batch = conn.recv()
            except EOFError:  # the loop's process is gone: keep what was written
                return
            if batch == _FINISH:
                conn.send(("written", frames.series()))
                return
            if batch == _END:
                return
            for frame in batch:
                frames.write(frame)
    except BaseException as error:  # reported to the loop, whatever it was
        trace = traceback.format_exc()
        try:
            conn.send(("failed", (error, trace)))
        except (BrokenPipeError, OSError):  # the loop is gone
            pass
        except Exception:  # an error that does not pickle: its words
            conn.send(("failed", (RunError(f"the bag writer failed: {error!r}"), trace)))
    finally:
        if frames is not None:
            frames.close()
        conn.close()
