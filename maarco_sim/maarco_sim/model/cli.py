"""`maarco-model`: print the derived coefficient table of a parameter set."""

from __future__ import annotations

import argparse
import sys

from maarco_sim.model.dynamics import VehicleModel
from maarco_sim.model.params import PRESETS, ParameterError, VehicleParams


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--preset", default="default", choices=sorted(PRESETS))
    parser.add_argument("--params", help="a --params-file YAML (flat keys under ros__parameters)")
    args = parser.parse_args(argv)
    try:
        params = VehicleParams.from_yaml(args.params, "sim_node") if args.params else VehicleParams.preset(args.preset)
    except ParameterError as error:
        print(f"maarco-model: error: {error}", file=sys.stderr)
        return 2
    print(VehicleModel(params))
    return 0


if __name__ == "__main__":
    sys.exit(main())
