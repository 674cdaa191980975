"""`maarco record`, `maarco bag info|play|repair`, `maarco plot` and `maarco view`: bags, recorded
from any ROS graph, inspected, played, repaired, drawn and played to Foxglove."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from maarco_bringup_scripts.cli.common import (
    CliError,
    Commands,
    Parser,
    add_view_arguments,
    figures_dir,
    view_options,
)

UNMATCHED_WARNING_S = 3.0  # `maarco record` warns about a topic with no publisher by then [wall s]


def register(commands: Commands) -> None:
    rec = commands.add_parser("record", help="record live topics to a bag until Ctrl-C")
    rec.add_argument("topics", nargs="+", help="TOPIC or TOPIC:pkg/msg/Type")
    rec.add_argument("--bag", type=Path, help="the new bag folder (required but with --view, which can serve alone)")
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
    # The orchestrator's run: the reference published from the start, the simulator resumed once
    # everything matched, the wall time of the first /clock.
    rec.add_argument("--publish-latched", nargs="*", default=[], help=argparse.SUPPRESS)  # TOPIC:TYPE=FILE
    rec.add_argument("--published-readers", type=int, default=1, help=argparse.SUPPRESS)
    rec.add_argument("--resume", metavar="NODE", help=argparse.SUPPRESS)
    rec.add_argument("--started-file", type=Path, help=argparse.SUPPRESS)
    rec.add_argument("--stall-timeout", type=float, help=argparse.SUPPRESS)  # [wall s], with --until-stamp
    rec.add_argument(
        "--until-topics",
        nargs="*",
        metavar="TOPIC[=SECONDS]",
        help="with --until-stamp: only these topics must reach it (or their own last stamp)",
    )
    add_view_arguments(rec)
    rec.add_argument(
        "--view-steer", nargs="*", default=[], metavar="TOPIC:TYPE", help="with --view: topics viewers may publish on"
    )
    rec.set_defaults(handler=_record)

    bag = commands.add_parser("bag", help="inspect bags")
    bag_commands = bag.add_subparsers(dest="bag_command", required=True, parser_class=Parser)
    info = bag_commands.add_parser("info", help="storage, duration, topics with types and counts")
    info.add_argument("bag", type=Path)
    info.set_defaults(handler=_bag_info)
    play = bag_commands.add_parser("play", help="republish a bag with its recorded timing")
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

    fix = bag_commands.add_parser("repair", help="rewrite what a killed recorder left into a complete new bag")
    fix.add_argument("bag", type=Path)
    fix.add_argument("--out", type=Path, help="the new bag (default: <bag>-repaired beside it)")
    fix.set_defaults(handler=_bag_repair)

    plot = commands.add_parser("plot", help="PNG figures of a run (pose, speeds, drives, 3-D path)")
    plot.add_argument("bag", type=Path)
    plot.add_argument("--out", type=Path, help="folder for the figures (default: <bag>-figures beside it)")
    plot.add_argument("--surface-z", type=float, metavar="Z", help="draw the water surface at this z [m] in odom")
    plot.set_defaults(handler=_plot)

    watch = commands.add_parser("view", help="play a bag to Foxglove (the live view's server), until Ctrl-C")
    watch.add_argument("bag", type=Path)
    watch.add_argument("--view-host", default="127.0.0.1", help="the address the view listens on (127.0.0.1)")
    watch.add_argument("--view-port", type=int, default=8765, help="its port (8765, Foxglove's default)")
    watch.add_argument("--speed", type=float, default=1.0, help="playback speed, bag seconds per wall second (1)")
    watch.set_defaults(handler=_view)


def _record(args: argparse.Namespace) -> int:
    from maarco_bringup_scripts.bag_writer import BagExistsError
    from maarco_bringup_scripts.recorder import RecordOptions, record

    if args.bag is None and not args.view:
        raise CliError("the following arguments are required: --bag (or --view)")
    if args.until_stamp is not None and not (math.isfinite(args.until_stamp) and args.until_stamp >= 0.0):
        raise CliError(f"--until-stamp: expected a time of at least 0 s, got {args.until_stamp:g}")
    if args.stall_timeout is not None and not (math.isfinite(args.stall_timeout) and args.stall_timeout > 0.0):
        raise CliError(f"--stall-timeout: expected a positive number of seconds, got {args.stall_timeout:g}")
    topics: dict[str, str | None] = {}
    for item in args.topics:
        topic, _, msgtype = item.partition(":")
        topics[topic] = msgtype or None
    try:
        options = RecordOptions(
            args.bag,
            topics,
            storage=args.storage,
            use_sim_time=args.use_sim_time,
            latched=frozenset(args.latched),
            stamp_from_header=args.stamp_from_header,
            until_stamp_ns=None if args.until_stamp is None else round(args.until_stamp * 1e9),
            until_topics=None if args.until_topics is None else dict(_until(item) for item in args.until_topics),
            ready_when_matched=dict(_publishers(item) for item in args.ready_when_matched),
            ready_file=args.ready_file,
            reached_file=args.reached_file,
            publish_latched=dict(_publication(item) for item in args.publish_latched),
            published_readers=args.published_readers,
            resume=args.resume,
            started_file=args.started_file,
            stall_timeout=args.stall_timeout,
            warn_unmatched_after=None if args.ready_file is not None else UNMATCHED_WARNING_S,
            view=view_options(args),
            steering=dict(item.split(":", 1) for item in args.view_steer),
        )
        return record(options)
    except BagExistsError as error:
        raise CliError(str(error)) from None


def _publication(item: str) -> tuple[str, tuple[str, Path]]:
    """TOPIC:TYPE=FILE of --publish-latched: the topic, its type and the file of its CDR bytes."""
    topic_type, _, file = item.partition("=")
    topic, _, msgtype = topic_type.partition(":")
    if not (topic and msgtype and file):
        raise CliError(f"--publish-latched {item!r}: expected TOPIC:TYPE=FILE")
    if not Path(file).is_file():
        raise CliError(f"--publish-latched {item!r}: no file {file} (the message's serialized bytes)")
    return topic, (msgtype, Path(file))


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
    from maarco_bringup_scripts.player import PlayOptions, play

    try:
        options = PlayOptions(
            args.bag,
            args.rate,
            args.topics or None,
            args.clock,
            args.loop,
            args.start_offset,
            args.wait_for_subscribers,
        )
        return play(options)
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


def _view(args: argparse.Namespace) -> int:
    from maarco_bringup_scripts.bag_reader import BagError
    from maarco_bringup_scripts.bag_view import view
    from maarco_bringup_scripts.live_view import ViewOptions

    if not args.speed > 0.0:
        raise CliError(f"--speed must be > 0, got {args.speed}")

    def ready(port: int) -> None:
        print(f"maarco view: {args.bag} on ws://{args.view_host}:{port} (Ctrl-C to stop)", flush=True)

    try:
        return view(args.bag, ViewOptions(args.view_host, args.view_port, read_only=True), args.speed, ready)
    except BagError as error:
        raise CliError(str(error)) from None


def _plot(args: argparse.Namespace) -> int:
    from maarco_bringup_scripts.bag_reader import BagError
    from maarco_bringup_scripts.plot import plot_bag

    try:
        for path in plot_bag(args.bag, args.out or figures_dir(args.bag), surface_z=args.surface_z):
            print(path)
    except BagError as error:
        raise CliError(str(error)) from None
    return 0
