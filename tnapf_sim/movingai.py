"""``python -m tnapf_sim.movingai``: the same as ``tnapf-sim movingai`` (tnapf_sim.cli.movingai)."""

import sys

from tnapf_sim.cli.movingai import main

if __name__ == "__main__":
    sys.exit(main())
