"""Regenerate the golden metrics of the headless Table 3 regression (tests/nav/test_table3_golden.py).

    python scripts/regen_golden.py

Run it only on purpose: when a change is meant to move the corridor figures (a new controller
default, a mapping fix). Review the diff of tests/golden/corridor_seed0.json like code, and say in
the commit message why the figures moved.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from tnapf_sim.atomic import write_files
from tnapf_sim.experiments.navigation import run_world
from tnapf_sim.experiments.table3 import without_wall_clock
from tnapf_sim.world import load_world, resolve_world

GOLDEN = Path(__file__).resolve().parent.parent / "tests" / "golden" / "corridor_seed0.json"


def main(argv: list[str] | None = None) -> int:
    # no options, but --help must describe and not rewrite the golden file
    argparse.ArgumentParser(prog="regen_golden.py", description=__doc__.splitlines()[0]).parse_args(argv)
    run = run_world(load_world(resolve_world("corridor")), seed=0)
    # wall-clock figures are left out: they measure the machine, not the code
    metrics = without_wall_clock(json.loads(json.dumps(run.table)))
    write_files({GOLDEN: json.dumps(metrics, indent=2, sort_keys=True) + "\n"})
    print(f"wrote {GOLDEN}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
