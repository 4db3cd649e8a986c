"""TNAPF's path on a built map against its region parameters, beside the A*s and the optimum.

    python scripts/sweep_tnapf.py [--world corridor] [--seeds 3] [--radii 1-8] [--margins 0-2]
                                  [--heuristic manhattan] [--local-search chain]

Each seed maps the world once with gmapping-lite and builds the cost grid exactly as
`python -m tnapf_sim.run` does; then global_planner, the 8-neighbour A* (Manhattan), the optimal A*
(octile) and TNAPF for whole regions (the default) and every region_radius window x switch_margin
plan from the world's start to its goal. Lengths are of the raw paths, in cm, averaged over the
seeds. Planning only: nothing is driven.
"""

from __future__ import annotations

import argparse
import statistics
import sys

from tnapf_sim.errors import TnapfError
from tnapf_sim.grid.costmap_2d import Costmap2D
from tnapf_sim.nav.config import NavConfig
from tnapf_sim.nav.mapping_run import run_mapping
from tnapf_sim.planning import plan
from tnapf_sim.sim import SimConfig
from tnapf_sim.world import load_world, resolve_world


def int_range(text: str) -> list[int]:
    """'1-8' or '1,3,5' as a list of non-negative integers."""
    try:
        if "-" in text:
            lo, hi = (int(v) for v in text.split("-", 1))
            values = list(range(lo, hi + 1))
        else:
            values = [int(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a range like 1-8 or a list like 1,3,5, got {text!r}"
        ) from None
    if not values or min(values) < 0:
        raise argparse.ArgumentTypeError(f"expected non-negative integers, got {text!r}")
    return values


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--world", default="corridor")
    ap.add_argument("--seeds", type=int, default=3, help="seeds 0..N-1, one mapping run each")
    ap.add_argument("--radii", type=int_range, default=int_range("1-8"), help="region_radius values")
    ap.add_argument("--margins", type=int_range, default=int_range("0-2"), help="switch_margin values")
    ap.add_argument("--heuristic", default="manhattan", help="TNAPF's H (the paper's: manhattan)")
    ap.add_argument(
        "--local-search", default="chain", help="TNAPF's local search: chain (default) or open_list"
    )
    args = ap.parse_args()
    if args.seeds < 1:
        print(f"sweep_tnapf: error: --seeds must be at least 1, got {args.seeds}", file=sys.stderr)
        return 2
    try:
        world = load_world(resolve_world(args.world))
        nav = NavConfig()
        problems = []
        for seed in range(args.seeds):
            grid = run_mapping(world, seed=seed).grid
            costmap = Costmap2D(grid, SimConfig().robot.footprint, nav.costmap).cost_grid()
            start = costmap.grid.world_to_cell(world.start.x, world.start.y)
            goal = costmap.grid.world_to_cell(world.goal.x, world.goal.y)
            problems.append((costmap, start, goal))

        def mean_cm(planner: str, **options) -> tuple[float, float]:
            runs = [plan(c, s, g, planner=planner, **options) for c, s, g in problems]
            if not all(r.success for r in runs):
                return float("nan"), float("nan")
            return (
                statistics.fmean(r.length_m * 100 for r in runs),
                statistics.fmean(r.nodes_searched for r in runs),
            )

        astar, astar_nodes = mean_cm("astar")
        optimum, _ = mean_cm("astar", heuristic="octile")
        ros, ros_nodes = mean_cm("global_planner")
        print(
            f"{world.name}: {args.seeds} seed(s), planning grid {nav.costmap.resolution} m, "
            f"inscribed radius {costmap.inscribed_radius} m"
        )
        print(f"  optimum (octile A*)     {optimum:8.1f} cm")
        print(f"  global_planner (Table 3) {ros:7.1f} cm  {ros_nodes:6.1f} nodes searched")
        print(f"  A* (Manhattan, Table 1) {astar:8.1f} cm  {astar_nodes:6.1f} nodes searched")
        print(
            f"  TNAPF ({args.heuristic} H, {args.local_search}): path length in cm (nodes searched) "
            "by switch_margin"
        )
        print("  region_radius " + "".join(f"{'margin ' + str(m):>20}" for m in args.margins))
        for radius in [None, *args.radii]:
            cells = []
            for margin in args.margins:
                length, nodes = mean_cm(
                    "tnapf",
                    heuristic=args.heuristic,
                    region_radius=radius,
                    switch_margin=margin,
                    local_search=args.local_search,
                )
                cells.append(f"{length:10.1f} ({nodes:5.1f})")
            label = "whole" if radius is None else str(radius)
            print(f"  {label:>13} " + "".join(f"{c:>20}" for c in cells))
    except (TnapfError, ValueError) as exc:
        print(f"sweep_tnapf: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
