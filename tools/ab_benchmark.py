"""A/B benchmark: this checkout against a named base commit, on this machine, in one run
(`make bench BASE=<commit>`). Prints every figure of both and their ratio; asserts nothing.

This machine's speed varies by 2x from one session to the next, so a figure is only compared with
one measured minutes apart. The base is checked out in a worktree (build/ab/<commit>) with its own
set-up (its own .venv, tools/setup.sh of that commit); both are then driven through their `maarco`
command only, so any commit with `maarco run NAME [--headless] [--no-plots] --bag DIR --summary
FILE` can be the base. The runs go in interleaved pairs (base, head, then head, base, ...) and each
figure is the median over the pairs.

Figures, for every paper scenario unless said:
- lockstep loop RTF: sim seconds per wall second of the loop through the nodes, recorded to mcap
  (every topic on), from the run's summary;
- headless loop RTF, and that of `dive-and-surface` (the realistic preset: the real vehicle on its
  compiled kernel);
- `maarco run surge --headless --no-plots` and `maarco run sink-yaw-surge` (through the nodes,
  with its figures): the whole command, wall seconds from launch to exit;
- the peak memory of `maarco run sink-yaw-surge --no-plots`: the sum of the resident sets of its
  process tree (the orchestrator, the nodes, the recorder), sampled from /proc every 20 ms, and
  the sum of their proportional sets (PSS, /proc/PID/smaps_rollup: the shared libraries' pages
  split among the processes that map them, where the resident sets count them in each).

Before and after the figures it prints the CPUs the machine gives at once: a busy loop alone
against two side by side (a shared machine's steal time can leave one, and a run of two busy
processes, a lockstep run's nodes or a headless run's loop and bag writer, gains only from two).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PAPER_SCENARIOS = ("surge", "heave", "yaw", "sink-surge-heave", "sink-yaw-surge")
PAGE = os.sysconf("SC_PAGE_SIZE")


@dataclasses.dataclass(frozen=True)
class Side:
    """One version of the twin: its name, its checkout and its venv."""

    name: str
    root: Path

    @property
    def maarco(self) -> str:
        return str(self.root / ".venv" / "bin" / "maarco")

    def env(self) -> dict[str, str]:
        venv = self.root / ".venv"
        return {
            **os.environ,
            "AMENT_PREFIX_PATH": str(venv),
            "PATH": f"{venv / 'bin'}:{os.environ['PATH']}",
            "VIRTUAL_ENV": str(venv),
            "PYTHONUNBUFFERED": "1",
        }


def base_checkout(commit: str) -> Side:
    """The base commit in build/ab/<commit> with its own set-up (reused when it is there)."""
    sha = subprocess.run(
        ["git", "rev-parse", "--short=10", commit], cwd=REPO, capture_output=True, text=True, check=True
    ).stdout.strip()
    root = REPO / "build" / "ab" / sha
    if not (root / ".git").exists():
        subprocess.run(["git", "worktree", "add", "--detach", "--force", str(root), sha], cwd=REPO, check=True)
    print(f"base {commit} ({sha}): set-up in {root}", file=sys.stderr, flush=True)
    subprocess.run(["bash", "tools/setup.sh"], cwd=root, check=True)
    return Side(f"base {sha}", root)


def _run(side: Side, args: list[str], work: Path) -> tuple[float, dict[str, float]]:
    """`maarco run ARGS --bag ... --summary ...` in `work`: (wall seconds of the command, summary)."""
    tag = f"{len(list(work.iterdir()))}"
    summary = work / f"summary-{tag}.json"
    command = [side.maarco, "run", *args, "--bag", str(work / f"bag-{tag}"), "--summary", str(summary)]
    started = time.monotonic()
    done = subprocess.run(command, cwd=work, env=side.env(), capture_output=True, text=True, check=False)
    elapsed = time.monotonic() - started
    if done.returncode != 0:
        raise RuntimeError(f"{side.name}: {' '.join(args)} failed: {done.stderr.strip()[-500:]}")
    return elapsed, json.loads(summary.read_text())


def _peak_memory_mb(side: Side, args: list[str], work: Path, size: Callable[[int], int]) -> float:
    """The largest sum of `size(pid)` [bytes] over `maarco run ARGS`'s process tree, sampled [MB]."""
    tag = f"{len(list(work.iterdir()))}"
    command = [side.maarco, "run", *args, "--bag", str(work / f"mem-{tag}")]
    process = subprocess.Popen(command, cwd=work, env=side.env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    peak = 0
    while process.poll() is None:
        peak = max(peak, sum(size(pid) for pid in _tree(process.pid)))
        time.sleep(0.02 if size is _rss else 0.1)  # (smaps_rollup takes milliseconds to read)
    return peak / 1e6


def _tree(root: int) -> list[int]:
    """root and its descendants (from /proc/*/stat's parent field)."""
    children: dict[int, list[int]] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        children.setdefault(int(fields[1]), []).append(int(stat.parent.name))
    found, todo = [], [root]
    while todo:
        pid = todo.pop()
        found.append(pid)
        todo.extend(children.get(pid, []))
    return found


def _rss(pid: int) -> int:
    """The resident set of a process [bytes] (0 if it is gone): every page it maps, the shared
    libraries' too, so a sum over processes counts rclpy's and Fast DDS's libraries once each."""
    try:
        return int(Path(f"/proc/{pid}/statm").read_text().split()[1]) * PAGE
    except (OSError, IndexError, ValueError):
        return 0


def _pss(pid: int) -> int:
    """The proportional set of a process [bytes] (0 if it is gone): each shared page split among
    the processes that map it, so that a sum over processes is the memory they take together."""
    try:
        for line in Path(f"/proc/{pid}/smaps_rollup").read_text().splitlines():
            if line.startswith("Pss:"):
                return int(line.split()[1]) * 1024
    except (OSError, IndexError, ValueError):
        pass
    return 0


Measure = Callable[[Side, Path], float]


def _loop_rtf(args: list[str]) -> Measure:
    """The loop's real-time factor of `maarco run ARGS --no-plots`, from its summary."""

    def measure(side: Side, work: Path) -> float:
        return float(_run(side, [*args, "--no-plots"], work)[1]["real_time_factor"])

    return measure


def _command_s(args: list[str]) -> Measure:
    """Wall seconds of the whole `maarco run ARGS`."""

    def measure(side: Side, work: Path) -> float:
        return _run(side, args, work)[0]

    return measure


_BATCH_RATE = """
import time
from maarco_twin.batch import run_batch
from maarco_twin.scenarios import get_scenario
from maarco_twin.sweep import vehicle_config
scenario = get_scenario({name!r})
configs = [vehicle_config({{"run": k, "scenario": scenario.name}}) for k in range({count})]
run_batch(scenario.cut(1.0), configs[:2])
started = time.perf_counter()
run_batch(scenario, configs)
print({count} * scenario.duration / (time.perf_counter() - started))
"""


def _batch_rate(name: str, count: int) -> Measure:
    """The batch closed loop of `count` vehicles on a scenario, in the side's venv [vehicle-s/s]."""

    def measure(side: Side, work: Path) -> float:
        python = str(side.root / ".venv" / "bin" / "python")
        script = _BATCH_RATE.format(name=name, count=count)
        done = subprocess.run(
            [python, "-c", script], cwd=work, env=side.env(), capture_output=True, text=True, check=False
        )
        if done.returncode != 0:
            raise RuntimeError(f"{side.name}: the batch of {name} failed: {done.stderr.strip()[-500:]}")
        return float(done.stdout.split()[-1])

    return measure


def figures(scenarios: tuple[str, ...]) -> list[tuple[str, str, Measure]]:
    """(name, which way is better, measurement) of every figure."""
    table: list[tuple[str, str, Measure]] = []
    table += [(f"lockstep loop RTF  {name}", "higher", _loop_rtf([name])) for name in scenarios]
    table += [(f"headless loop RTF  {name}", "higher", _loop_rtf([name, "--headless"])) for name in scenarios]
    table.append(("headless loop RTF  dive-and-surface", "higher", _loop_rtf(["dive-and-surface", "--headless"])))
    table.append(("batch snow-traverse, N=1000 [veh-s/s]", "higher", _batch_rate("snow-traverse", 1000)))
    table.append(("run surge --headless --no-plots [s]", "lower", _command_s(["surge", "--headless", "--no-plots"])))
    table.append(("run sink-yaw-surge, with figures [s]", "lower", _command_s(["sink-yaw-surge"])))

    def memory(side: Side, work: Path) -> float:
        return _peak_memory_mb(side, ["sink-yaw-surge", "--no-plots"], work, _rss)

    def proportional_memory(side: Side, work: Path) -> float:
        return _peak_memory_mb(side, ["sink-yaw-surge", "--no-plots"], work, _pss)

    table.append(("peak memory, run sink-yaw-surge [MB]", "lower", memory))
    table.append(("  the same, proportional (PSS) [MB]", "lower", proportional_memory))
    return table


_BUSY_LOOP = "import time; t = time.perf_counter(); sum(range(20_000_000)); print(time.perf_counter() - t)"


def parallel_cpus() -> float:
    """The CPUs two busy processes get at once: 2 x the time of one alone / the time of two side by side."""

    def busy(count: int) -> float:
        started = [subprocess.Popen([sys.executable, "-c", _BUSY_LOOP], stdout=subprocess.PIPE) for _ in range(count)]
        return max(float(process.communicate()[0]) for process in started)

    return 2.0 * busy(1) / busy(2)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("base", help="the commit to compare against (a hash, tag or branch)")
    parser.add_argument("--pairs", type=int, default=3, help="interleaved pairs per figure (3)")
    parser.add_argument("--scenarios", nargs="+", default=list(PAPER_SCENARIOS))
    parser.add_argument(
        "--only", nargs="+", metavar="WORD", help="only the figures whose name has one of these (e.g. headless)"
    )
    args = parser.parse_args(argv)
    base, head = base_checkout(args.base), Side("head", REPO)
    subprocess.run(["bash", "tools/setup.sh"], cwd=REPO, check=True)
    print(
        f"{time.strftime('%Y-%m-%d %H:%M')}: {head.name} ({_describe(REPO)}) against {base.name}, "
        f"medians of {args.pairs} interleaved pairs"
    )
    print(f"CPUs at once: {parallel_cpus():.2f} of {len(os.sched_getaffinity(0))} (two busy loops against one)")
    print(f"{'figure':<40}{'base':>10}{'head':>10}{'head/base':>11}")
    with tempfile.TemporaryDirectory(prefix="maarco-ab-") as tmp:
        work = Path(tmp)
        for name, better, measure in figures(tuple(args.scenarios)):
            if args.only and not any(word in name for word in args.only):
                continue
            values: dict[str, list[float]] = {base.name: [], head.name: []}
            try:
                for pair in range(args.pairs):
                    for side in (base, head) if pair % 2 == 0 else (head, base):
                        values[side.name].append(measure(side, work))
            except RuntimeError as error:  # e.g. a scenario the base does not have
                print(f"{name:<40}{'n/a':>10}  ({str(error)[:80]})", flush=True)
                continue
            b, h = statistics.median(values[base.name]), statistics.median(values[head.name])
            print(f"{name:<40}{b:>10.2f}{h:>10.2f}{h / b:>10.2f}x  ({better} is better)", flush=True)
    print(f"CPUs at once: {parallel_cpus():.2f}, at the end")
    return 0


def _describe(root: Path) -> str:
    done = subprocess.run(
        ["git", "describe", "--always", "--dirty"], cwd=root, capture_output=True, text=True, check=False
    )
    return done.stdout.strip()


if __name__ == "__main__":
    sys.exit(main())
