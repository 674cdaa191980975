"""What the `maarco` command says when it is stopped or its output cut short, as a user meets it in a
terminal: Ctrl-C (SIGINT to the whole process group) gives one line and no traceback, a run
stopped so keeps a readable bag, `| head` ends quietly, and `--fail-on-diverge` has its exit code."""

import os
import signal
import subprocess
import time
from collections.abc import Callable
from pathlib import Path

import pytest
from support import MAARCO

from maarco_bringup_scripts.bag_reader import open_bag


def _interrupted(args: list[str], ready: Callable[[], bool], after: float = 0.0) -> subprocess.CompletedProcess[str]:
    """Start `maarco ARGS` in a session of its own, SIGINT its group `after` [s] once `ready()`,
    and return what it did."""
    env = {**os.environ, "PYTHONFAULTHANDLER": "1"}  # a crash shows where it happened
    process = subprocess.Popen(
        [*MAARCO, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, start_new_session=True
    )
    deadline = time.monotonic() + 60.0
    while not ready() and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(after)
    assert process.poll() is None, "it ended before it could be interrupted"
    os.killpg(process.pid, signal.SIGINT)
    out, err = process.communicate(timeout=30)
    return subprocess.CompletedProcess(args, process.returncode, out, err)


@pytest.fixture(scope="module")
def excite_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 60 s open-loop excite bag (headless), for identify and bag info."""
    bag = tmp_path_factory.mktemp("excite") / "excite"
    done = subprocess.run(
        [*MAARCO, "run", "excite", "--headless", "--no-plots", "--bag", str(bag)],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    return bag


def test_ctrl_c_in_a_headless_run_is_one_line_and_the_bag_is_finalised(tmp_path: Path) -> None:
    bag = tmp_path / "bag"

    def in_the_loop() -> bool:  # the bag has chunks of messages on disk (flushed every second)
        return sum(file.stat().st_size for file in bag.glob("*.mcap")) > 256 * 1024

    done = _interrupted(["run", "dive-and-surface", "--headless", "--no-plots", "--bag", str(bag)], in_the_loop)
    assert done.returncode == 2 and "Traceback" not in done.stderr, done.stderr
    assert done.stderr.strip() == f"maarco run: interrupted (Ctrl-C); the bag {bag} keeps what was recorded"
    reader = open_bag(bag)  # complete, not in need of repair
    try:
        assert reader.message_count > 0
    finally:
        reader.close()


def test_a_headless_run_killed_leaves_its_bag_finished_by_the_writer_process(tmp_path: Path) -> None:
    """SIGKILL to the loop's process alone: its bag writer sees the pipe close and finishes the bag."""
    bag = tmp_path / "bag"
    process = subprocess.Popen(
        [*MAARCO, "run", "dive-and-surface", "--headless", "--no-plots", "--bag", str(bag)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 60.0
        while sum(f.stat().st_size for f in bag.glob("*.mcap")) <= 256 * 1024 and time.monotonic() < deadline:
            time.sleep(0.05)
        assert process.poll() is None, "it ended before it could be killed"
        process.kill()
        process.wait(timeout=30)
        deadline = time.monotonic() + 30.0  # the writer, orphaned, closes the bag
        while not (bag / "metadata.yaml").exists() and time.monotonic() < deadline:
            time.sleep(0.05)
    finally:
        os.killpg(process.pid, signal.SIGKILL) if process.poll() is None else None
    reader = open_bag(bag)  # complete, not in need of repair
    try:
        assert reader.message_count > 1000
    finally:
        reader.close()


def test_ctrl_c_in_identify_is_one_line(excite_bag: Path, tmp_path: Path) -> None:
    done = _interrupted(
        ["identify", str(excite_bag), "--fit", "X_uu,Z_ww,N_rr,X_udot", "--out", str(tmp_path / "fit.yaml")],
        lambda: True,
        after=2.5,
    )  # (while it fits)
    assert done.returncode == 2 and "Traceback" not in done.stderr, done.stderr
    assert done.stderr.strip().splitlines()[-1] == "maarco identify: interrupted (Ctrl-C)"
    assert "Error" not in done.stderr


def test_bag_info_into_a_closed_pipe_ends_quietly(excite_bag: Path) -> None:
    done = subprocess.run(
        f"{' '.join(MAARCO)} bag info {excite_bag} | head -1",
        shell=True,
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert done.stdout.startswith("bag:") and done.stderr == ""


def test_fail_on_diverge_exits_with_its_own_code(tmp_path: Path) -> None:
    args = ["run", "sink-surge-heave", "--preset", "paper", "--until", "31", "--headless", "--no-plots"]
    diverged = subprocess.run(
        [*MAARCO, *args, "--bag", str(tmp_path / "a"), "--fail-on-diverge"],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert diverged.returncode == 3 and "the run diverged (exit code 3" in diverged.stderr
    tolerated = subprocess.run(
        [*MAARCO, *args, "--bag", str(tmp_path / "b")], capture_output=True, text=True, timeout=120, check=False
    )
    assert tolerated.returncode == 0 and "WARNING          pitch reached" in tolerated.stdout


def test_a_truncated_mcap_with_its_metadata_points_to_bag_repair(excite_bag: Path, tmp_path: Path) -> None:
    """What a full disk or a killed copy leaves: metadata.yaml whole, the .mcap cut short."""
    import shutil

    cut = tmp_path / "cut"
    shutil.copytree(excite_bag, cut)
    mcap = next(cut.glob("*.mcap"))
    mcap.write_bytes(mcap.read_bytes()[: mcap.stat().st_size // 2])
    done = subprocess.run([*MAARCO, "bag", "info", str(cut)], capture_output=True, text=True, timeout=60, check=False)
    assert done.returncode == 2 and len(done.stderr.strip().splitlines()) == 1, done.stderr
    assert f"run: maarco bag repair {cut}" in done.stderr


def test_a_teardown_that_hangs_ends_at_its_deadline_and_one_that_does_not_is_untouched() -> None:
    """maarco_ros.signals.teardown_deadline: SIGALRM's default action ends a stuck process (what a
    Fast DDS participant that spins in its teardown needs); a quick teardown disarms it."""
    import sys

    script = (
        "import time\nfrom maarco_ros.signals import teardown_deadline\n"
        "with teardown_deadline(1):\n    time.sleep({})\n"
    )
    started = time.monotonic()
    stuck = subprocess.run([sys.executable, "-c", script.format(30)], capture_output=True, timeout=20, check=False)
    assert stuck.returncode == -signal.SIGALRM and time.monotonic() - started < 10
    quick = subprocess.run(
        [sys.executable, "-c", script.format(0) + "time.sleep(1.5)\nprint('done')"],
        capture_output=True,
        text=True,
        timeout=20,
        check=False,
    )
    assert quick.returncode == 0 and quick.stdout.strip() == "done"


@pytest.mark.parametrize(
    "world, preset, words",
    [
        ("nowhere.yaml", "realistic", "nowhere.yaml: cannot read"),
        ("mud.yaml", "realistic", "mud.yaml, line 1: ground.material: unknown material 'mud'"),
        ("snow.yaml", "default", "needs screw_drives (on in the realistic preset)"),
    ],
)
def test_a_bad_world_is_a_usage_error_before_anything_starts(
    tmp_path: Path, world: str, preset: str, words: str
) -> None:
    (tmp_path / "mud.yaml").write_text("ground: {plane: {z0: 0}, material: mud}\n")
    (tmp_path / "snow.yaml").write_text("ground: {plane: {z0: 0}, material: snow}\n")
    args = ["run", "surge", "--headless", "--until", "1", "--no-plots", "--preset", preset]
    done = subprocess.run(
        [*MAARCO, *args, "--world", str(tmp_path / world), "--bag", str(tmp_path / "b")],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 2 and words in done.stderr and "Traceback" not in done.stderr, done.stderr
    assert not (tmp_path / "b").exists()
