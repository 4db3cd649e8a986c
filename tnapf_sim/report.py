"""``python -m tnapf_sim.report``: the same as ``tnapf-sim report`` (tnapf_sim.cli.report)."""

import sys

from tnapf_sim.cli.report import main

if __name__ == "__main__":
    sys.exit(main())
