"""``tnapf-sim mapping`` (also ``python -m tnapf_sim.mapping``): build a world's map with gmapping-lite."""

from __future__ import annotations

import json
import math
import sys

from tnapf_sim.cli.common import (
    Progress,
    check_out,
    check_out_file,
    guarded,
    json_safe,
    write_outputs,
)
from tnapf_sim.cli.mapping_args import (
    LOG_SUFFIXES,
    PRODUCES,
    RECORDING_ONLY,
    SIMULATION_ONLY,
    build_parser,
    flags_given,
    with_mode_defaults,
)
from tnapf_sim.errors import TnapfError, plural
from tnapf_sim.experiments.mapping import mapping_report, recorded_report


def main(argv: list[str] | None = None, prog: str = "python -m tnapf_sim.mapping") -> int:
    args = build_parser(prog).parse_args(argv)
    return guarded("mapping", lambda: _main(args))


#: Skipped message kinds not worth a warning (still counted in quality.json).
QUIET_SKIPS = {"ODOM", "PARAM", "SYNC"}


def _check_input_outputs(args) -> None:
    """Every output of ``--input`` checked before any work; the flags that write a simulated
    drive are refused, since there is none."""
    for flag, path in (("--log", args.log), ("--carmen-log", args.carmen_log)):
        if path is not None:
            raise ValueError(f"{flag} writes the simulated drive, and --input maps a recording instead; "
                             f"drop one of them")  # fmt: skip
    for flag, given in flags_given(args, SIMULATION_ONLY):
        if given:
            raise ValueError(f"{flag} sets up the simulated drive, and --input maps a recording instead; "
                             f"drop one of them")  # fmt: skip
    check_out(args.out, PRODUCES, args.overwrite)
    with_mode_defaults(args)
    if args.max_range is not None and not args.max_range > 0:
        raise ValueError(f"--max-range must be a positive number of metres, got {args.max_range:g}")


def _chosen_stretch(args, recorded):
    """The stretch ``--stretch`` names (the first by default), said on standard error when the
    recording has more than one or was timed by its order."""
    stretches = recorded.stretches
    number = args.stretch or 1
    if number > len(stretches):
        raise ValueError(f"--stretch {number}: {args.input} has {len(stretches)} continuous "
                         f"stretch{'es' if len(stretches) > 1 else ''}")  # fmt: skip
    chosen = stretches[number - 1]
    if recorded.retimed:
        print(f"mapping: warning: {args.input}: {recorded.retimed}; each laser message is timed by its "
              f"order at a nominal {recorded.nominal_hz:g} Hz instead", file=sys.stderr)  # fmt: skip
    if len(stretches) > 1:
        a, b = chosen.span
        print(f"mapping: warning: {args.input} holds {len(stretches)} continuous stretches (the robot "
              f"restarts between them, and one map cannot span a restart); mapping stretch {number} "
              f"({a:.2f}-{b:.2f} s, {len(chosen.recording.scans)} scans); choose another with "
              f"--stretch N", file=sys.stderr)  # fmt: skip
        for k, stretch in enumerate(stretches[1:], 2):
            print(f"mapping:   stretch {k} from {stretch.span[0]:.2f} s: {stretch.begins}", file=sys.stderr)
    return number, chosen


def _map_input(args) -> int:
    """``--input``: gmapping-lite on one continuous stretch of a recording; the same outputs as a
    simulated run, less what needs ground truth (unless the recording has a reference trajectory)."""
    import numpy as np

    from tnapf_sim.grid.rosmap import map_files
    from tnapf_sim.logs.recordings import read_recording
    from tnapf_sim.logs.tum import tum_text
    from tnapf_sim.slam import GmappingConfig, MapExtent
    from tnapf_sim.slam.recorded import OdometryNoise, map_recording, perturb_odometry
    from tnapf_sim.viz.figures import recorded_mapping

    progress = None
    try:
        _check_input_outputs(args)
        slam_config = GmappingConfig().with_overrides(dict(args.param))
        recorded = read_recording(
            args.input, args.scan_topic, args.odom_topic, args.odom_frame, args.max_range
        )
        number, stretch = _chosen_stretch(args, recorded)
        recording = stretch.recording
        for what, count in recording.skipped.items():
            if what not in QUIET_SKIPS:  # the messages a log always has and mapping never needs
                print(f"mapping: warning: {args.input}: skipped {count} {what}", file=sys.stderr)
        noise = None
        if args.perturb_odometry is not None:
            rel, drift = args.perturb_odometry
            noise = OdometryNoise(rel, rel, drift)
            # a fourth child of the seed: the filter's draws stay those of an unperturbed run
            recording = perturb_odometry(recording, noise, np.random.SeedSequence(args.seed).spawn(4)[3])
        extent = MapExtent(*args.extent) if args.extent is not None else None
        progress = Progress("mapping", unit="scan")
        progress.stage(f"mapping {args.input} ({plural(len(recording.scans), 'scan')})")
        # the filter's draws come from the seed as in a simulated run, so a recorded simulated run
        # mapped with its seed repeats the run's map
        seed = np.random.SeedSequence(args.seed).spawn(3)[2]
        result = map_recording(recording, slam_config, extent, seed)
        report = recorded_report(args.input, args.seed, slam_config, result, recorded, number, noise)
        files = map_files(result.grid, args.out / "map.yaml")
        files[args.out / "quality.json"] = json.dumps(json_safe(report), indent=2, allow_nan=False) + "\n"
        folder = args.out / "trajectories"
        files[folder / "mapping_slam.tum"] = tum_text(result.times, result.estimate)
        files[folder / "mapping_odometry.tum"] = tum_text(result.times, result.odometry)
        reference = None
        if recording.reference is not None:
            reference = recording.reference
            files[folder / "mapping_reference.tum"] = tum_text(recording.reference_times, reference)
        files[args.out / "mapping.png"] = recorded_mapping(
            result.grid, result.estimate, result.odometry, reference, title=str(args.input.name)
        )
        write_outputs(args.out, PRODUCES, files)
    except (TnapfError, ValueError) as exc:
        print(f"mapping: error: {exc}", file=sys.stderr)
        return 2
    finally:
        if progress is not None:
            progress.close()
    r = result.report
    rpe = (
        f"{100 * r['rpe_translation_rmse_m']:.1f} cm / {r['rpe_rotation_rmse_deg']:.2f} deg"
        if math.isfinite(r.get("rpe_translation_rmse_m", math.nan))
        else "undefined (no stretch that long)"
    )
    ate = (
        f", ATE {100 * r['ate_m']:.1f} cm (aligned {100 * r['ate_aligned_m']:.1f} cm; odometry "
        f"{100 * r['odometry_ate_m']:.1f} cm), RPE per {r['rpe_delta_m']:g} m {rpe}"
        if "ate_m" in r
        else ""
    )
    part = f" (stretch {number} of {len(recorded.stretches)})" if len(recorded.stretches) > 1 else ""
    if r["updates"] == 0:
        print(
            f"mapping: warning: {args.input}: the filter made no update (the robot moved less than "
            "linearUpdate and turned less than angularUpdate), so the map is its first scan alone",
            file=sys.stderr,
        )
    median = f"median update {r['update_ms_median']:.0f} ms" if r["updates"] else "no update timed"
    print(
        f"{args.input}{part}: {plural(r['scans'], 'scan')}, {plural(r['updates'], 'update')}, "
        f"{plural(r['resamples'], 'resample')}, {median}{ate}\n"
        f"wrote {args.out}/map.yaml, map.pgm, map.surface.npy, quality.json, mapping.png, trajectories/"
    )
    return 0


