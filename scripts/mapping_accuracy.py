"""How far off gmapping-lite's maps are on generated worlds it was not tuned on.

    python scripts/mapping_accuracy.py [--families rooms,clutter,barn] [--seeds 40000-40299]
                                       [--mapping-seed 0] [--workers 2] [--out rows.json]

Each world of each family (default parameters) is mapped once, as a run maps it before planning
(the mapping drive from start to goal, ``tnapf_sim.nav.mapping_run.run_mapping``). Prints, per
family, the distribution over its worlds (median, 90th and 99th percentile, worst, and the
worst world's name) of the filter's position error at its last update, at most one update's
travel (0.5 m) before the goal, so about what the map is off by there, and of its trajectory
error (ATE). The filter was tuned on the shipped worlds; generated worlds of fresh seeds
(the default starts far above the ones the tests draw from, 0-9999) measure it on worlds it has
not seen. A world that cannot be mapped is listed with its error and left out of the figures.
"""

from __future__ import annotations

import argparse
import json
import sys
from multiprocessing import Pool
from pathlib import Path

import numpy as np

from tnapf_sim.atomic import write_files
from tnapf_sim.cli.common import positive_int
from tnapf_sim.cli.mapping_args import add_param_argument
from tnapf_sim.slam import GmappingConfig
from tnapf_sim.world.generate import FAMILIES, parse_seeds


def seed_number(text: str) -> int:
    """A seed: a whole number from 0 (argparse's type)."""
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a whole number from 0, got {text!r}")
    return value


def map_one(task: tuple[str, int, dict]) -> dict:
    from tnapf_sim.nav.mapping_run import run_mapping
    from tnapf_sim.world import load_world, resolve_world

    name, seed, params = task
    try:
        config = GmappingConfig().with_overrides(params)
        result = run_mapping(load_world(resolve_world(name)), seed=seed, slam_config=config)
    except Exception as exc:  # one world's failure is a finding, not the end of the study
        return {"world": name, "error": f"{type(exc).__name__}: {exc}"}
    q = result.quality
    return {
        "world": name, "final_error_m": q["final_error_m"], "ate_m": q["ate_m"], "finished": result.finished,
    }  # fmt: skip


def summary(rows: list[dict], key: str) -> str:
    values = np.array([r[key] for r in rows])
    worst = rows[int(np.argmax(values))]["world"]
    p50, p90, p99 = np.percentile(values, [50, 90, 99])
    return f"{100 * p50:.1f} / {100 * p90:.1f} / {100 * p99:.1f} / {100 * values.max():.1f} cm ({worst})"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--families", default="rooms,clutter,barn", help="comma-separated (default: %(default)s)")
    ap.add_argument("--seeds", default="40000-40299", help="N-M or N,M,... (default: %(default)s)")
    ap.add_argument("--mapping-seed", type=seed_number, default=0, help="the run's seed (default: 0)")
    ap.add_argument("--workers", type=positive_int, default=2, help="processes (default: %(default)s)")
    ap.add_argument("--out", type=Path, help="also write every world's row to this JSON file")
    add_param_argument(ap, "a gmapping parameter, e.g. --param sigma=0.05 (repeatable)")
    args = ap.parse_args(argv)
    params = dict(args.param)
    try:
        GmappingConfig().with_overrides(params)
    except ValueError as exc:
        raise SystemExit(f"--param: {exc}") from None
    families = list(dict.fromkeys(f.strip() for f in args.families.split(",") if f.strip()))
    unknown = [f for f in families if f not in FAMILIES]
    if unknown or not families:
        raise SystemExit(
            f"--families: unknown {', '.join(unknown) or '(none given)'}; known: {', '.join(FAMILIES)}"
        )
    try:
        seeds = parse_seeds(args.seeds)
    except ValueError as exc:
        raise SystemExit(f"--seeds: {exc}") from None
    if args.out is not None and not args.out.parent.is_dir():
        raise SystemExit(f"--out {args.out}: no folder {args.out.parent} to write it in")
    tasks = [(f"{family}:{seed}", args.mapping_seed, params) for family in families for seed in seeds]
    with Pool(args.workers) as pool:
        rows = pool.map(map_one, tasks, chunksize=4)
    print(f"mapping's error, {len(seeds)} worlds per family: median / p90 / p99 / worst (worst world)")
    for family in families:
        own = [r for r in rows if r["world"].split(":")[0] == family]
        for r in own:
            if "error" in r:
                print(f"  {family:8s} {r['world']} not mapped: {r['error']}")
        mine = [r for r in own if "error" not in r]
        if not mine:
            continue
        print(f"  {family:8s} final pose: {summary(mine, 'final_error_m')}")
        print(f"  {'':8s} trajectory (ATE): {summary(mine, 'ate_m')}")
        unfinished = [r["world"] for r in mine if not r["finished"]]
        if unfinished:
            print(f"  {'':8s} route not finished: {', '.join(unfinished)}")
    if args.out is not None:
        write_files({args.out: json.dumps(rows, indent=1)})
    return 0


if __name__ == "__main__":
    sys.exit(main())
