"""The localisers side by side: every shipped world, seeds x the Table 3 planners, each localiser.

    python scripts/bench_localization.py                      # 20 seeds x 5 worlds x 3 planners
    python scripts/bench_localization.py --seeds 3 --planners tnapf --worlds corridor maze

Each (world, seed) is mapped once by gmapping-lite, as a navigation run maps it; every planner's
path is then driven on that map once per localiser, with the same seed, so the localisers see the
same map, the same path and the same sensor and wheel noise. Prints per world and localiser the
worst final position error (the robot's true stop against the goal), the mean and the worst of
the drives' mean localisation error along the drive (estimate against truth, every control step),
how many drives reached the goal, and the wall time of the drives against the scan matcher's in
the same run (a ratio: timings on a shared machine are noisy). ``--json`` writes every drive's
figures.

The floors asked of the default localiser: worst final position error at most 3 cm and mean
localisation error at most 2 cm, over 20 seeds, every world and planner.

``--reference`` adds two rows per world that say where the scan matcher's error comes from: the
same drives (the same built map for the costmap and the planner, the same noise) with the scan
matcher localising on the world's ground truth instead of the built map, rasterised on the
map's own cells (``scan_matcher_truth``: what is left is the matcher's and the cells' share) and
on cells a fifth of the size (``scan_matcher_truth_fine``: nearly the matcher's alone).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections import defaultdict

import numpy as np

from tnapf_sim.cli.mapping_args import add_param_argument, parse_param
from tnapf_sim.config_tree import build
from tnapf_sim.experiments.navigation import run_world
from tnapf_sim.experiments.table3 import DEFAULT_PLANNERS
from tnapf_sim.grid.occupancy import OccupancyGrid
from tnapf_sim.localization.map_matcher import MapLocalizer, MatcherConfig
from tnapf_sim.nav.config import LOCALIZERS, NavConfig
from tnapf_sim.nav.mapping_run import run_mapping
from tnapf_sim.slam.config import PUBLISHED_MAPS, GmappingConfig
from tnapf_sim.world import load_world, resolve_world
from tnapf_sim.world.raster import rasterize_like

WORLDS = ("corridor", "office", "u_trap", "warehouse", "maze")
FINAL_FLOOR_M = 0.03
MEAN_FLOOR_M = 0.02


#: The reference localisers (--reference): the scan matcher on ground truth, on cells this many
#: times finer than the built map's.
REFERENCES = {"scan_matcher_truth": 1, "scan_matcher_truth_fine": 5}


def _on_truth(world, split: int):
    """A localiser factory: the scan matcher on ``world``'s ground truth, ``split`` x finer cells."""

    def factory(grid: OccupancyGrid, config: NavConfig, seed: int) -> MapLocalizer:
        h, w = grid.cells.shape
        template = OccupancyGrid(
            np.zeros((h * split, w * split), np.uint8), grid.resolution / split, grid.origin
        )
        return MapLocalizer(rasterize_like(world, template), config.matcher)

    return factory


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=20, help="seeds 0 .. N-1 (default 20)")
    ap.add_argument("--first-seed", type=int, default=0, help="start the seeds here (default 0)")
    ap.add_argument("--worlds", nargs="+", default=list(WORLDS))
    ap.add_argument("--planners", nargs="+", default=list(DEFAULT_PLANNERS))
    ap.add_argument("--localizers", nargs="+", default=["scan_matcher", "amcl"])
    ap.add_argument("--json", help="write every drive's figures here")
    ap.add_argument(
        "--reference",
        action="store_true",
        help="also drive with the scan matcher on ground truth (the map's cells and cells 5x finer)",
    )
    ap.add_argument(
        "--published-map",
        choices=PUBLISHED_MAPS,
        default=GmappingConfig.published_map,
        help=f"the map gmapping-lite publishes for the drives (default: {GmappingConfig.published_map})",
    )
    add_param_argument(ap, "a gmapping parameter of the mapping runs, e.g. --param particle_map=hits")
    ap.add_argument(
        "--matcher",
        type=parse_param,
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a scan matcher parameter of the drives (navigation.matcher), e.g. --matcher surface_split=1",
    )
    args = ap.parse_args(argv)
    try:
        slam = GmappingConfig(published_map=args.published_map).with_overrides(dict(args.param))
    except ValueError as exc:
        ap.error(f"--param: {exc}")
    try:
        matcher = build(MatcherConfig, dict(args.matcher), "matcher")
    except ValueError as exc:
        ap.error(f"--matcher: {exc}")
    if args.reference:
        args.localizers += list(REFERENCES)
    for name in args.localizers:
        if name not in REFERENCES:
            LOCALIZERS.get(name)  # an unknown name ends here, before the first mapping run
    drives = []
    for world_name in args.worlds:
        world = load_world(resolve_world(world_name))
        if args.reference:  # the reference localisers localise on this world's ground truth
            for name, split in REFERENCES.items():
                LOCALIZERS.register(name, _on_truth(world, split))
        for seed in range(args.first_seed, args.first_seed + args.seeds):
            grid = run_mapping(world, seed=seed, slam_config=slam).grid
            for localizer in args.localizers:
                start = time.perf_counter()
                run = run_world(
                    world, args.planners, seed=seed, grid=grid, map_source="gmapping-lite",
                    config=NavConfig(localizer=localizer, matcher=matcher),
                )  # fmt: skip
                wall = time.perf_counter() - start
                for planner, outcome in run.drives.items():
                    row = {
                        "world": world_name, "seed": seed, "localizer": localizer, "planner": planner,
                        "reached_goal": outcome.reached_goal, "status": str(outcome.status),
                        "final_position_error_m": outcome.final_position_error_m,
                        "mean_localization_error_m": outcome.mean_localization_error_m,
                        "max_localization_error_m": outcome.max_localization_error_m,
                        "wall_s": wall / max(1, len(run.drives)),
                    }  # fmt: skip
                    drives.append(row)
                    print(
                        f"{world_name} seed {seed} {localizer} {planner}: final "
                        f"{row['final_position_error_m']:.3f} m, mean loc "
                        f"{row['mean_localization_error_m']:.3f} m, "
                        f"{'reached' if row['reached_goal'] else 'NOT reached: ' + row['status']}",
                        file=sys.stderr,
                        flush=True,
                    )
    if args.json:
        with open(args.json, "w") as f:
            json.dump(drives, f, indent=1)
    print(table(drives, args))
    return 0


