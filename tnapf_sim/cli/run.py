"""``tnapf-sim run`` (also ``python -m tnapf_sim.run``): the paper's Table 3, end to end in simulation."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from tnapf_sim.cli.common import (
    Progress,
    add_out,
    as_flags,
    check_out,
    check_out_file,
    guarded,
    json_safe,
    parser,
    planner_names,
    planner_option,
    say,
    worker_count,
    write_outputs,
)
from tnapf_sim.cli.fault_args import fault_setting, load_faults, with_settings
from tnapf_sim.cli.run_checks import check_inflation, check_numbers, with_source
from tnapf_sim.errors import TnapfError

DESCRIPTION = """\
The paper's Table 3 in simulation: map a world with gmapping-lite (or load a ROS map with --map),
plan with each planner on the 0.1 m cost grid, drive each path with pure pursuit while localising
on the map, and print a table laid out like the paper's Table 3 with the paper's figures beside
ours. Writes OUT/metrics.json, OUT/paths.png (the map with every path, like the paper's
Figure 16), OUT/mapping.png, the built map (OUT/map.yaml, map.pgm, map.surface.npy) and the
trajectories as TUM files (OUT/trajectories/), all or nothing; with --map there is no mapping drive, so no
mapping.png or built map.

Exit status: 0 when every drive reached its goal, 1 when one did not, 2 for bad input, 130 when
interrupted."""

#: What --record writes (viz.video.FORMATS, named here to refuse a bad name before any import).
VIDEO_FORMATS = (".mp4", ".gif")

#: What a run writes into --out (checked before any work, see --overwrite).
PRODUCES = (
    "metrics.json",
    "paths.png",
    "mapping.png",
    "map.yaml",
    "map.pgm",
    "map.surface.npy",
    "trajectories/",
)


def build_parser(prog: str = "python -m tnapf_sim.run") -> argparse.ArgumentParser:
    from tnapf_sim.planning import available_planners
    from tnapf_sim.world.spec import available_worlds

    ap = parser(prog, DESCRIPTION)
    ap.add_argument(
        "--config",
        type=Path,
        default=None,
        help="a run configuration: a YAML file of its keys (world, seed, seeds, planners, "
        "planner_options, map, navigation, sim, slam, faults), or a run's own metrics.json to repeat "
        "that run; the flags below override it",
    )
    ap.add_argument(
        "--world",
        default=None,
        help=f"a shipped world ({', '.join(available_worlds())}), a world file, or a generated world "
        "(barn:SEED, rooms:SEED, clutter:SEED; docs/worlds.md) (default: corridor)",
    )
    ap.add_argument(
        "--planners",
        type=planner_names,
        default=None,
        help="comma-separated planner names, from: "
        + ", ".join(available_planners())
        + " (default: global_planner,tnapf,astar: the paper's A*, its planner, and A* with the "
        "octile heuristic)",
    )
    ap.add_argument(
        "--planner-option",
        type=planner_option,
        action="append",
        default=[],
        metavar="PLANNER.NAME=VALUE",
        help="override one planner option, e.g. tnapf.heuristic=octile (repeatable; without it, the "
        "paper's settings)",
    )
    ap.add_argument(
        "--faults",
        type=Path,
        default=None,
        help="a YAML file with a top-level 'faults:' section: lidar, wheel and odometry faults and "
        "events in each drive (see docs/faults.md); replaces --config's faults",
    )
    ap.add_argument(
        "--fault",
        type=fault_setting,
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="set one fault, e.g. lidar.dropout=0.2 or 'events=[{at_s: 4, close: door_west}]' "
        "(a YAML value; repeatable; applied over --faults)",
    )
    ap.add_argument("--seed", type=int, default=None, help="seed of the (first) run (default: 0)")
    ap.add_argument(
        "--seeds",
        type=int,
        default=None,
        help="runs with seeds SEED, SEED+1, ... and statistics over them (default: 1)",
    )
    ap.add_argument(
        "--map", type=Path, default=None, help="a ROS map_server map.yaml to use instead of mapping"
    )
    add_out(ap, "out/run")
    ap.add_argument(
        "--smoothing",
        default=None,
        choices=("none", "shortcut"),
        help="applied to every planner (default: none)",
    )
    ap.add_argument(
        "--footprint-padding",
        type=float,
        default=None,
        help="the costmap's footprint_padding in metres: the robot's footprint (radius 0.176) grows by it "
        "into the inscribed radius, the obstacles as the planners see them grown (default: 0.074, so 0.25)",
    )
    ap.add_argument(
        "--inflation",
        type=float,
        default=None,
        help="the costmap's inflation_radius in metres, Nav2's meaning: how far inflation costs reach "
        "(default: 0.55; at least the inscribed radius)",
    )
    ap.add_argument(
        "--workers",
        type=int,
        default=1,
        help="run the seeds after the first on an embedded Dask cluster of this many processes (1: in "
        "this process); the first seed always runs here",
    )
    _add_watchers(ap)
    return ap


def _add_watchers(ap: argparse.ArgumentParser) -> None:
    """The options that watch the (first seed's) run as it happens: a window, a video, a log."""
    ap.add_argument("--gui", action="store_true", default=None, help="show the PyBullet window")
    ap.add_argument(
        "--record",
        type=Path,
        default=None,
        help="record the drives (of the first seed) to a .mp4 or .gif, headless",
    )
    ap.add_argument(
        "--log",
        type=Path,
        default=None,
        help="also write the (first seed's) run as an MCAP file of ROS 2 messages: scans, odometry, tf, "
        "ground truth, map, costmap, plans, commands (see docs/logs.md)",
    )
    ap.add_argument("--fps", type=int, default=10, help="video frames per simulated second")
    ap.add_argument("--frame-size", default="640x320", help="video frame WIDTHxHEIGHT, multiples of 16")


def _frame_size(text: str):
    from tnapf_sim.viz.frames import FrameSize

    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise ValueError(f"--frame-size must look like 640x320, got {text!r}") from None
    return FrameSize(w, h)


def run_config(args):
    """The run's configuration tree: --config (or the defaults) with the flags given on top."""
    from dataclasses import replace

    from tnapf_sim.experiments.run_config import RunConfig, load_run_config
    from tnapf_sim.world.names import names_world_file

    cfg = load_run_config(args.config) if args.config is not None else RunConfig()
    changes = {
        key: value
        for key, value in (
            ("world", args.world),
            ("seed", args.seed),
            ("seeds", args.seeds),
            ("planners", args.planners),
            ("map", None if args.map is None else str(args.map)),
        )
        if value is not None
    }
    # a file named on the command line is recorded whole in metrics.json, so that the run can be
    # repeated from any folder (a configuration file's own paths are read from its folder)
    for key in ("world", "map"):
        text = changes.get(key, getattr(cfg, key))
        if text is not None and names_world_file(text) and not Path(text).is_absolute():
            changes[key] = os.path.abspath(text)
    nav = cfg.navigation
    if args.smoothing is not None:
        nav = replace(nav, smoothing=args.smoothing)
    costmap = nav.costmap
    if args.footprint_padding is not None:
        costmap = replace(costmap, footprint_padding=args.footprint_padding)
    if args.inflation is not None:
        costmap = replace(costmap, inflation_radius=args.inflation)
    nav = replace(nav, costmap=costmap)
    options = {name: dict(opts) for name, opts in cfg.planner_options.items()}
    for planner, name, value in args.planner_option:
        options.setdefault(planner, {})[name] = value
    sim = replace(cfg.sim, gui=True) if args.gui else cfg.sim
    faults = load_faults(args.faults) if args.faults is not None else cfg.faults
    if args.fault:
        faults = with_settings(faults, args.fault)
    return replace(cfg, **changes, navigation=nav, sim=sim, planner_options=options, faults=faults)


def _said(cfg):
    """One line per finished seed (when a run has several): which drives reached their goals."""

    def say_seed(seed: int, table: dict) -> None:
        if cfg.seeds > 1:
            say("run", f"seed {seed} ({seed - cfg.seed + 1} of {cfg.seeds}): " + ", ".join(
                f"{n} {'reached' if (p.get('drive') or {}).get('reached_goal') else 'FAILED'}"
                for n, p in table["planners"].items()))  # fmt: skip

    return say_seed


def main(argv: list[str] | None = None, prog: str = "python -m tnapf_sim.run") -> int:
    args = build_parser(prog).parse_args(argv)
    return guarded("run", lambda: _main(args))


def _output_files(out: Path, world, cfg, first, metrics: dict) -> dict:
    """Every file the run writes into ``out``, made before any is written (all or nothing)."""
    from tnapf_sim.logs.tum import trajectory_files
    from tnapf_sim.viz.figures import map_with_paths

    png = map_with_paths(
        first.grid,
        first.costmap,
        first.paths,
        {name: d.trajectory for name, d in first.drives.items()},
        (world.start.x, world.start.y),
        (world.goal.x, world.goal.y),
        title=f"{world.name}, seed {cfg.seed}: planned (solid) and driven (dotted)",
        options={name: p.get("options") for name, p in metrics["planners"].items()},
    )
    files = {out / "metrics.json": json.dumps(json_safe(metrics), indent=2) + "\n", out / "paths.png": png}
    mp = first.mapping
    files.update(trajectory_files(out / "trajectories", mapping=mp, drives=first.drives))
    if mp is not None:
        from tnapf_sim.grid.rosmap import map_files
        from tnapf_sim.viz.figures import mapping_result

        files[out / "mapping.png"] = mapping_result(
            mp.grid, mp.truth, mp.estimate, mp.odometry, mp.truth_poses
        )
        # with its surface points (map.surface.npy), so a --map replay drives as this run did
        files.update(map_files(mp.grid, out / "map.yaml"))
    return files


def _main(args) -> int:
    recorder = None
    log = None
    progress = None
    try:
        check_numbers(args)
        check_out(args.out, PRODUCES, args.overwrite)
        if args.record is not None:
            check_out_file(args.record, "--record", args.overwrite, VIDEO_FORMATS)
        if args.log is not None:
            check_out_file(args.log, "--log", args.overwrite, (".mcap",))
        from tnapf_sim.config_tree import to_data
        from tnapf_sim.experiments.navigation import other_seeds, prepare, run_table3
        from tnapf_sim.experiments.table3 import format_run, format_summary, summarize_runs
        from tnapf_sim.nav.observers import observing
        from tnapf_sim.world import load_world, resolve_world

        cfg = run_config(args)
        # the first seed runs in this process (--record, --log and --gui watch it); the workers
        # take the others
        workers = worker_count("run", args.workers, max(1, cfg.seeds - 1))
        world = load_world(resolve_world(cfg.world))  # loaded once: a bad world ends here
        flags = (("--footprint-padding", args.footprint_padding), ("--inflation", args.inflation))
        given = [flag for flag, value in flags if value is not None]
        check_inflation(cfg, world, " and ".join(given) or "navigation.costmap")
        try:
            request = prepare(cfg, world)  # every setting checked (faults, map, planners) before any work
        except (TnapfError, ValueError) as exc:
            raise ValueError(with_source(str(exc), args)) from None
        if args.record is not None:
            from tnapf_sim.viz.recorder import RunRecorder

            try:
                recorder = RunRecorder(
                    args.record, args.fps, _frame_size(args.frame_size), cfg.sim.control_hz,
                    cfg.sim.robot.footprint,
                )  # fmt: skip
            except ValueError as exc:
                raise as_flags(exc, ["fps"]) from None
        if args.log is not None:
            from tnapf_sim.logs.mcap_log import McapRunLog

            log = McapRunLog(args.log, cfg.sim.scan_steps / cfg.sim.physics_hz)
        from tnapf_sim.precompile import compile_if_cold

        compile_if_cold("run")  # on a cold cache: one line, and the main job's kernels compiled first
        progress = Progress("run")
        # the first seed runs here, typed in and out: it feeds the video, the log and the figures
        first = run_table3(request, cfg.planner_options, observing(progress, recorder, log))
        progress.close()
        said = _said(cfg)
        said(cfg.seed, first.table)
        runs = [first.table, *other_seeds(cfg, workers, said)]
        metrics = dict(first.table)
        metrics["config"] = to_data(cfg)  # the whole tree: --config metrics.json repeats this run
        text = format_run(metrics)
        if cfg.seeds > 1:
            metrics["runs"] = runs
            metrics["summary"] = summarize_runs(runs)
            text += "\n\n" + format_summary(metrics["summary"])
        files = _output_files(args.out, world, cfg, first, metrics)
        from tnapf_sim.grid.rosmap import map_inputs

        # a replay of the folder's own map (--map out/run/map.yaml --out out/run) keeps that map
        write_outputs(args.out, PRODUCES, files, map_inputs(cfg.map) if cfg.map is not None else ())
        if recorder is not None:
            recorder.close()
            recorder = None
        if log is not None:
            log.close()
            log = None
    except (TnapfError, ValueError) as exc:
        if progress is not None:
            progress.close()
        print(f"run: error: {exc}", file=sys.stderr)
        return 2
    finally:
        if recorder is not None:  # a run that failed leaves no half-written video
            recorder.abort()
        if log is not None:
            log.abort()
    print(text)
    shown = [p for p in files if p.parent == args.out] + [args.out / "trajectories"]
    written = ", ".join(str(p) for p in shown)
    written += "".join(f", {extra}" for extra in (args.record, args.log) if extra is not None)
    print(f"wrote {written}")
    failed = [
        n for r in runs for n, p in r["planners"].items() if not (p.get("drive") or {}).get("reached_goal")
    ]
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