def _main(args) -> int:
    if args.input is not None:
        return _map_input(args)
    progress = None
    log = None
    carmen = [] if args.carmen_log is not None else None
    try:
        check_out(args.out, PRODUCES, args.overwrite)
        for flag, given in flags_given(args, RECORDING_ONLY):
            if given:
                raise ValueError(f"{flag} reads an --input recording; without one the simulator drives")
        with_mode_defaults(args)
        if args.stretch is not None:
            raise ValueError("--stretch chooses a stretch of an --input recording; there is none")
        if args.perturb_odometry is not None:
            raise ValueError("--perturb-odometry makes odometry from an --input log's poses; there is none "
                             "(--odometry-noise scales the simulated odometry)")  # fmt: skip
        for flag, path in (("--log", args.log), ("--carmen-log", args.carmen_log)):
            if path is not None:
                check_out_file(path, flag, args.overwrite, LOG_SUFFIXES[flag])
        from tnapf_sim.nav.mapping_run import run_mapping
        from tnapf_sim.sim import OdometryConfig, SimConfig
        from tnapf_sim.slam import GmappingConfig
        from tnapf_sim.world import load_world, resolve_world

        world = load_world(resolve_world(args.world))
        noise = args.odometry_noise
        if not (math.isfinite(noise) and noise >= 0):
            raise ValueError(f"--odometry-noise must be a non-negative number, got {noise}")
        base = OdometryConfig()
        odometry = OdometryConfig(
            wheel_noise=base.wheel_noise * noise,
            wheel_scale_error=tuple(e * noise for e in base.wheel_scale_error),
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

        def on_scan(record):
            if log is not None:
                log.on_mapping_scan(record)
            if carmen is not None:
                carmen.append(record)

        result = run_mapping(
            world, seed=args.seed, sim_config=sim_config, slam_config=slam_config, on_step=on_step,
            on_scan=on_scan,
        )  # fmt: skip
        from tnapf_sim.grid.rosmap import map_files
        from tnapf_sim.logs.tum import trajectory_files

        q = result.quality
        report = mapping_report(world, args.seed, result, slam_config, noise)
        files = map_files(result.grid, args.out / "map.yaml")
        quality = json.dumps(json_safe(report), indent=2, allow_nan=False)
        files[args.out / "quality.json"] = (quality + "\n").encode()
        files.update(trajectory_files(args.out / "trajectories", mapping=result))
        if carmen is not None:
            from tnapf_sim.logs.carmen import carmen_text

            files[args.carmen_log] = carmen_text(
                [r.scan.time for r in carmen], [r.scan for r in carmen], [r.odom_pose for r in carmen],
                [r.true_pose for r in carmen],
            )  # fmt: skip
        write_outputs(args.out, PRODUCES, files)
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

    _say_mapped(args, world, result, report, q)
    return 0


def _say_mapped(args, world, result, report: dict, q: dict) -> None:
    """What a simulated mapping run printed at its end: the figures, the files, a warning when
    the operator did not finish the route."""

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
        f"wrote {args.out}/map.yaml, map.pgm, map.surface.npy, quality.json, trajectories/"
        + (f", {args.log}" if args.log is not None else "")
        + (f", {args.carmen_log}" if args.carmen_log is not None else "")
    )
    if not result.finished:
        print(
            f"mapping: warning: the operator did not reach the end of the mapping route "
            f"({result.collisions} contact(s) on the way): the map may miss what it did not see",
            file=sys.stderr,
        )


if __name__ == "__main__":
    sys.exit(main())
