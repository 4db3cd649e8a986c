"""``python -m tnapf_sim.table1``: reproduce the paper's Table 1 and extend it."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from tnapf_sim.atomic import write_files
from tnapf_sim.errors import TnapfError


def _ratios(text: str) -> tuple[float, ...]:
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


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python -m tnapf_sim.table1", description=__doc__)
    ap.add_argument("--maps", type=int, default=100, help="maps per obstacle ratio (default 100)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=Path("out/table1"), help="output directory")
    ap.add_argument("--size", type=int, default=20, help="map edge in cells (default 20)")
    ap.add_argument("--ratios", type=_ratios, default=(0.15, 0.25, 0.35))
    ap.add_argument("--generator", default="clustered", help="clustered (default) or uniform")
    ap.add_argument("--blob-size", type=float, default=8.0, help="mean obstacle blob size (clustered)")
    ap.add_argument("--repeats", type=int, default=5, help="timed calls per planner and map (median)")
    ap.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1))
    ap.add_argument(
        "--tnapf-option",
        type=_tnapf_option,
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override one TNAPF option, e.g. heuristic=octile (repeatable; the A* baselines stay)",
    )
    return ap


def _figures(cfg, summary: dict, out: Path) -> dict[Path, bytes]:
    """Figure 10 analogue for the first map of each ratio, and the Figure 11 analogue."""
    from tnapf_sim.experiments.table1 import RUNS, make_map
    from tnapf_sim.planning import plan
    from tnapf_sim.viz.figures import optimization_effects, search_comparison

    files = {out / "figure11_effects.png": optimization_effects(summary)}
    for i, ratio in enumerate(cfg.ratios):
        grid, start, goal, _ = make_map(cfg, i, 0)
        results = {
            label: plan(
                grid, start, goal, planner=name, **opts, **(cfg.tnapf_options if name == "tnapf" else {})
            )
            for label, (name, opts) in RUNS.items()
            if label in ("astar_manhattan", "tnapf")
        }
        title = f"obstacle ratio {ratio:g}, map 0 (seed {cfg.seed}): darker red = searched more often"
        files[out / f"figure10_ratio{ratio:g}.png"] = search_comparison(grid, results, start, goal, title)
    return files


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        from tnapf_sim.experiments.table1 import Table1Config, format_table, records_csv, summarize, timed_run
        from tnapf_sim.planning import resolve_options

        tnapf_options = dict(args.tnapf_option)
        resolve_options("tnapf", tnapf_options)  # bad names and values end here, before any map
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
        )
    except ValueError as exc:
        print(f"table1: error: {exc}", file=sys.stderr)
        return 2
    bar = None
    if sys.stderr.isatty() and not os.environ.get("CI"):
        from tqdm import tqdm

        bar = tqdm(total=cfg.maps * len(cfg.ratios), unit="map", file=sys.stderr)
    try:
        records, wall = timed_run(cfg, bar.update if bar is not None else None)
        summary = summarize(cfg, records)
        summary["wall_time_s"] = wall
        text = format_table(summary)
        files = {
            args.out / "table1.json": json.dumps(summary, indent=2) + "\n",
            args.out / "table1.csv": records_csv(records),
        }
        files.update(_figures(cfg, summary, args.out))
        write_files(files)
    except TnapfError as exc:
        print(f"table1: error: {exc}", file=sys.stderr)
        return 2
    finally:
        if bar is not None:
            bar.close()
    print(text)
    print(
        f"{cfg.maps * len(cfg.ratios)} maps in {wall:.1f} s wall; wrote {args.out}/table1.json, table1.csv, "
        "figure10_ratio*.png, figure11_effects.png"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