def table(drives: list[dict], args) -> str:
    groups = defaultdict(list)
    for d in drives:
        groups[(d["world"], d["localizer"])].append(d)
    base_wall = {w: sum(d["wall_s"] for d in groups.get((w, "scan_matcher"), [])) for w in args.worlds}
    lines = [
        f"{args.seeds} seeds x planners {', '.join(args.planners)}; floors: final <= {FINAL_FLOOR_M} m, "
        f"mean <= {MEAN_FLOOR_M} m"
        + "".join(
            f"; {flag} {k}={v}"
            for flag, pairs in (("--param", args.param), ("--matcher", args.matcher))
            for k, v in pairs
        ),
        f"{'world':<10} {'localizer':<23} {'drives':>6} {'reached':>7} {'worst final m':>13} "
        f"{'mean loc m':>10} {'worst mean m':>12} {'wall x':>7}",
    ]
    for (world, localizer), rows in groups.items():
        wall = sum(d["wall_s"] for d in rows)
        ratio = f"{wall / base_wall[world]:.2f}" if base_wall.get(world) else "-"
        mean = sum(d["mean_localization_error_m"] for d in rows) / len(rows)
        lines.append(
            f"{world:<10} {localizer:<23} {len(rows):>6} {sum(d['reached_goal'] for d in rows):>7} "
            f"{max(d['final_position_error_m'] for d in rows):>13.3f} {mean:>10.3f} "
            f"{max(d['mean_localization_error_m'] for d in rows):>12.3f} {ratio:>7}"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
