"""The `maarco` command, a module per verb as ros2cli's verbs are: each registers its parsers next
to its handlers (`register(commands)`), and `main` dispatches.

- `run`: a scenario through the real nodes or headless, recorded, scored, with figures;
- `up`: the twin as a service (`up`), its sim time held or let run (`pause`, `resume`);
- `params`: the built-in scenarios (`scenarios`) and the parameter tables (`params`);
- `twin`: the model against bags (`replay`) and fitted to them (`identify`);
- `sweep`: many closed loops at once;
- `bag`: `record`, `bag info|play|repair`, `plot`.

Exit codes: 0 done, 1 a run failed, 2 a usage error or Ctrl-C, 3 a run diverged under
--fail-on-diverge (`common`).
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import threading
from collections.abc import Callable

from maarco_bringup_scripts.cli import bag, params, run, sweep, twin, up
from maarco_bringup_scripts.cli.common import EXIT_USAGE, CliError, Parser

VERBS = (run, up, params, twin, sweep, bag)  # in the order of `maarco --help`


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(prog="maarco", description="The MAARCO digital twin.")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    for verb in VERBS:
        verb.register(commands)
    return parser


def synopsis() -> str:
    """Every command's usage line, as `maarco COMMAND --help` prints it: the synopsis of
    docs/running.md (test/unit/test_readme.py holds it to this)."""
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
