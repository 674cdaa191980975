"""`maarco up`, `pause`, `resume`: the twin as a service for your own ROS stack, and its sim time held or let run."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from maarco_bringup_scripts.cli.common import (
    EXIT_FAILED,
    CliError,
    Commands,
    add_twin_arguments,
    check_run_options,
    view_options,
    warn_about_params,
)


def register(commands: Commands) -> None:
    service = commands.add_parser("up", help="the twin as a service for other ROS programs, until Ctrl-C")
    add_twin_arguments(service, "also record everything to this new bag", ("realtime", "lockstep"))
    service.set_defaults(handler=_up)

    for name, what in (("pause", "hold sim time"), ("resume", "let sim time run again")):
        control = commands.add_parser(name, help=f"{what}: set the simulator's `paused` parameter (a running twin)")
        control.add_argument("--node", default="/maarco/sim_node", help="the simulator node (default /maarco/sim_node)")
        control.add_argument("--timeout", type=float, default=10.0, help="wait this long for it [s]")
        control.set_defaults(handler=_pause)


def _up(args: argparse.Namespace) -> int:
    from maarco_bringup_scripts.orchestrator import TwinConfig, sim_config, up
    from maarco_bringup_scripts.processes import RunError
    from maarco_sim.model import ParameterError

    args.preset = args.preset or "default"
    check_run_options(args)
    config = TwinConfig(
        args.bag,
        None,
        args.storage,
        args.mode,
        args.preset,
        args.params,
        args.verbose,
        args.sliding_mass,
        view_options(args),
        args.world,
    )
    try:
        warn_about_params(config, "up")
        sim_config(config)  # a bad value or world file: a usage error before anything starts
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
    from maarco_bringup_scripts.pausing import set_paused
    from maarco_bringup_scripts.processes import RunError

    paused = args.command == "pause"
    try:
        set_paused(args.node, paused, args.timeout)
    except RunError as error:
        raise CliError(str(error)) from None
    print(f"{args.node}: {'paused (sim time held)' if paused else 'resumed'}")
    return 0
