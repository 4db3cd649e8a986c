"""``python -m tnapf_sim.mapping``: drive a world's mapping route and build its map with gmapping-lite.

Writes ``DIR/map.yaml`` + ``DIR/map.pgm`` (ROS map_server format) and ``DIR/quality.json`` (map and
trajectory quality against the world's ground truth), all or nothing.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
from dataclasses import asdict
from pathlib import Path

from tnapf_sim.atomic import write_files
from tnapf_sim.errors import TnapfError


def _param(text: str) -> tuple[str, float | int]:
    key, sep, value = text.partition("=")
    if not sep or not key:
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}")
    try:
        number: float | int = int(value)
    except ValueError:
        try:
            number = float(value)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{key}: expected a number, got {value!r}") from None
    return key, number


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python -m tnapf_sim.mapping", description=__doc__)
    ap.add_argument(
        "--world", default="corridor", help="a shipped world's name or a world file (default corridor)"
    )
    ap.add_argument("--out", type=Path, default=Path("out/mapping"), help="output directory")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--param",
        type=_param,
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a gmapping parameter, e.g. --param particles=80 --param srr=0.1 (repeatable)",
    )
    ap.add_argument("--odometry-noise", type=float, default=1.0, help="scale the simulated odometry errors")
    ap.add_argument("--gui", action="store_true", help="show the PyBullet window")
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    bar = None
    try:
        from tnapf_sim.nav.mapping_run import run_mapping
        from tnapf_sim.sim import OdometryConfig, SimConfig
        from tnapf_sim.slam import GmappingConfig
        from tnapf_sim.world import load_world, resolve_world

        world = load_world(resolve_world(args.world))
        if args.odometry_noise < 0:
            raise ValueError(f"--odometry-noise must be non-negative, got {args.odometry_noise}")
        base = OdometryConfig()
        odometry = OdometryConfig(
            wheel_noise=base.wheel_noise * args.odometry_noise,
            wheel_scale_error=tuple(e * args.odometry_noise for e in base.wheel_scale_error),
        )
        slam_config = GmappingConfig().with_overrides(dict(args.param))
        sim_config = SimConfig(odometry=odometry, gui=args.gui)
        if sys.stderr.isatty() and not os.environ.get("CI"):
            from tqdm import tqdm

            bar = tqdm(unit="sim s", file=sys.stderr, bar_format="{l_bar}{n:.0f} {unit} [{elapsed}]")
        # "is not None": a tqdm without a total has no length, and bool() of it raises.
        on_step = (lambda step: bar.update(step.time - bar.n)) if bar is not None else None
        result = run_mapping(
            world, seed=args.seed, sim_config=sim_config, slam_config=slam_config, on_step=on_step
        )
        from tnapf_sim.grid.rosmap import map_files

        q = result.quality
        report = {
            "world": world.name,
            "seed": args.seed,
            "resolution": result.grid.resolution,
            "origin": list(result.grid.origin),
            "shape": list(result.grid.shape),
            "route_finished": result.finished,
            "collisions": result.collisions,
            "sim_time_s": result.sim_seconds,
            "wall_time_s": result.wall_seconds,
            "update_ms_median": 1e3 * statistics.median(result.update_seconds)
            if result.update_seconds
            else None,
            "quality": q,
            "gmapping": asdict(slam_config),
            "odometry_noise_scale": args.odometry_noise,
        }
        files = map_files(result.grid, args.out / "map.yaml")
        files[args.out / "quality.json"] = (json.dumps(report, indent=2) + "\n").encode()
        write_files(files)
    except (TnapfError, ValueError) as exc:
        print(f"mapping: error: {exc}", file=sys.stderr)
        return 2
    finally:
        if bar is not None:
            bar.close()
    print(
        f"{world.name}: {q['updates']} updates over {result.sim_seconds:.0f} s simulated in "
        f"{result.wall_seconds:.1f} s wall (median update {report['update_ms_median']:.0f} ms)\n"
        f"occupied F1 {q['occupied_f1']:.3f} (precision {q['occupied_precision']:.3f}, recall "
        f"{q['occupied_recall']:.3f}), free IoU {q['iou_free']:.3f}, mean obstacle error "
        f"{100 * q['mean_obstacle_error_m']:.1f} cm\n"
        f"trajectory ATE {100 * q['ate_m']:.1f} cm (raw odometry {100 * q['odometry_ate_m']:.1f} cm)\n"
        f"wrote {args.out}/map.yaml, map.pgm, quality.json"
    )
    if not result.finished:
        print("warning: the operator did not reach the end of the mapping route", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
