"""`maarco sweep SPEC.yaml --out DIR`: a sweep's chunks (maarco_twin.sweep) on local worker
processes or a Dask distributed cluster, written as they finish, then merged into results.csv,
summary.json and figures; `--bags K` re-runs the K worst headless as ordinary bags.

DIR/chunks/chunk-NNNNN.csv holds each finished chunk, written whole (a temporary file renamed), so
a sweep that is stopped keeps what it finished and a rerun with the same spec does only the rest.
A worker that dies loses only its chunk, which is run again (up to RETRIES times).
"""

from __future__ import annotations

import concurrent.futures
import csv
import dataclasses
import json
import multiprocessing
import os
import signal
import sys
import time
from collections.abc import Callable, Generator, Sequence
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any, cast

import numpy as np

from maarco_bringup_scripts.orchestrator import TwinConfig
from maarco_ros.parameter_table import dump_params_file
from maarco_ros.signals import die_with_parent
from maarco_sim.model.params import Preset
from maarco_twin.batch import compile_kernels
from maarco_twin.scenarios import get_scenario
from maarco_twin.sweep import SweepSpec, chunks, node_parameters, run_chunk, samples, summary, typed, vehicle_config

RETRIES = 2  # a chunk whose worker died is run again this many times
CONNECT_TIMEOUT = 10.0  # [s] to reach a Dask scheduler (--connect-timeout)


class SweepError(RuntimeError):
    """The sweep cannot go on (the message says why)."""


@dataclasses.dataclass(frozen=True)
class SweepResult:
    """What `run_sweep` did: every row of the sweep (those read back from DIR included), the rows
    this call computed, and in how many wall seconds."""

    rows: list[dict[str, Any]]
    computed: list[dict[str, Any]]
    compute_s: float


def _chunk_path(out: Path, index: int) -> Path:
    return out / "chunks" / f"chunk-{index:05d}.csv"


def _write_rows(path: Path, rows: Sequence[dict[str, Any]]) -> None:
    """Write the rows as CSV at once: to a temporary file, then renamed (a chunk is whole or absent)."""
    temporary = path.with_suffix(".tmp")
    with temporary.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    os.replace(temporary, path)


def _read_rows(path: Path) -> list[dict[str, Any]]:
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def prepare(spec: SweepSpec, out: Path) -> list[list[dict[str, Any]]]:
    """The chunks of the spec; DIR made, or checked to hold this same sweep (SweepError if another)."""
    (out / "chunks").mkdir(parents=True, exist_ok=True)
    stamp = out / "sweep.json"
    fingerprint = spec.fingerprint()
    if stamp.exists():
        previous = json.loads(stamp.read_text()).get("fingerprint")
        if previous != fingerprint:
            raise SweepError(
                f"{out} holds another sweep (spec fingerprint {previous}, this one {fingerprint}); choose another --out"
            )
    else:
        stamp.write_text(json.dumps({"name": spec.name, "fingerprint": fingerprint}, indent=2) + "\n")
    return chunks(spec, samples(spec))


def _progress(done: int, total: int, runs: int, started: float) -> None:
    width = 30
    filled = round(width * done / max(total, 1))
    elapsed = time.monotonic() - started
    eta = f", {elapsed / done * (total - done):.0f} s left" if done else ""
    print(f"\r  [{'=' * filled}{' ' * (width - filled)}] {done}/{total} chunks, {runs} runs{eta}   ", end="",
          file=sys.stderr, flush=True)  # fmt: skip


Rows = list[dict[str, Any]]
SPAWN = multiprocessing.get_context("spawn")


