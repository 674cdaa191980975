"""What every `maarco` verb shares: the one-line error and the exit codes, the parser class,
the option groups of several verbs and their checks."""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn, TypeAlias

from maarco_bringup_scripts.live_view import ViewOptions
from maarco_sim.model.params import PRESETS
from maarco_twin.scenarios import Scenario, builtin_scenarios, get_scenario

if TYPE_CHECKING:
    from maarco_bringup_scripts.orchestrator import TwinConfig

RUNS_DIR = Path("runs")
EXIT_FAILED = 1  # a run could not complete
EXIT_USAGE = 2  # a usage error, or Ctrl-C
EXIT_DIVERGED = 3  # the run diverged (with --fail-on-diverge)
PAPER_MODEL_PRESETS = ("default", "paper")  # what replay and identify model
SYNOPSIS_WIDTH = 110  # columns of the usage lines (docs/running.md's synopsis is generated at this width)
_IMPORTED = time.monotonic()

Commands: TypeAlias = "argparse._SubParsersAction[argparse.ArgumentParser]"  # what a verb's `register` adds to


class CliError(Exception):
    """A one-line error for the user; exit code 2."""


def formatter(prog: str) -> argparse.HelpFormatter:
    return argparse.HelpFormatter(prog, width=SYNOPSIS_WIDTH)


class Parser(argparse.ArgumentParser):
    """The command's parsers (every subcommand's too, as the subparsers' parser_class): usage lines
    at SYNOPSIS_WIDTH, and a usage error in one line, as every other error (exit code 2)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**{"formatter_class": formatter, **kwargs})

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def figures_dir(bag: Path) -> Path:
    """Where the figures of a bag go by default: a folder beside it."""
    return bag.parent / f"{bag.name}-figures"


def process_age() -> float:
    """Wall seconds since this process started (from /proc; since the import of this module where
    there is none)."""
    try:
        start_ticks = int(Path("/proc/self/stat").read_text().rsplit(")", 1)[1].split()[19])
        uptime = float(Path("/proc/uptime").read_text().split()[0])
        return uptime - start_ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return time.monotonic() - _IMPORTED


def warn_about_params(config: TwinConfig, command: str) -> None:
    """Print a warning for each key of the params file that no MAARCO node reads."""
    from maarco_bringup_scripts.orchestrator import params_file_warnings

    for warning in params_file_warnings(config):
        print(f"maarco {command}: warning: {warning}", file=sys.stderr)


def scenario_argument(name_or_file: str) -> Scenario:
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


def check_run_options(args: argparse.Namespace) -> None:
    """The checks `run` and `up` share: the params file, the bag folder."""
    if args.params is not None:
        try:
            args.params.read_text()
        except OSError as error:
            raise CliError(f"cannot read parameter file {args.params}: {error.strerror or error}") from None
    if args.bag is not None and args.bag.exists():
        raise CliError(f"{args.bag} exists already; not overwriting it (choose another --bag)")
    if args.view and getattr(args, "headless", False):
        raise CliError("--view serves a run through the nodes (the recorder hosts it); not with --headless yet")


def check_paper_preset(preset: str, command: str) -> None:
    """replay and identify model the paper's vehicle only: CliError for any other preset."""
    if preset not in PAPER_MODEL_PRESETS:
        raise CliError(
            f"--preset {preset}: {command} models the paper's vehicle only (deep, ideal drives), with "
            f"the presets {' or '.join(PAPER_MODEL_PRESETS)}; the real vehicle's water ballast, surface "
            "and screws are not replayed"
        )


def add_twin_arguments(parser: argparse.ArgumentParser, bag_help: str, modes: tuple[str, str]) -> None:
    """The options `run` and `up` share; the first of `modes` is the default."""
    parser.add_argument("--bag", type=Path, help=bag_help)
    parser.add_argument("--storage", choices=("mcap", "sqlite3"), default="mcap")
    parser.add_argument("--mode", choices=modes, default=modes[0])
    preset_help = "paper: z_b = 0; realistic: docs/realism.md (default: the scenario's, else default)"
    parser.add_argument("--preset", choices=PRESETS, help=preset_help)
    parser.add_argument("--params", type=Path, metavar="FILE.yaml", help="--params-file YAML for the nodes")
    parser.add_argument(
        "--sliding-mass",
        action="store_true",
        help="the paper's pitch actuator, in the simulator and the controller (sliding_mass; docs/realism.md)",
    )
    parser.add_argument(
        "--world",
        type=Path,
        metavar="FILE.yaml",
        help="the ground the screws drive on (a world file, docs/terrain.md; --preset realistic)",
    )
    parser.add_argument("--verbose", action="store_true", help="show the nodes' INFO lines too (WARN and ERROR always)")
    add_view_arguments(parser)


def add_view_arguments(parser: argparse.ArgumentParser) -> None:
    """The live view's options (live_view: a Foxglove WebSocket server)."""
    parser.add_argument(
        "--view", action="store_true", help="serve the topics live to Foxglove or Lichtblick (ws://HOST:PORT)"
    )
    parser.add_argument("--view-host", default="127.0.0.1", help="the address the view listens on (127.0.0.1)")
    parser.add_argument("--view-port", type=int, default=8765, help="its port (8765, Foxglove's default)")
    parser.add_argument(
        "--view-read-only", action="store_true", help="refuse what viewers publish (no steering from the viewer)"
    )


def view_options(args: argparse.Namespace) -> ViewOptions | None:
    """The live view the options ask for (None: none), with a warning when it is reachable from
    other machines."""
    if not args.view:
        return None
    if args.view_host not in ("127.0.0.1", "localhost", "::1"):
        can = "sees the twin" if args.view_read_only else "can drive the vehicle (--view-read-only stops that)"
        print(
            f"maarco: warning: the live view listens on {args.view_host}: anyone who can reach it {can}",
            file=sys.stderr,
        )
    return ViewOptions(args.view_host, args.view_port, args.view_read_only)


def add_topic_arguments(parser: argparse.ArgumentParser) -> None:
    """A bag's own topic names, for `replay` and `identify`."""
    parser.add_argument("--odom-topic", help="the odometry (nav_msgs/Odometry) if not NAMESPACE/odom")
    parser.add_argument(
        "--inputs-topic",
        help="the drives' inputs if not NAMESPACE/drive_state or drive_cmd: "
        "a DriveState (applied) or a DriveCommand (commanded), by its type in the bag",
    )
