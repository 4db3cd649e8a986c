"""``python -m tnapf_sim.run``: the same as ``tnapf-sim run`` (tnapf_sim.cli.run)."""

import sys

from tnapf_sim.cli.run import main

if __name__ == "__main__":
    sys.exit(main())
