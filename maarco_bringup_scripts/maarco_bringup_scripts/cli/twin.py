"""`maarco replay` and `maarco identify`: the model against bags, open loop, and its coefficients
fitted to them (docs/identification.md)."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from maarco_bringup_scripts.cli.common import CliError, Commands, add_topic_arguments, check_paper_preset
from maarco_sim.model.params import PRESETS


def register(commands: Commands) -> None:
    replay = commands.add_parser(
        "replay",
        help="a bag's recorded inputs through the model, open loop, against its state",
    )
    replay.add_argument("source", type=Path, metavar="BAG")
    replay.add_argument("--params", type=Path, help="--params-file YAML: the model's parameters (its sim_node keys)")
    replay.add_argument("--preset", choices=PRESETS, default="default", help="the paper's model: default or paper")
    replay.add_argument("--bag", type=Path, help="also write a bag with the recorded and the replayed odometry")
    replay.add_argument("--summary", type=Path, help="also write the divergence as JSON here")
    replay.add_argument("--threshold", type=float, default=0.05, help="position divergence reported [m] (0.05)")
    add_topic_arguments(replay)
    replay.add_argument("--namespace", default="/maarco", help="of the bag's odom and drive_state (/maarco)")
    replay.add_argument("--no-plots", action="store_true", help="skip the figure")
    replay.set_defaults(handler=_replay)

    ident = commands.add_parser("identify", help="fit the model's coefficients to bags; writes a params file")
    ident.add_argument("bags", type=Path, nargs="+", metavar="BAG")
    ident.add_argument(
        "--fit",
        nargs="+",
        required=True,
        metavar="NAMES",
        help="what to estimate, e.g. X_uu,Z_ww,N_rr,z_b: any derived coefficient (maarco-model), z_b, "
        "thrust_gain_left/right, ballast_gain_left/right",
    )
    ident.add_argument("--out", type=Path, required=True, metavar="FILE.yaml", help="the params file to write")
    ident.add_argument("--params", type=Path, help="--params-file YAML: the starting model (its sim_node keys)")
    ident.add_argument("--preset", choices=PRESETS, default="default", help="the paper's model: default or paper")
    ident.add_argument(
        "--source",
        choices=("odom", "sensors"),
        default="odom",
        help="odom: the odometry (the twin's ground truth); sensors: IMU, depth and DVL",
    )
    ident.add_argument("--window", type=float, default=5.0, help="output-error windows [s] (5)")
    ident.add_argument("--equation-error-only", action="store_true", help="stop after the first (linear) estimate")
    ident.add_argument(
        "--add-noise",
        type=int,
        metavar="SEED",
        help="add the twin's sensor noise to each channel first (to test a fit on noisy data)",
    )
    ident.add_argument("--summary", type=Path, help="also write the estimates and statistics as JSON here")
    add_topic_arguments(ident)
    ident.add_argument("--namespace", default="/maarco", help="of the bag's topics (/maarco)")
    ident.set_defaults(handler=_identify)


def _replay(args: argparse.Namespace) -> int:
    from maarco_bringup_scripts.bag_reader import BagError, topic_remap
    from maarco_bringup_scripts.replay import format_summary, plot, replay_bag, summary, write_bag
    from maarco_sim.model import ParameterError
    from maarco_twin.replay import ReplayError

    check_paper_preset(args.preset, "replay")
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


def _identify(args: argparse.Namespace) -> int:
    from maarco_bringup_scripts.bag_reader import BagError
    from maarco_bringup_scripts.identify import dump_summary, format_result, run_identify, summary, write_params
    from maarco_bringup_scripts.replay import sim_config
    from maarco_ros.parameter_table import node_values, read_sections
    from maarco_sim.model import ParameterError
    from maarco_twin.identification import IdentificationError, Settings, check_names

    check_paper_preset(args.preset, "identify")
    fit = [name for item in args.fit for name in item.split(",") if name]
    try:
        check_names(fit)
        base = sim_config(args.preset, args.params)
        settings = Settings(window=args.window, equation_error_only=args.equation_error_only)
        started = time.monotonic()
        result = run_identify(
            args.bags,
            fit,
            base,
            args.source,
            args.namespace,
            settings,
            args.add_noise,
            args.odom_topic,
            args.inputs_topic,
        )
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
