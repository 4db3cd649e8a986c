"""``python -m tnapf_sim.cli``: the same as the ``tnapf-sim`` command."""

import sys

from tnapf_sim.cli import main

sys.exit(main())