def _start_worker() -> None:
    """A worker's initializer: Ctrl-C is the parent's to handle (it stops the workers at once), and
    a parent that is killed takes its workers with it (SIGTERM on its death: a killed sweep left
    them running, idle, for good)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    die_with_parent()


def _local(todo: dict[int, Rows], workers: int, threads: int, dt: float) -> Generator[tuple[int, Rows], None, None]:
    """Each chunk's rows as a local process (of `threads` threads) finishes it; a dead worker's
    chunks are run again. On Ctrl-C the workers are stopped at once (their chunks unfinished) and
    KeyboardInterrupt goes on up."""
    attempts = dict.fromkeys(todo, 0)
    pending = dict(todo)
    while pending:
        # spawned, not forked: a fork of a process whose Numba threads run (OpenMP) is not safe
        with concurrent.futures.ProcessPoolExecutor(
            max_workers=workers, mp_context=SPAWN, initializer=_start_worker
        ) as pool:
            futures = {pool.submit(run_chunk, rows, dt, threads): index for index, rows in pending.items()}
            try:
                for future in concurrent.futures.as_completed(futures):
                    index = futures[future]
                    rows = future.result()
                    del pending[index]
                    yield index, rows
            except BrokenProcessPool:
                for index in pending:
                    attempts[index] += 1
                    if attempts[index] > RETRIES:
                        raise SweepError(f"chunk {index} lost its worker {RETRIES + 1} times") from None
                print(
                    f"\nmaarco sweep: a worker died; running its {len(pending)} unfinished chunks again",
                    file=sys.stderr,
                )
            except BaseException:  # Ctrl-C, or the consumer stopped (GeneratorExit): no waiting for chunks
                pool.shutdown(wait=False, cancel_futures=True)
                for worker in multiprocessing.active_children():
                    worker.terminate()
                raise


def _dask(todo: dict[int, Rows], address: str, dt: float, timeout: float) -> Generator[tuple[int, Rows], None, None]:
    """Each chunk's rows as the cluster finishes it (Dask retries a chunk whose worker died)."""
    from distributed import Client, as_completed

    try:
        client = Client(address, timeout=timeout)  # type: ignore[no-untyped-call]
    except (OSError, TimeoutError) as error:
        raise SweepError(f"cannot reach the Dask scheduler at {address}: {error}") from None
    try:
        futures = {
            client.submit(run_chunk, rows, dt, 1, key=f"maarco-chunk-{index}", retries=RETRIES, pure=False): index
            for index, rows in todo.items()
        }  # (a chunk per worker thread: one thread each)
        for future in as_completed(futures):  # type: ignore[no-untyped-call]
            yield futures[future], future.result()
    finally:
        client.close()  # type: ignore[no-untyped-call]


