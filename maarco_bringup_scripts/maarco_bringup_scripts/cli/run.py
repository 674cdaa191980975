"""`maarco run`: a scenario through the real nodes (or headless), recorded, scored, with figures."""

from __future__ import annotations

import argparse
import dataclasses
import json
import pickle
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

from maarco_bringup_scripts.cli.common import (
    EXIT_DIVERGED,
    EXIT_FAILED,
    EXIT_USAGE,
    RUNS_DIR,
    CliError,
    Commands,
    add_twin_arguments,
    check_run_options,
    figures_dir,
    process_age,
    scenario_argument,
    view_options,
    warn_about_params,
)
from maarco_bringup_scripts.supervisor import Timing
from maarco_twin.scenarios import Scenario

if TYPE_CHECKING:
    from maarco_bringup_scripts.figure_worker import FigureWorker
    from maarco_twin.scoring import RunSeries


def register(commands: Commands) -> None:
    run = commands.add_parser("run", help="run a scenario through the real nodes, recorded to a bag")
    run.add_argument(
        "scenario",
        nargs="?",
        help="a built-in scenario (maarco scenarios) or a scenario file, "
        "FILE.yaml; with --inputs, its initial state and environment (default: at rest at the origin)",
    )
    run.add_argument(
        "--inputs",
        type=Path,
        metavar="FILE.csv",
        help="play this drive schedule open loop instead of tracking (time,T_L,T_R,b_L,b_R; docs/identification.md)",
    )
    add_twin_arguments(run, "new bag folder (default: runs/<scenario>-<time>)", ("lockstep", "realtime"))
    run.add_argument(
        "--until",
        type=float,
        metavar="SECONDS",
        help="end the run after this much of the scenario (its reference unchanged)",
    )
    run.add_argument("--summary", type=Path, metavar="FILE.json", help="also write the summary as JSON here")
    run.add_argument(
        "--fail-on-diverge", action="store_true", help=f"exit with code {EXIT_DIVERGED} when the run diverges (for CI)"
    )
    run.add_argument("--no-plots", action="store_true", help="skip the figures")
    run.add_argument(
        "--headless",
        action="store_true",
        help="model, controller and reference in this process without DDS, as fast as possible",
    )
    run.set_defaults(handler=_run)


@dataclasses.dataclass
class RunReport:
    """What `maarco run` reports once the run is over: the summary, the figures and the exit code.
    A run through the nodes carries it through its exec (pickled: `load_report`, supervised_run.py)."""

    scenario: Scenario
    bag: Path
    mode: str  # lockstep, realtime or headless
    storage: str
    plots: bool
    limits: tuple[float, float]  # (thrust_max, ballast_max) [N], for the drives' figure
    surface_z: float | None  # [m] in odom, None where the run has no surface
    summary_file: Path | None
    fail_on_diverge: bool
    logs: Path | None  # the nodes' logs (none headless)


@dataclasses.dataclass
class Started:
    """What starts once the bag is complete: the figures' worker, a child that imports matplotlib
    while this process reads the run's series (never beside the nodes' memory), and the series
    (given, from a headless run, or read from the bag)."""

    figures: FigureWorker | None
    series: RunSeries


def start_report(context: RunReport, series: RunSeries | None = None) -> Started:
    """Start the figures' worker (unless --no-plots) and read the series where none was given."""
    from maarco_bringup_scripts.figure_worker import FigureWorker

    figures = FigureWorker() if context.plots else None
    if series is None:  # (rosbags' storage plugins only now: not beside the nodes)
        from maarco_bringup_scripts.bag_reader import read_run

        series = read_run(context.bag)
    return Started(figures, series)


