"""`maarco sweep`: many closed loops at once, local or on Dask (docs/sweeps.md)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from maarco_bringup_scripts.cli.common import CliError, Commands
from maarco_twin.scenarios import get_scenario


def register(commands: Commands) -> None:
    sweep = commands.add_parser(
        "sweep",
        help="many runs at once: a grid or Monte Carlo over parameters, gains, scenarios",
    )
    sweep.add_argument("spec", type=Path, metavar="SPEC.yaml", help="the sweep (docs/sweeps.md)")
    sweep.add_argument("--out", type=Path, required=True, metavar="DIR", help="results here; a rerun resumes")
    sweep.add_argument("--workers", type=int, help="local worker processes (default: every core)")
    sweep.add_argument("--scheduler", metavar="ADDRESS", help="a Dask distributed scheduler, tcp://HOST:8786")
    sweep.add_argument(
        "--connect-timeout",
        type=float,
        default=10.0,
        metavar="SECONDS",
        help="how long to wait for the Dask scheduler (10)",
    )
    sweep.add_argument("--bags", type=int, default=0, metavar="WORST_K", help="re-run the K worst runs as bags")
    sweep.add_argument("--no-plots", action="store_true", help="skip the figures")
    sweep.set_defaults(handler=_sweep)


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
        result = run_sweep(
            spec, args.out, workers=args.workers, scheduler=args.scheduler, connect_timeout=args.connect_timeout
        )
    except (SweepError, SweepSpecError) as error:
        raise CliError(str(error)) from None
    except KeyboardInterrupt:
        raise CliError(
            f"interrupted (Ctrl-C); the finished chunks are in {args.out / 'chunks'}: "
            "run the same command again to resume"
        ) from None
    rows = result.rows
    report = json.loads((args.out / "summary.json").read_text())
    sim_seconds = sum(get_scenario(str(row["scenario"])).duration for row in result.computed)
    read_back = len(rows) - len(result.computed)
    speed = f"{sim_seconds / max(result.compute_s, 1e-9):.0f} vehicle-sim-s per s" if result.computed else "none"
    resumed = f"; {read_back} read back from {args.out}" if read_back else ""
    print(
        f"sweep {spec.name}: {len(rows)} runs; {len(result.computed)} computed in {result.compute_s:.1f} s "
        f"({speed}){resumed}"
    )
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
