"""``python -m tnapf_sim.table1``: the same as ``tnapf-sim table1`` (tnapf_sim.cli.table1)."""

import sys

from tnapf_sim.cli.table1 import main

if __name__ == "__main__":
    sys.exit(main())