def report(context: RunReport, timing: Timing, started: Started) -> int:
    """Print the run's summary and timing, then where the figures are; write the --summary JSON;
    the exit code (EXIT_DIVERGED for a diverged run under --fail-on-diverge)."""
    from maarco_bringup_scripts.orchestrator import START_TIME
    from maarco_bringup_scripts.summary import format_summary, format_timing
    from maarco_twin.scoring import score

    figures, series, bag = started.figures, started.series, context.bag
    if figures is not None:
        figures.request(series, bag.name, figures_dir(bag), context.limits, context.surface_z)
    summary = score(series, context.scenario, START_TIME)
    summary.update(
        mode=context.mode,
        storage=context.storage,
        bag=str(bag),
        logs=None if context.logs is None else str(context.logs),
        startup_s=timing.startup_s,
        loop_s=timing.loop_s,
        real_time_factor=summary["sim_time_s"] / max(timing.loop_s, 1e-9),
    )
    print(format_summary(summary))
    print(format_timing(timing.startup_s, timing.loop_s, summary["real_time_factor"]), flush=True)
    if figures is not None:
        try:
            print(f"  figures          {figures.result()[0].parent}")
        except RuntimeError as error:
            print(f"maarco run: warning: no figures: {error}", file=sys.stderr)
    summary["total_s"] = process_age()
    print(f"  total            {summary['total_s']:.2f} s (this command, from its start to here)")
    if context.summary_file is not None:
        context.summary_file.write_text(json.dumps(summary, indent=2) + "\n")
    if context.fail_on_diverge and summary["diverged"]:
        print(f"maarco run: the run diverged (exit code {EXIT_DIVERGED}, --fail-on-diverge)", file=sys.stderr)
        return EXIT_DIVERGED
    return 0


def run_failed(bag: Path, error: Exception) -> int:
    """Say why the run failed and what its bag keeps: EXIT_FAILED."""
    print(f"maarco run: error: {error}; {_kept(bag)}", file=sys.stderr)
    return EXIT_FAILED


def _kept(bag: Path) -> str:
    """What a run that ended early leaves."""
    return f"the bag {bag} keeps what was recorded" if bag.exists() else "no bag was written"


def load_report(path: Path) -> RunReport:
    """The report context `_run` pickled into `path` before its exec."""
    loaded = pickle.loads(path.read_bytes())
    assert isinstance(loaded, RunReport)
    return loaded


def _run(args: argparse.Namespace) -> int:
    from maarco_bringup_scripts.orchestrator import TwinConfig, exec_run, logs_dir, sim_config, surface_z
    from maarco_bringup_scripts.processes import RunError
    from maarco_sim.model import ParameterError, VehicleModel

    if args.scenario is None and args.inputs is None:
        raise CliError("give a scenario (maarco scenarios), a scenario file FILE.yaml, or --inputs FILE.csv")
    if args.scenario is not None:
        scenario = scenario_argument(args.scenario)
    else:
        scenario = Scenario(args.inputs.stem, f"{args.inputs.name} played open loop from rest at the origin", ())
    if args.inputs is not None:
        from maarco_control.input_schedule import InputScheduleError, read_csv

        try:
            scenario = scenario.with_inputs(read_csv(args.inputs))
        except InputScheduleError as error:
            raise CliError(str(error)) from None
    if args.until is not None:
        try:
            scenario = scenario.cut(args.until)
        except ValueError as error:
            raise CliError(f"--until: {error}") from None
    args.preset = args.preset or scenario.preset or "default"
    args.bag = args.bag or RUNS_DIR / f"{scenario.name}-{time.strftime('%Y%m%d-%H%M%S')}"
    check_run_options(args)
    bag = args.bag
    config = TwinConfig(
        bag,
        scenario,
        args.storage,
        args.mode,
        args.preset,
        args.params,
        args.verbose,
        args.sliding_mass,
        None if args.headless else view_options(args),
        args.world,
    )
    try:
        warn_about_params(config, "run")
        sim = sim_config(config)
        limits = VehicleModel(sim.vehicle).coeff
        surface = surface_z(sim)
    except ParameterError as error:
        raise CliError(str(error)) from None
    context = RunReport(
        scenario,
        bag,
        "headless" if args.headless else args.mode,
        args.storage,
        not args.no_plots,
        (limits.thrust_max, limits.ballast_max),
        surface,
        args.summary,
        args.fail_on_diverge,
        None if args.headless else logs_dir(bag),
    )
    try:
        if args.headless:  # (imports scipy: only here)
            from maarco_bringup_scripts.headless import run_headless

            timing = run_headless(config)
            started = start_report(context, timing.series)
        else:  # this process is replaced by the run's own, which reports (supervised_run.py)
            exec_run(config, lambda path: path.write_bytes(pickle.dumps(context)))
    except KeyboardInterrupt:  # headless (through the nodes, Ctrl-C ends the run as a RunError)
        print(f"maarco run: interrupted (Ctrl-C); {_kept(bag)}", file=sys.stderr)
        return EXIT_USAGE
    except (RunError, ParameterError) as error:
        if isinstance(error, ParameterError):
            raise CliError(str(error)) from None
        return run_failed(bag, error)
    return report(context, Timing(timing.startup_s, timing.loop_s), started)
