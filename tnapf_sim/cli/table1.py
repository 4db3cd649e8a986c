"""``tnapf-sim table1`` (also ``python -m tnapf_sim.table1``): the paper's Table 1, reproduced."""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

from tnapf_sim.cli.common import (
    Progress,
    add_out,
    as_flags,
    check_out,
    guarded,
    parser,
    planner_names,
    worker_count,
    write_outputs,
)
from tnapf_sim.errors import TnapfError


def _ratios(text: str | tuple) -> tuple[float, ...]:
    try:
        return tuple(float(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from None


def _tnapf_option(text: str) -> tuple[str, object]:
    from tnapf_sim.planning import parse_option

    try:
        return parse_option(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


DESCRIPTION = """\
The paper's Table 1: A* with the paper's Manhattan heuristic, optimal A* (octile), ROS
global_planner and TNAPF on random 20 x 20 maps at obstacle ratios 0.15 / 0.25 / 0.35, start and
goal in opposite corners. Prints means with 95 % intervals, the paired optimisation effects and the
paper's rows beside ours. Writes OUT/table1.json, OUT/table1.csv, OUT/figure10_ratio*.png and
OUT/figure11_effects.png, all or nothing. Maps are drawn from [seed, ratio index, map index], so
the worker count does not change them.

Exit status: 0 on success, 2 for bad input, 130 when interrupted."""

PRODUCES = ("table1.json", "table1.csv", "figure10_ratio*.png", "figure11_effects.png")


def build_parser(prog: str = "python -m tnapf_sim.table1") -> argparse.ArgumentParser:
    from tnapf_sim.grid.random_maps import GENERATORS

    ap = parser(prog, DESCRIPTION)
    ap.add_argument("--maps", type=int, default=100, help="maps per obstacle ratio")
    ap.add_argument("--seed", type=int, default=0, help="seed of the map draws")
    add_out(ap, "out/table1")
    ap.add_argument("--size", type=int, default=20, help="map edge in cells")
    ap.add_argument(
        "--ratios", type=_ratios, default="0.15,0.25,0.35", help="comma-separated obstacle ratios"
    )
    ap.add_argument("--generator", default="clustered", choices=GENERATORS, help="how obstacles are placed")
    ap.add_argument(
        "--blob-size", type=float, default=8.0, help="mean obstacle blob size in cells (clustered)"
    )
    ap.add_argument(
        "--repeats", type=int, default=5, help="timed calls per planner and map (the median is kept)"
    )
    ap.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1), help="worker processes")
    ap.add_argument(
        "--planners",
        type=planner_names,
        default=(),
        help="more registered planners to run beside the four of every Table 1, with their defaults, "
        "e.g. jps,theta_star,lazy_theta_star,apf",
    )
    ap.add_argument(
        "--planner-option",
        type=_tnapf_planner_option,
        action="append",
        default=[],
        dest="tnapf_option",
        metavar="tnapf.NAME=VALUE",
        help="override one TNAPF option, e.g. tnapf.heuristic=octile (repeatable; the A* baselines stay)",
    )
    ap.add_argument(
        "--tnapf-option", type=_tnapf_option, action="append", dest="tnapf_option", metavar="NAME=VALUE",
        help="the same, without the planner's name",
    )  # fmt: skip
    return ap


def _tnapf_planner_option(text: str) -> tuple[str, object]:
    planner, dot, rest = text.partition(".")
    if not dot or planner.strip() != "tnapf":
        raise argparse.ArgumentTypeError(
            f"expected tnapf.NAME=VALUE (table1 varies TNAPF only), got {text!r}"
        )
    return _tnapf_option(rest)


def _figures(cfg, summary: dict, out: Path) -> dict[Path, bytes]:
    """Figure 10 analogue for the first map of each ratio, and the Figure 11 analogue."""
    from tnapf_sim.experiments.table1 import figure10_results
    from tnapf_sim.viz.figures import optimization_effects, search_comparison

    files = {out / "figure11_effects.png": optimization_effects(summary)}
    for i, ratio in enumerate(cfg.ratios):
        grid, start, goal, results = figure10_results(cfg, i)
        title = f"obstacle ratio {ratio:g}, map 0 (seed {cfg.seed}): darker red = searched more often"
        files[out / f"figure10_ratio{ratio:g}.png"] = search_comparison(grid, results, start, goal, title)
    return files


def main(argv: list[str] | None = None, prog: str = "python -m tnapf_sim.table1") -> int:
    args = build_parser(prog).parse_args(argv)
    return guarded("table1", lambda: _main(args))


def _main(args) -> int:
    try:
        from dataclasses import fields, replace

        from tnapf_sim.experiments.table1 import Table1Config, job_count, run_table1, summarize
        from tnapf_sim.experiments.table1_report import format_table, records_csv
        from tnapf_sim.planning import resolve_options

        tnapf_options = dict(args.tnapf_option or [])
        resolve_options("tnapf", tnapf_options)  # bad names and values end here, before any map
        check_out(args.out, PRODUCES, args.overwrite)
        try:
            cfg = Table1Config(
                maps=args.maps,
                seed=args.seed,
                size=args.size,
                ratios=args.ratios,
                generator=args.generator,
                blob_size=args.blob_size,
                repeats=args.repeats,
                workers=args.workers,
                tnapf_options=tnapf_options,
                planners=args.planners,
            )
        except ValueError as exc:
            raise as_flags(exc, [f.name for f in fields(Table1Config)]) from None
        cfg = replace(cfg, workers=worker_count("table1", cfg.workers, job_count(cfg)))
    except (TnapfError, ValueError) as exc:
        print(f"table1: error: {exc}", file=sys.stderr)
        return 2
    progress = Progress("table1", unit="map")
    progress.stage(f"{cfg.maps} maps x {len(cfg.ratios)} ratios", total=cfg.maps * len(cfg.ratios))
    try:
        t0 = time.perf_counter()
        records = run_table1(cfg, progress.advance)
        wall = time.perf_counter() - t0
        progress.stage("figures")
        summary = summarize(cfg, records)
        summary["wall_time_s"] = wall
        text = format_table(summary)
        files = {
            args.out / "table1.json": json.dumps(summary, indent=2) + "\n",
            args.out / "table1.csv": records_csv(records),
        }
        files.update(_figures(cfg, summary, args.out))
        write_outputs(args.out, PRODUCES, files)
    except TnapfError as exc:
        print(f"table1: error: {exc}", file=sys.stderr)
        return 2
    finally:
        progress.close()
    print(text)
    print(
        f"{cfg.maps * len(cfg.ratios)} maps in {wall:.1f} s wall; wrote {args.out}/table1.json, table1.csv, "
        "figure10_ratio*.png, figure11_effects.png"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
