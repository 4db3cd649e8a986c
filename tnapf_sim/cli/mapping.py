"""``tnapf-sim mapping`` (also ``python -m tnapf_sim.mapping``): build a world's map with gmapping-lite."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from tnapf_sim.atomic import write_files
from tnapf_sim.cli.common import Progress, add_out, check_out, guarded, parser
from tnapf_sim.errors import TnapfError
from tnapf_sim.experiments.mapping import mapping_report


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


DESCRIPTION = """\
Drive a world's mapping route in the simulator and build its map with gmapping-lite from wheel
odometry and lidar only. Writes OUT/map.yaml + OUT/map.pgm (ROS map_server format) and
OUT/quality.json (map and trajectory quality against the world's ground truth), all or nothing.

Exit status: 0 on success, 2 for bad input, 130 when interrupted."""

PRODUCES = ("map.yaml", "map.pgm", "quality.json", "trajectories")


def build_parser(prog: str = "python -m tnapf_sim.mapping") -> argparse.ArgumentParser:
    from tnapf_sim.world.spec import available_worlds

    ap = parser(prog, DESCRIPTION)
    ap.add_argument(
        "--world",
        default="corridor",
        help=f"a shipped world ({', '.join(available_worlds())}) or a world file",
    )
    add_out(ap, "out/mapping")
    ap.add_argument("--seed", type=int, default=0, help="seed of the sensor noise and the filter")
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
    ap.add_argument(
        "--log",
        type=Path,
        default=None,
        help="also write the drive as an MCAP file of ROS 2 messages (scans, odometry, tf, map; "
        "see docs/logs.md)",
    )
    return ap


def main(argv: list[str] | None = None, prog: str = "python -m tnapf_sim.mapping") -> int:
    args = build_parser(prog).parse_args(argv)
    return guarded("mapping", lambda: _main(args))


def _main(args) -> int:
    progress = None
    log = None
    try:
        check_out(args.out, PRODUCES, args.overwrite)
        if args.log is not None:
            check_out(args.log.parent, (args.log.name,), args.overwrite)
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
        if args.log is not None:
            from tnapf_sim.logs.mcap_log import McapRunLog

            log = McapRunLog(args.log, sim_config.scan_steps / sim_config.physics_hz)
        progress = Progress("mapping")
        progress.stage(f"mapping {world.name} (seed {args.seed})")

        def on_step(step):
            progress.tick(step.time)
            if log is not None:
                log.on_mapping_step(step)

        result = run_mapping(
            world, seed=args.seed, sim_config=sim_config, slam_config=slam_config, on_step=on_step
        )
        from tnapf_sim.grid.rosmap import map_files
        from tnapf_sim.logs.tum import trajectory_files

        q = result.quality
        report = mapping_report(world, args.seed, result, slam_config, args.odometry_noise)
        files = map_files(result.grid, args.out / "map.yaml")
        files[args.out / "quality.json"] = (json.dumps(report, indent=2) + "\n").encode()
        files.update(trajectory_files(args.out / "trajectories", mapping=result))
        write_files(files)
        if log is not None:
            log.end_mapping(result)
            log.close()
            log = None
    except (TnapfError, ValueError) as exc:
        print(f"mapping: error: {exc}", file=sys.stderr)
        return 2
    finally:
        if progress is not None:
            progress.close()
        if log is not None:  # a run that failed leaves no log
            log.abort()

    def num(value, spec: str, scale: float = 1.0) -> str:
        # a route that moves too little for any filter update leaves some figures undefined
        return "n/a" if value is None else format(scale * value, spec)

    print(
        f"{world.name}: {q['updates']} updates over {result.sim_seconds:.0f} s simulated in "
        f"{result.wall_seconds:.1f} s wall (median update {num(report['update_ms_median'], '.0f')} ms)\n"
        f"occupied F1 {num(q['occupied_f1'], '.3f')} (precision {num(q['occupied_precision'], '.3f')}, "
        f"recall {num(q['occupied_recall'], '.3f')}), free IoU {num(q['iou_free'], '.3f')}, mean obstacle "
        f"error {num(q['mean_obstacle_error_m'], '.1f', 100)} cm\n"
        f"trajectory ATE {num(q['ate_m'], '.1f', 100)} cm "
        f"(raw odometry {num(q['odometry_ate_m'], '.1f', 100)} cm)\n"
        f"wrote {args.out}/map.yaml, map.pgm, quality.json, trajectories/"
        + (f", {args.log}" if args.log is not None else "")
    )
    if not result.finished:
        print("warning: the operator did not reach the end of the mapping route", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
