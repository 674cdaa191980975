"""The `maarco` command: run scenarios through the real nodes, record, inspect bags.

maarco run SCENARIO|FILE.yaml [--bag DIR] [--storage mcap|sqlite3] [--mode lockstep|realtime]
                    [--preset default|paper|realistic] [--params FILE] [--summary FILE]
maarco scenarios
maarco replay BAG [--params FILE] [--preset ...] [--bag OUT] [--summary FILE]
maarco record TOPIC... --bag DIR [--storage ...] [--use-sim-time]
maarco bag info BAG
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

from maarco_sim.model.params import PRESETS
from maarco_twin.scenarios import Scenario, builtin_scenarios, get_scenario

if TYPE_CHECKING:
    from maarco_bringup_scripts.orchestrator import TwinConfig

RUNS_DIR = Path("runs")
EXIT_FAILED = 1  # a run could not complete
EXIT_USAGE = 2  # a usage error, or Ctrl-C
EXIT_DIVERGED = 3  # the run diverged (with --fail-on-diverge)
PAPER_MODEL_PRESETS = ("default", "paper")  # what replay and identify model
UNMATCHED_WARNING_S = 3.0  # `maarco record` warns about a topic with no publisher by then [wall s]
_IMPORTED = time.monotonic()


class CliError(Exception):
    """A one-line error for the user; exit code 2."""


def _run(args: argparse.Namespace) -> int:
    from maarco_bringup_scripts.bag_reader import read_run
    from maarco_bringup_scripts.figure_worker import FigureWorker
    from maarco_bringup_scripts.orchestrator import START_TIME, TwinConfig, logs_dir, run, sim_config, surface_z
    from maarco_bringup_scripts.processes import RunError
    from maarco_bringup_scripts.summary import format_summary, format_timing
    from maarco_sim.model import ParameterError, VehicleModel
    from maarco_twin.scoring import score

    if args.scenario is None and args.inputs is None:
        raise CliError("give a scenario (maarco scenarios), a scenario file FILE.yaml, or --inputs FILE.csv")
    if args.scenario is not None:
        scenario = _scenario(args.scenario)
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
    _check_common(args)
    bag = args.bag
    config = TwinConfig(bag, scenario, args.storage, args.mode, args.preset, args.params, args.verbose)
    try:
        _warn_about_params(config, "run")
        sim = sim_config(config)
        limits = VehicleModel(sim.vehicle).coeff
        surface = surface_z(sim)
    except ParameterError as error:
        raise CliError(str(error)) from None
    try:
        if args.headless:  # (imports scipy: only here)
            from maarco_bringup_scripts.headless import run_headless

            timing = run_headless(config)
        else:
            timing = run(config)
    except KeyboardInterrupt:  # headless (through the nodes, Ctrl-C ends the run as a RunError)
        kept = f"the bag {bag} keeps what was recorded" if bag.exists() else "no bag was written"
        print(f"maarco run: interrupted (Ctrl-C); {kept}", file=sys.stderr)
        return EXIT_USAGE
    except (RunError, ParameterError) as error:
        if isinstance(error, ParameterError):
            raise CliError(str(error)) from None
        kept = f"the bag {bag} keeps what was recorded" if bag.exists() else "no bag was written"
        print(f"maarco run: error: {error}; {kept}", file=sys.stderr)
        return EXIT_FAILED
    # The figures in a child started only now (its memory never beside the nodes'), importing
    # matplotlib while this process scores the run.
    figures = None if args.no_plots else FigureWorker()
    if figures is not None:
        figures.request(bag, figures_dir(bag), (limits.thrust_max, limits.ballast_max), surface)
    summary = score(read_run(bag), scenario, START_TIME)
    summary.update(
        mode="headless" if args.headless else args.mode,
        storage=args.storage,
        bag=str(bag),
        logs=None if args.headless else str(logs_dir(bag)),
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
    if args.summary is not None:
        args.summary.write_text(json.dumps(summary, indent=2) + "\n")
    if args.fail_on_diverge and summary["diverged"]:
        print(f"maarco run: the run diverged (exit code {EXIT_DIVERGED}, --fail-on-diverge)", file=sys.stderr)
        return EXIT_DIVERGED
    return 0


def process_age() -> float:
    """Wall seconds since this process started (from /proc; since the import of this module where
    there is none)."""
    try:
        start_ticks = int(Path("/proc/self/stat").read_text().rsplit(")", 1)[1].split()[19])
        uptime = float(Path("/proc/uptime").read_text().split()[0])
        return uptime - start_ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return time.monotonic() - _IMPORTED


def _warn_about_params(config: TwinConfig, command: str) -> None:
    """Print a warning for each key of the params file that no MAARCO node reads."""
    from maarco_bringup_scripts.orchestrator import params_file_warnings

    for warning in params_file_warnings(config):
        print(f"maarco {command}: warning: {warning}", file=sys.stderr)


def _up(args: argparse.Namespace) -> int:
    from maarco_bringup_scripts.orchestrator import TwinConfig, up
    from maarco_bringup_scripts.processes import RunError
    from maarco_sim.model import ParameterError

    args.preset = args.preset or "default"
    _check_common(args)
    config = TwinConfig(args.bag, None, args.storage, args.mode, args.preset, args.params, args.verbose)
    try:
        _warn_about_params(config, "up")
        served_s = up(config)
    except ParameterError as error:
        raise CliError(str(error)) from None
    except RunError as error:
        print(f"maarco up: error: {error}", file=sys.stderr)
        return EXIT_FAILED
    print(f"maarco up: stopped after {served_s:.1f} s; nodes stopped.{_bag_report(args.bag)}")
    return 0


def _bag_report(bag: Path | None) -> str:
    """' Bag X: N messages, S s of sim time.' (or why not), for the last line of a command."""
    from maarco_bringup_scripts.bag_reader import BagError, open_bag

    if bag is None:
        return " Nothing was recorded (no --bag)."
    try:
        reader = open_bag(bag)
    except BagError as error:
        return f" {error}"
    try:
        return f" Bag {bag}: {reader.message_count} messages, {reader.duration * 1e-9:.1f} s of sim time."
    finally:
        reader.close()


def _pause(args: argparse.Namespace) -> int:
    from maarco_bringup_scripts.orchestrator import set_paused
    from maarco_bringup_scripts.processes import RunError

    paused = args.command == "pause"
    try:
        set_paused(args.node, paused, args.timeout)
    except RunError as error:
        raise CliError(str(error)) from None
    print(f"{args.node}: {'paused (sim time held)' if paused else 'resumed'}")
    return 0


def _scenario(name_or_file: str) -> Scenario:
    """A built-in scenario by name, or a scenario file (a path ending in .yaml or .yml)."""
    if name_or_file.endswith((".yaml", ".yml")):
        from maarco_twin.scenarios.files import ScenarioFileError, load_scenario

        try:
            return load_scenario(name_or_file)
        except ScenarioFileError as error:
            raise CliError(str(error)) from None
    if name_or_file not in builtin_scenarios():
        raise CliError(
            f"unknown scenario {name_or_file!r}; known: {', '.join(builtin_scenarios())} (or a scenario .yaml file)"
        )
    return get_scenario(name_or_file)


def _check_common(args: argparse.Namespace) -> None:
    """The checks `run` and `up` share: preset (a scenario file's too), params file, bag folder."""
    if args.preset not in PRESETS:
        raise CliError(f"unknown preset {args.preset!r}; known: {', '.join(PRESETS)}")
    if args.params is not None:
        try:
            args.params.read_text()
        except OSError as error:
            raise CliError(f"cannot read parameter file {args.params}: {error.strerror or error}") from None
    if args.bag is not None and args.bag.exists():
        raise CliError(f"{args.bag} exists already; not overwriting it (choose another --bag)")


def _scenarios(_args: argparse.Namespace) -> int:
    for scenario in builtin_scenarios().values():
        preset = f" [{scenario.preset}]" if scenario.preset else ""
        print(f"{scenario.name:<18}{scenario.duration:>5.0f} s  {scenario.description}{preset}")
    return 0


def _record(args: argparse.Namespace) -> int:
    from maarco_bringup_scripts.bag_writer import BagExistsError
    from maarco_bringup_scripts.recorder import record

    topics: dict[str, str | None] = {}
    for item in args.topics:
        topic, _, msgtype = item.partition(":")
        topics[topic] = msgtype or None
    try:
        return record(
            args.bag,
            topics,
            args.storage,
            args.use_sim_time,
            set(args.latched),
            dict(_publishers(item) for item in args.ready_when_matched),
            args.ready_file,
            args.stamp_from_header,
            None if args.until_stamp is None else round(args.until_stamp * 1e9),
            args.reached_file,
            None if args.until_topics is None else dict(_until(item) for item in args.until_topics),
            warn_unmatched_after=None if args.ready_file is not None else UNMATCHED_WARNING_S,
        )
    except BagExistsError as error:
        raise CliError(str(error)) from None


def _publishers(item: str) -> tuple[str, int]:
    """TOPIC or TOPIC=N of --ready-when-matched: the topic and how many publishers it needs."""
    topic, _, count = item.partition("=")
    try:
        return topic, int(count) if count else 1
    except ValueError:
        raise CliError(f"--ready-when-matched {item!r}: expected TOPIC or TOPIC=N") from None


def _until(item: str) -> tuple[str, int | None]:
    """TOPIC or TOPIC=SECONDS of --until-topics: the topic and its own last stamp [ns]."""
    topic, _, seconds = item.partition("=")
    try:
        return topic, round(float(seconds) * 1e9) if seconds else None
    except ValueError:
        raise CliError(f"--until-topics {item!r}: expected TOPIC or TOPIC=SECONDS") from None


def _bag_info(args: argparse.Namespace) -> int:
    from maarco_bringup_scripts.bag_reader import BagError, open_bag, storage_identifier

    try:
        reader = open_bag(args.bag)
    except BagError as error:
        raise CliError(str(error)) from None
    try:
        print(f"bag:       {args.bag}")
        print(f"storage:   {storage_identifier(args.bag)}")
        print(f"duration:  {reader.duration * 1e-9:.3f} s")
        print(f"messages:  {reader.message_count}")
        for connection in reader.connections:
            print(f"  {connection.topic:<28}{connection.msgtype:<36}{connection.msgcount:>8}")
    finally:
        reader.close()
    return 0


def _bag_play(args: argparse.Namespace) -> int:
    from maarco_bringup_scripts.bag_reader import BagError
    from maarco_bringup_scripts.player import play

    try:
        return play(
            args.bag,
            args.rate,
            args.topics or None,
            args.clock,
            args.loop,
            args.start_offset,
            args.wait_for_subscribers,
        )
    except (BagError, ValueError) as error:
        raise CliError(str(error)) from None


def _bag_repair(args: argparse.Namespace) -> int:
    from maarco_bringup_scripts.bag_reader import BagError
    from maarco_bringup_scripts.bag_repair import repair

    out = args.out or args.bag.parent / f"{args.bag.name}-repaired"
    try:
        counts = repair(args.bag, out)
    except BagError as error:
        raise CliError(str(error)) from None
    print(f"repaired {sum(counts.values())} messages into {out}")
    for topic, count in counts.items():
        print(f"  {topic:<28}{count:>8}")
    return 0


def _plot(args: argparse.Namespace) -> int:
    from maarco_bringup_scripts.bag_reader import BagError
    from maarco_bringup_scripts.plot import plot_bag

    try:
        for path in plot_bag(args.bag, args.out or figures_dir(args.bag), surface_z=args.surface_z):
            print(path)
    except BagError as error:
        raise CliError(str(error)) from None
    return 0


def _replay(args: argparse.Namespace) -> int:
    from maarco_bringup_scripts.bag_reader import BagError, topic_remap
    from maarco_bringup_scripts.replay import format_summary, plot, replay_bag, summary, write_bag
    from maarco_sim.model import ParameterError
    from maarco_twin.replay import ReplayError

    _check_paper_preset(args.preset, "replay")
    if args.bag is not None and args.bag.exists():
        raise CliError(f"{args.bag} exists already; not overwriting it (choose another --bag)")
    try:
        topics = topic_remap(args.source, args.odom_topic, args.inputs_topic)
        result = replay_bag(args.source, args.preset, args.params, args.threshold, args.namespace, topics)
    except (BagError, ReplayError, ParameterError) as error:
        raise CliError(str(error)) from None
    for warning in result.warnings:
        print(f"maarco replay: warning: {warning}", file=sys.stderr)
    print(format_summary(args.source, result))
    if args.bag is not None:
        write_bag(args.bag, result, args.namespace)
        print(f"  bag              {args.bag}")
    if not args.no_plots:
        figure = args.source.parent / f"{args.source.name}-replay.png"
        plot(figure, args.source, result)
        print(f"  figure           {figure}")
    if args.summary is not None:
        args.summary.write_text(json.dumps(summary(result), indent=2) + "\n")
    return 0


def _check_paper_preset(preset: str, command: str) -> None:
    """replay and identify model the paper's vehicle only: CliError for any other preset."""
    if preset not in PRESETS:
        raise CliError(f"unknown preset {preset!r}; known: {', '.join(PRESETS)}")
    if preset not in PAPER_MODEL_PRESETS:
        raise CliError(f"--preset {preset}: {command} models the paper's vehicle only (deep, ideal drives), with "
                       f"the presets {' or '.join(PAPER_MODEL_PRESETS)}; the real vehicle's water ballast, surface "
                       "and screws are not replayed")  # fmt: skip


def _identify(args: argparse.Namespace) -> int:
    from maarco_bringup_scripts.bag_reader import BagError
    from maarco_bringup_scripts.identify import dump_summary, format_result, run_identify, summary, write_params
    from maarco_bringup_scripts.replay import sim_config
    from maarco_ros.parameter_table import node_values, read_sections
    from maarco_sim.model import ParameterError
    from maarco_twin.identification import IdentificationError, Settings, check_names

    _check_paper_preset(args.preset, "identify")
    fit = [name for item in args.fit for name in item.split(",") if name]
    try:
        check_names(fit)
        base = sim_config(args.preset, args.params)
        settings = Settings(window=args.window, equation_error_only=args.equation_error_only)
        started = time.monotonic()
        result = run_identify(args.bags, fit, base, args.source, args.namespace, settings, args.add_noise,
                              args.odom_topic, args.inputs_topic)  # fmt: skip
    except (BagError, IdentificationError, ParameterError) as error:
        raise CliError(str(error)) from None
    elapsed = time.monotonic() - started
    print(format_result(result, elapsed))
    user = node_values(read_sections(args.params), "sim_node") if args.params is not None else {}
    if args.preset != "default":
        user["preset"] = args.preset
    write_params(args.out, result, user, [str(b) for b in args.bags])
    print(f"  params file      {args.out} (maarco run --params {args.out}; maarco replay --params {args.out})")
    if args.summary is not None:
        dump_summary(args.summary, summary(result, [str(b) for b in args.bags], elapsed))
    return 0


def _sweep(args: argparse.Namespace) -> int:
    from maarco_bringup_scripts.sweep import SweepError, figures, run_sweep, worst_bags
    from maarco_twin.sweep import SweepSpecError, read_spec

    try:
        spec = read_spec(args.spec.read_text(), str(args.spec))
    except OSError as error:
        raise CliError(f"cannot read sweep spec {args.spec}: {error.strerror or error}") from None
    except SweepSpecError as error:
        raise CliError(f"{args.spec}: {error}") from None
    if args.workers is not None and args.workers < 1:
        raise CliError(f"--workers must be at least 1, got {args.workers}")
    try:
        result = run_sweep(spec, args.out, workers=args.workers, scheduler=args.scheduler,
                           connect_timeout=args.connect_timeout)  # fmt: skip
    except (SweepError, SweepSpecError) as error:
        raise CliError(str(error)) from None
    except KeyboardInterrupt:
        raise CliError(f"interrupted (Ctrl-C); the finished chunks are in {args.out / 'chunks'}: "
                       "run the same command again to resume") from None  # fmt: skip
    rows = result.rows
    report = json.loads((args.out / "summary.json").read_text())
    sim_seconds = sum(get_scenario(str(row["scenario"])).duration for row in result.computed)
    read_back = len(rows) - len(result.computed)
    speed = f"{sim_seconds / max(result.compute_s, 1e-9):.0f} vehicle-sim-s per s" if result.computed else "none"
    resumed = f"; {read_back} read back from {args.out}" if read_back else ""
    print(f"sweep {spec.name}: {len(rows)} runs; {len(result.computed)} computed in {result.compute_s:.1f} s "
          f"({speed}){resumed}")  # fmt: skip
    pos = report["scores"]["pos_max_m"]
    print(f"  pos_max_m        median {pos['median']:.3e} m, p95 {pos['p95']:.3e} m, max {pos['max']:.3e} m")
    print(f"  diverged         {report['diverged']} runs ({report['flipped']} flipped)")
    for name, rate in report["pass_rate"].items():
        print(f"  pass {name:<16} {100 * rate:.1f} % (<= {spec.thresholds[name]:g})")
    print(f"  results          {args.out / 'results.csv'}, {args.out / 'summary.json'}")
    if not args.no_plots:
        print(f"  figures          {', '.join(str(p) for p in figures(spec, rows, args.out))}")
    if args.bags:
        bags = worst_bags(spec, rows, args.out, args.bags)
        print(f"  worst runs       {', '.join(str(b) for b in bags)} (bags, re-run headless)")
    return 0


def _params(args: argparse.Namespace) -> int:
    from maarco_bringup_scripts import parameter_docs

    if args.yaml is not None:
        tables = {table.node: table for table in parameter_docs.TABLES}
        if args.yaml not in tables:
            raise CliError(f"unknown node {args.yaml!r}; known: {', '.join(tables)}")
        print(parameter_docs.params_yaml(tables[args.yaml]), end="")
    else:
        print(parameter_docs.markdown(), end="")
    return 0


def figures_dir(bag: Path) -> Path:
    """Where the figures of a bag go by default: a folder beside it."""
    return bag.parent / f"{bag.name}-figures"


def _add_twin_arguments(parser: argparse.ArgumentParser, bag_help: str, modes: tuple[str, str]) -> None:
    """The options `run` and `up` share; the first of `modes` is the default."""
    parser.add_argument("--bag", type=Path, help=bag_help)
    parser.add_argument("--storage", choices=("mcap", "sqlite3"), default="mcap")
    parser.add_argument("--mode", choices=modes, default=modes[0])
    preset_help = "paper: z_b = 0; realistic: docs/realism.md (default: the scenario's, else default)"
    parser.add_argument("--preset", choices=PRESETS, help=preset_help)
    parser.add_argument("--params", type=Path, metavar="FILE.yaml", help="--params-file YAML for the nodes")
    parser.add_argument("--verbose", action="store_true", help="show the nodes' INFO lines too (WARN and ERROR always)")


def _add_topic_arguments(parser: argparse.ArgumentParser) -> None:
    """A bag's own topic names, for `replay` and `identify`."""
    parser.add_argument("--odom-topic", help="the odometry (nav_msgs/Odometry) if not NAMESPACE/odom")
    parser.add_argument("--inputs-topic", help="the drives' inputs if not NAMESPACE/drive_state or drive_cmd: "
                        "a DriveState (applied) or a DriveCommand (commanded), by its type in the bag")  # fmt: skip


SYNOPSIS_WIDTH = 110  # columns of the usage lines (the README's synopsis is generated at this width)


def _formatter(prog: str) -> argparse.HelpFormatter:
    return argparse.HelpFormatter(prog, width=SYNOPSIS_WIDTH)


class _Parser(argparse.ArgumentParser):
    """The command's parsers (every subcommand's too, as the subparsers' parser_class): usage lines
    at SYNOPSIS_WIDTH, and a usage error in one line, as every other error (exit code 2)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**{"formatter_class": _formatter, **kwargs})

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def synopsis() -> str:
    """Every command's usage line, as `maarco COMMAND --help` prints it: the README's synopsis
    (test/unit/test_readme.py holds the README to it)."""
    lines = []

    def walk(parser: argparse.ArgumentParser) -> None:
        commands = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
        if not commands:
            lines.append(parser.format_usage().removeprefix("usage: ").replace(" [-h]", "").rstrip())
            return
        for child in commands[0].choices.values():
            walk(child)

    walk(build_parser())
    return "\n".join(lines) + "\n"


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="maarco", description="The MAARCO digital twin.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    run = sub.add_parser("run", help="run a scenario through the real nodes, recorded to a bag")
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
    _add_twin_arguments(run, "new bag folder (default: runs/<scenario>-<time>)", ("lockstep", "realtime"))
    run.add_argument("--until", type=float, metavar="SECONDS",
                     help="end the run after this much of the scenario (its reference unchanged)")  # fmt: skip
    run.add_argument("--summary", type=Path, metavar="FILE.json", help="also write the summary as JSON here")
    run.add_argument("--fail-on-diverge", action="store_true",
                     help=f"exit with code {EXIT_DIVERGED} when the run diverges (for CI)")  # fmt: skip
    run.add_argument("--no-plots", action="store_true", help="skip the figures")
    run.add_argument(
        "--headless",
        action="store_true",
        help="model, controller and reference in this process without DDS, as fast as possible",
    )
    run.set_defaults(handler=_run)

    service = sub.add_parser("up", help="the twin as a service for other ROS programs, until Ctrl-C")
    _add_twin_arguments(service, "also record everything to this new bag", ("realtime", "lockstep"))
    service.set_defaults(handler=_up)

    for name, what in (("pause", "hold sim time"), ("resume", "let sim time run again")):
        control = sub.add_parser(name, help=f"{what}: set the simulator's `paused` parameter (a running twin)")
        control.add_argument("--node", default="/maarco/sim_node", help="the simulator node (default /maarco/sim_node)")
        control.add_argument("--timeout", type=float, default=10.0, help="wait this long for it [s]")
        control.set_defaults(handler=_pause)

    scenarios = sub.add_parser("scenarios", help="list the scenarios")
    scenarios.set_defaults(handler=_scenarios)

    replay = sub.add_parser(
        "replay",
        help="a bag's recorded inputs through the model, open loop, against its state",
    )
    replay.add_argument("source", type=Path, metavar="BAG")
    replay.add_argument("--params", type=Path, help="--params-file YAML: the model's parameters (its sim_node keys)")
    replay.add_argument("--preset", default="default", help="default | paper: the paper's model, which replay uses")
    replay.add_argument("--bag", type=Path, help="also write a bag with the recorded and the replayed odometry")
    replay.add_argument("--summary", type=Path, help="also write the divergence as JSON here")
    replay.add_argument("--threshold", type=float, default=0.05, help="position divergence reported [m] (0.05)")
    _add_topic_arguments(replay)
    replay.add_argument("--namespace", default="/maarco", help="of the bag's odom and drive_state (/maarco)")
    replay.add_argument("--no-plots", action="store_true", help="skip the figure")
    replay.set_defaults(handler=_replay)

    ident = sub.add_parser("identify", help="fit the model's coefficients to bags; writes a params file")
    ident.add_argument("bags", type=Path, nargs="+", metavar="BAG")
    ident.add_argument("--fit", nargs="+", required=True, metavar="NAMES",
                       help="what to estimate, e.g. X_uu,Z_ww,N_rr,z_b: any derived coefficient (maarco-model), z_b, "
                       "thrust_gain_left/right, ballast_gain_left/right")  # fmt: skip
    ident.add_argument("--out", type=Path, required=True, metavar="FILE.yaml", help="the params file to write")
    ident.add_argument("--params", type=Path, help="--params-file YAML: the starting model (its sim_node keys)")
    ident.add_argument("--preset", default="default", help="default | paper: the paper's model, which is fitted")
    ident.add_argument("--source", choices=("odom", "sensors"), default="odom",
                       help="odom: the odometry (the twin's ground truth); sensors: IMU, depth and DVL")  # fmt: skip
    ident.add_argument("--window", type=float, default=5.0, help="output-error windows [s] (5)")
    ident.add_argument("--equation-error-only", action="store_true", help="stop after the first (linear) estimate")
    ident.add_argument(
        "--add-noise",
        type=int,
        metavar="SEED",
        help="add the twin's sensor noise to each channel first (to test a fit on noisy data)",
    )
    ident.add_argument("--summary", type=Path, help="also write the estimates and statistics as JSON here")
    _add_topic_arguments(ident)
    ident.add_argument("--namespace", default="/maarco", help="of the bag's topics (/maarco)")
    ident.set_defaults(handler=_identify)

    sweep = sub.add_parser(
        "sweep",
        help="many runs at once: a grid or Monte Carlo over parameters, gains, scenarios",
    )
    sweep.add_argument("spec", type=Path, metavar="SPEC.yaml", help="the sweep (docs/sweeps.md)")
    sweep.add_argument("--out", type=Path, required=True, metavar="DIR", help="results here; a rerun resumes")
    sweep.add_argument("--workers", type=int, help="local worker processes (default: every core)")
    sweep.add_argument("--scheduler", metavar="ADDRESS", help="a Dask distributed scheduler, tcp://HOST:8786")
    sweep.add_argument("--connect-timeout", type=float, default=10.0, metavar="SECONDS",
                       help="how long to wait for the Dask scheduler (10)")  # fmt: skip
    sweep.add_argument("--bags", type=int, default=0, metavar="WORST_K", help="re-run the K worst runs as bags")
    sweep.add_argument("--no-plots", action="store_true", help="skip the figures")
    sweep.set_defaults(handler=_sweep)

    params = sub.add_parser("params", help="the nodes' parameter tables (Markdown), or a node's params file")
    params.add_argument("--yaml", metavar="NODE", help="print NODE's params file (sim_node, controller_node)")
    params.add_argument("--markdown", action="store_true", help="the tables as Markdown (the default)")
    params.set_defaults(handler=_params)

    rec = sub.add_parser("record", help="record live topics to a bag until Ctrl-C")
    rec.add_argument("topics", nargs="+", help="TOPIC or TOPIC:pkg/msg/Type")
    rec.add_argument("--bag", type=Path, required=True)
    rec.add_argument("--storage", choices=("mcap", "sqlite3"), default="mcap")
    rec.add_argument("--use-sim-time", action="store_true", help="stamp with /clock instead of the wall clock")
    rec.add_argument(
        "--stamp-from-header",
        action="store_true",
        help="bag time = the message's header.stamp (Clock: its time) where it has one",
    )
    rec.add_argument("--latched", nargs="*", default=[], help="topics to subscribe transient-local")
    rec.add_argument(
        "--until-stamp",
        type=float,
        help="with --stamp-from-header: stop once every stamped topic reached this time [s]",
    )
    rec.add_argument("--ready-file", type=Path, help=argparse.SUPPRESS)  # for the orchestrator
    rec.add_argument("--ready-when-matched", nargs="*", default=[], help=argparse.SUPPRESS)
    rec.add_argument("--reached-file", type=Path, help=argparse.SUPPRESS)  # when --until-stamp was reached
    rec.add_argument("--until-topics", nargs="*", metavar="TOPIC[=SECONDS]",
                     help="with --until-stamp: only these topics must reach it (or their own last stamp)")  # fmt: skip
    rec.set_defaults(handler=_record)

    bag = sub.add_parser("bag", help="inspect bags")
    bag_sub = bag.add_subparsers(dest="bag_command", required=True, parser_class=_Parser)
    info = bag_sub.add_parser("info", help="storage, duration, topics with types and counts")
    info.add_argument("bag", type=Path)
    info.set_defaults(handler=_bag_info)
    play = bag_sub.add_parser("play", help="republish a bag with its recorded timing")
    play.add_argument("bag", type=Path)
    play.add_argument("--rate", type=float, default=1.0, help="playback speed factor")
    play.add_argument("--topics", nargs="*", help="only these topics")
    play.add_argument("--clock", action="store_true", help="publish /clock with the bag time")
    play.add_argument("--loop", action="store_true", help="play again and again until Ctrl-C")
    play.add_argument("--start-offset", type=float, default=0.0, help="skip the first S seconds of the bag")
    play.add_argument(
        "--wait-for-subscribers",
        action="store_true",
        help="before playing, wait (up to 10 s) until every topic has a subscriber",
    )
    play.set_defaults(handler=_bag_play)

    fix = bag_sub.add_parser("repair", help="rewrite what a killed recorder left into a complete new bag")
    fix.add_argument("bag", type=Path)
    fix.add_argument("--out", type=Path, help="the new bag (default: <bag>-repaired beside it)")
    fix.set_defaults(handler=_bag_repair)

    plot = sub.add_parser("plot", help="PNG figures of a run (pose, speeds, drives, 3-D path)")
    plot.add_argument("bag", type=Path)
    plot.add_argument("--out", type=Path, help="folder for the figures (default: <bag>-figures beside it)")
    plot.add_argument("--surface-z", type=float, metavar="Z", help="draw the water surface at this z [m] in odom")
    plot.set_defaults(handler=_plot)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Exit codes: 0 done, 1 a run failed, 2 a usage error or Ctrl-C, 3 a run diverged under
    --fail-on-diverge."""
    args = build_parser().parse_args(argv)
    interrupted = _catch_interrupts()
    try:
        return int(args.handler(args))
    except CliError as error:
        print(f"maarco {args.command}: error: {error}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print(f"maarco {args.command}: interrupted (Ctrl-C)", file=sys.stderr)
        return EXIT_USAGE
    except SystemError:
        # Ctrl-C while compiled code (Numba, via scipy) ran surfaces as "returned a result with an
        # exception set": the interrupt is what happened.
        if not interrupted():
            raise
        print(f"maarco {args.command}: interrupted (Ctrl-C)", file=sys.stderr)
        return EXIT_USAGE
    except BrokenPipeError:  # the reader of the output went away (`maarco bag info BAG | head`)
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no second error at exit
        return 0


def _catch_interrupts() -> Callable[[], bool]:
    """SIGINT raises KeyboardInterrupt as by default, and is remembered: the returned function
    says whether one came."""
    seen: list[int] = []

    def on_interrupt(signum: int, frame: object) -> None:
        seen.append(signum)
        raise KeyboardInterrupt

    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, on_interrupt)
    return lambda: bool(seen)


if __name__ == "__main__":
    sys.exit(main())