def run_sweep(
    spec: SweepSpec,
    out: Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
    threads: int | None = None,
    connect_timeout: float = CONNECT_TIMEOUT,
) -> SweepResult:
    """Run what DIR does not hold yet, merge, write results.csv and summary.json. Local workers
    default to one per core, each of `threads` threads (default: the cores shared out); a Dask
    `scheduler` must answer within `connect_timeout` [s]."""
    all_chunks = prepare(spec, out)
    compile_kernels()  # once here, so that the workers load them from the cache
    todo = {i: rows for i, rows in enumerate(all_chunks) if not _chunk_path(out, i).exists()}
    started = time.monotonic()
    done = len(all_chunks) - len(todo)
    runs = sum(len(rows) for i, rows in enumerate(all_chunks) if i not in todo)
    computed: list[dict[str, Any]] = []
    source: Callable[[], Generator[tuple[int, list[dict[str, Any]]], None, None]]
    if scheduler is not None:
        source = lambda: _dask(todo, scheduler, spec.integrator_dt, connect_timeout)  # noqa: E731
    else:
        processes = workers or os.cpu_count() or 1
        share = threads or max(1, (os.cpu_count() or 1) // processes)
        source = lambda: _local(todo, processes, share, spec.integrator_dt)  # noqa: E731
    if progress:
        _progress(done, len(all_chunks), runs, started)
    finished = source() if todo else iter(())
    try:
        for index, rows in finished:
            _write_rows(_chunk_path(out, index), rows)
            computed += rows
            done, runs = done + 1, runs + len(rows)
            if progress:
                _progress(done, len(all_chunks), runs, started)
    finally:
        if isinstance(finished, Generator):
            finished.close()  # on Ctrl-C: its workers stopped now, not when it is collected
    if progress:
        print(file=sys.stderr)
    compute_s = time.monotonic() - started
    merged = sorted(
        (row for i in range(len(all_chunks)) for row in _read_rows(_chunk_path(out, i))),
        key=lambda row: int(row["run"]),
    )
    _write_rows(out / "results.csv", merged)
    (out / "summary.json").write_text(json.dumps(summary(spec, merged), indent=2) + "\n")
    return SweepResult(merged, computed, compute_s)


def figures(spec: SweepSpec, rows: Sequence[dict[str, Any]], out: Path) -> list[Path]:
    """distributions.png (the error scores' histograms) and inputs.png (pos_max_m against each swept input)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    shown = ("pos_max_m", "pos_rms_m", "heading_max_rad", "pitch_max_rad")
    fig, axes = plt.subplots(2, 2, figsize=(10, 7))
    for axis, name in zip(axes.flat, shown, strict=True):
        values = [float(row[name]) for row in rows]
        axis.hist(values, bins=min(50, max(5, len(values) // 10)), color="C0")
        if name in spec.thresholds:
            axis.axvline(spec.thresholds[name], color="C3", ls="--", label=f"threshold {spec.thresholds[name]:g}")
            axis.legend()
        axis.set_xlabel(name)
        axis.set_ylabel("runs")
        axis.grid(True, alpha=0.3)
    fig.suptitle(f"sweep {spec.name}: {len(rows)} runs")
    fig.tight_layout()
    paths.append(out / "distributions.png")
    fig.savefig(paths[-1], dpi=100)
    plt.close(fig)
    inputs = list(spec.parameters)
    if inputs:
        columns = min(3, len(inputs))
        rows_n = -(-len(inputs) // columns)
        fig, axes = plt.subplots(rows_n, columns, figsize=(4 * columns, 3.3 * rows_n), squeeze=False)
        for axis, key in zip(axes.flat, inputs, strict=False):
            errors = [float(r["pos_max_m"]) for r in rows]
            if _numeric(rows, key):
                axis.scatter([float(r[key]) for r in rows], errors, s=6, alpha=0.6)
            else:  # names (a material, a preset): a column of runs per name, spread a little
                names = sorted({str(r[key]) for r in rows})
                spread = np.random.default_rng(0).uniform(-0.15, 0.15, len(rows))
                where = [names.index(str(r[key])) + spread[i] for i, r in enumerate(rows)]
                axis.scatter(where, errors, s=6, alpha=0.6)
                axis.set_xticks(range(len(names)), names)
            axis.set_xlabel(key)
            axis.set_ylabel("pos_max_m [m]")
            axis.grid(True, alpha=0.3)
        for axis in list(axes.flat)[len(inputs) :]:
            axis.set_visible(False)
        fig.suptitle(f"sweep {spec.name}: the largest position error against each swept input")
        fig.tight_layout()
        paths.append(out / "inputs.png")
        fig.savefig(paths[-1], dpi=100)
        plt.close(fig)
    return paths


def _numeric(rows: Sequence[dict[str, Any]], key: str) -> bool:
    try:
        [float(row[key]) for row in rows]
    except (TypeError, ValueError):
        return False
    return True


def worst_bags(spec: SweepSpec, rows: Sequence[dict[str, Any]], out: Path, count: int) -> list[Path]:
    """Re-run the `count` runs of the largest position error headless, as ordinary bags."""
    from maarco_bringup_scripts.headless import run_headless

    worst = [typed(spec, row) for row in sorted(rows, key=lambda row: float(row["pos_max_m"]), reverse=True)[:count]]
    bags = []
    (out / "worst").mkdir(exist_ok=True)
    for row in worst:
        params = out / "worst" / f"run-{int(row['run']):05d}.yaml"
        params.write_text(dump_params_file(node_parameters(vehicle_config(row, spec.integrator_dt))))
        bag = out / "worst" / f"run-{int(row['run']):05d}"
        if not bag.exists():
            scenario = get_scenario(str(row["scenario"]))
            preset = cast(Preset, row.get("preset") or scenario.preset or "default")
            run_headless(TwinConfig(bag, scenario, params_file=params, preset=preset))
        bags.append(bag)
    return bags
