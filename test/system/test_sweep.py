"""`maarco sweep` run: local processes against a real Dask LocalCluster, resuming a killed or
interrupted sweep, runs that fail. The spec and its sampling are test/unit/test_sweep_spec.py's; the
runs themselves are the batch's (test_batch_loop.py)."""

import csv
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from support import SWEEP_SPEC as SPEC

from maarco_bringup_scripts.sweep import SweepError, run_sweep
from maarco_twin.sweep import SweepSpecError, read_spec


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def test_a_value_out_of_range_fails_its_run_with_the_run_named(tmp_path: Path) -> None:
    spec = read_spec("scenario: surge\nsamples: 2\nchunk: 2\nparameters:\n  plant.c_dn: {normal: [-5, 0.1]}\n")
    with pytest.raises(SweepSpecError, match=r"run 0: c_dn: -\d\.\d+ is invalid; it must be >= 0"):
        run_sweep(spec, tmp_path / "out", workers=1, progress=False)


def test_local_processes_and_a_dask_local_cluster_give_the_same_results(tmp_path: Path) -> None:
    from distributed import LocalCluster

    spec = read_spec(SPEC)
    local = run_sweep(spec, tmp_path / "local", workers=2, progress=False).rows
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        dask = run_sweep(spec, tmp_path / "dask", scheduler=cluster.scheduler_address, progress=False).rows
    assert (tmp_path / "local" / "results.csv").read_bytes() == (tmp_path / "dask" / "results.csv").read_bytes()
    assert len(local) == len(dask) == 8
    assert (tmp_path / "local" / "summary.json").read_text() == (tmp_path / "dask" / "summary.json").read_text()


def test_an_unreachable_scheduler_is_a_clear_error(tmp_path: Path) -> None:
    with pytest.raises(SweepError, match=r"cannot reach the Dask scheduler at tcp://127\.0\.0\.1:9"):
        run_sweep(read_spec(SPEC), tmp_path / "out", scheduler="tcp://127.0.0.1:9", progress=False, connect_timeout=1.0)


def test_a_directory_of_another_sweep_is_refused(tmp_path: Path) -> None:
    run_sweep(read_spec(SPEC.replace("samples: 8", "samples: 2")), tmp_path / "out", workers=1, progress=False)
    with pytest.raises(SweepError, match="holds another sweep"):
        run_sweep(read_spec(SPEC), tmp_path / "out", workers=1, progress=False)


def _sweep_command(tmp_path: Path, chunk: int, workers: int) -> tuple[Path, Path, list[str]]:
    """(the spec file, the output folder, the `maarco sweep` command) of SPEC in chunks of `chunk`."""
    spec_file = tmp_path / "spec.yaml"
    spec_file.write_text(SPEC.replace("chunk: 4", f"chunk: {chunk}"))
    out = tmp_path / "out"
    command = [
        sys.executable,
        "-m",
        "maarco_bringup_scripts.cli",
        "sweep",
        str(spec_file),
        "--out",
        str(out),
        "--workers",
        str(workers),
        "--no-plots",
    ]
    return spec_file, out, command


def _wait_for_a_chunk(out: Path, timeout: float = 120.0) -> None:
    """Until the sweep into `out` has written its first chunk file."""
    deadline = time.monotonic() + timeout
    while not list((out / "chunks").glob("chunk-*.csv")) and time.monotonic() < deadline:
        time.sleep(0.05)


def test_a_killed_sweep_resumes_without_losing_or_duplicating_a_row(tmp_path: Path) -> None:
    """A killed sweep leaves its chunks and no process behind; run again, it computes the rest."""
    import psutil

    spec_file, out, command = _sweep_command(tmp_path, chunk=2, workers=1)
    first = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _wait_for_a_chunk(out)
    children = psutil.Process(first.pid).children(recursive=True)
    first.kill()
    first.wait()
    _, alive = psutil.wait_procs(children, timeout=30)
    assert not alive, [child.cmdline() for child in alive]
    kept = sorted(p.name for p in (out / "chunks").glob("chunk-*.csv"))
    assert 1 <= len(kept) < 4 and not (out / "results.csv").exists()
    assert subprocess.run(command, check=False, capture_output=True, timeout=300).returncode == 0
    rows = _rows(out / "results.csv")
    assert [int(r["run"]) for r in rows] == list(range(8))
    fresh = run_sweep(read_spec(spec_file.read_text()), tmp_path / "fresh", workers=1, progress=False).rows
    assert (out / "results.csv").read_bytes() == (tmp_path / "fresh" / "results.csv").read_bytes()
    assert len(fresh) == 8


