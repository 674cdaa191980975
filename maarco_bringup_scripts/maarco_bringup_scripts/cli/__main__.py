"""`python -m maarco_bringup_scripts.cli ...`: the `maarco` command (how the orchestrator starts its recorder)."""

import sys

from maarco_bringup_scripts.cli import main

sys.exit(main())
