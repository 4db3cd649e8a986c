"""``python -m tnapf_sim.mapping``: the same as ``tnapf-sim mapping`` (tnapf_sim.cli.mapping)."""

import sys

from tnapf_sim.cli.mapping import main

if __name__ == "__main__":
    sys.exit(main())