def test_ctrl_c_stops_a_sweep_at_once_with_one_line_and_the_rerun_says_what_it_read_back(tmp_path: Path) -> None:
    """Ctrl-C reaches the whole process group, as in a terminal: the workers ignore it, the parent
    stops them and says how to resume; no traceback."""
    _, out, command = _sweep_command(tmp_path, chunk=1, workers=2)
    sweep = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    _wait_for_a_chunk(out)
    os.killpg(sweep.pid, signal.SIGINT)
    stopped = time.monotonic()
    _, stderr = sweep.communicate(timeout=60)
    assert time.monotonic() - stopped < 3.0, stderr
    assert sweep.returncode == 2 and "Traceback" not in stderr, stderr
    assert "interrupted (Ctrl-C)" in stderr and "run the same command again to resume" in stderr
    kept = len(list((out / "chunks").glob("chunk-*.csv")))
    again = subprocess.run(command, check=False, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr
    assert f"{8 - kept} computed in" in again.stdout and f"{kept} read back from {out}" in again.stdout
    assert "  pass pos_max_m        " in again.stdout  # names and rates apart


def test_a_worker_that_dies_loses_only_its_chunk_which_runs_again(tmp_path: Path) -> None:
    import psutil

    _, out, command = _sweep_command(tmp_path, chunk=1, workers=2)
    sweep = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _wait_for_a_chunk(out)
    workers = psutil.Process(sweep.pid).children()
    assert workers, "no worker processes"
    workers[-1].kill()
    _, stderr = sweep.communicate(timeout=300)
    assert sweep.returncode == 0, stderr
    assert "a worker died; running its" in stderr
    assert [int(r["run"]) for r in _rows(out / "results.csv")] == list(range(8))


def test_a_realistic_sweep_and_its_worst_run_as_a_bag_score_alike(tmp_path: Path) -> None:
    """The realistic preset with its pumps and screws swept (a bool among them, read back from the
    CSV on resume), and the worst run re-run headless through the bag pipeline: same error."""
    from maarco_bringup_scripts.bag_reader import read_run
    from maarco_bringup_scripts.orchestrator import START_TIME
    from maarco_bringup_scripts.sweep import worst_bags
    from maarco_twin.scenarios import get_scenario
    from maarco_twin.scoring import score

    spec = read_spec("scenario: heave\npreset: realistic\nsamples: 3\nchunk: 3\nseed: 2\nparameters:\n"
                     "  sim.pump_flow_max: {uniform: [0.00002, 0.0001]}\n  sim.screw_drives: {choice: [true, false]}\n"
                     "  plant.c_dn: {uniform: [0.8, 1.6]}\n")  # fmt: skip
    rows = run_sweep(spec, tmp_path / "out", workers=1, progress=False).rows
    assert [row["preset"] for row in rows] == ["realistic"] * 3
    assert len({row["pos_max_m"] for row in rows}) == 3 and min(float(row["peak_ballast_left_n"]) for row in rows) > 0.1
    resumed = run_sweep(spec, tmp_path / "out", workers=1, progress=False)
    assert resumed.rows == rows and resumed.computed == []  # resumed: every chunk read back
    [bag] = worst_bags(spec, rows, tmp_path / "out", 1)
    worst = max(rows, key=lambda row: float(row["pos_max_m"]))
    scores = score(read_run(bag), get_scenario("heave"), START_TIME)
    assert scores["pos_max_m"] == pytest.approx(float(worst["pos_max_m"]), abs=1e-9)
