"""Why TNAPF's local search leaves a switching area only at a cell nearer the goal than its entry.

    python scripts/measure_exit_rule.py [--maps 300] [--local-search chain|open_list]

Figure 8 of the paper switches back to the potential field "when leaving the green area". Taken
literally (leave at the first cell outside every switching area), the walk can go round in
circles: the attraction step leads back into the area, the search leads out again. This script
runs TNAPF on Table 1 maps with both exit rules and counts the maps on which each hits the
planner's iteration bound (the bound the planner sets itself, cells x (36 cells + 1)), and the
largest iteration count where it does not.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from tnapf_sim.experiments.table1 import Table1Config, make_map
from tnapf_sim.planning import PlanStatus
from tnapf_sim.planning.planners import tnapf_search


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--maps", type=int, default=300, help="maps per obstacle ratio")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--local-search", default="chain", choices=("chain", "open_list"))
    args = ap.parse_args()
    cfg = Table1Config(maps=args.maps, seed=args.seed)
    print(f"{args.maps} Table 1 maps per ratio (seed {args.seed}), local search {args.local_search}")
    for ri, ratio in enumerate(cfg.ratios):
        counts = {}
        for nearer in (True, False):
            bound_hits, most = 0, 0
            for mi in range(args.maps):
                grid, start, goal, _ = make_map(cfg, ri, mi)
                blocked = np.ascontiguousarray(grid.occupied, dtype=np.uint8)
                r = tnapf_search(
                    blocked, start, goal, grid.resolution, local_search=args.local_search, exit_nearer=nearer
                )
                if r.status == PlanStatus.ITERATION_BOUND:
                    bound_hits += 1
                else:
                    most = max(most, r.details["iterations"])
            counts[nearer] = (bound_hits, most)
        (a, most_a), (b, most_b) = counts[True], counts[False]
        print(
            f"  ratio {ratio:.2f}: 'nearer' rule {a} / {args.maps} maps hit the bound (at most {most_a} "
            f"iterations otherwise); 'first cell outside' {b} / {args.maps} (at most {most_b} otherwise)"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
