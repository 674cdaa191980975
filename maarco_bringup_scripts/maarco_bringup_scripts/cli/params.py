"""`maarco scenarios` and `maarco params`: what the twin knows, the built-in scenarios and the
nodes' parameter tables."""

from __future__ import annotations

import argparse

from maarco_bringup_scripts.cli.common import CliError, Commands
from maarco_twin.scenarios import builtin_scenarios


def register(commands: Commands) -> None:
    scenarios = commands.add_parser("scenarios", help="list the scenarios")
    scenarios.set_defaults(handler=_scenarios)

    params = commands.add_parser("params", help="the nodes' parameter tables (Markdown), or a node's params file")
    params.add_argument("--yaml", metavar="NODE", help="print NODE's params file (sim_node, controller_node)")
    params.add_argument("--markdown", action="store_true", help="the tables as Markdown (the default)")
    params.set_defaults(handler=_params)


def _scenarios(_args: argparse.Namespace) -> int:
    for scenario in builtin_scenarios().values():
        preset = f" [{scenario.preset}]" if scenario.preset else ""
        print(f"{scenario.name:<18}{scenario.duration:>5.0f} s  {scenario.description}{preset}")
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
