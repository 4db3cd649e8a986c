"""``tnapf-sim mapping``'s command line: its flags, their checks and the outputs it names."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from tnapf_sim.cli.common import add_out, parser, positive_int
from tnapf_sim.config_tree import parse_value


def parse_param(text: str) -> tuple[str, Any]:
    """NAME=VALUE, the value read as every command line reads one (a number, or a word such as
    ``published_map=logodds``); the filter's settings check it."""
    key, sep, value = text.partition("=")
    if not sep or not key:
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}")
    try:
        return key, parse_value(value)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"{key}: {exc}") from None


def add_param_argument(ap: argparse.ArgumentParser, help: str) -> None:
    """``--param NAME=VALUE`` (repeatable, into ``args.param`` as (name, value) pairs), read by
    :func:`parse_param`: the filter-settings option of this command and of the benchmark scripts."""
    ap.add_argument("--param", type=parse_param, action="append", default=[], metavar="NAME=VALUE", help=help)


DESCRIPTION = """\
Drive a world's mapping route in the simulator and build its map with gmapping-lite from wheel
odometry and lidar only. Writes OUT/map.yaml + OUT/map.pgm (ROS map_server format) with
OUT/map.surface.npy (where in each occupied cell the walls were seen), OUT/quality.json (map
and trajectory quality against the world's ground truth) and the trajectories as TUM files
(OUT/trajectories/), all or nothing; from a recording (--input) also OUT/mapping.png.

Exit status: 0 on success, 2 for bad input, 130 when interrupted."""

#: What mapping writes into --out (mapping.png from a recording only; an earlier one goes with --overwrite).
PRODUCES = ("map.yaml", "map.pgm", "map.surface.npy", "quality.json", "mapping.png", "trajectories/")
#: What --log and --carmen-log may be called.
LOG_SUFFIXES = {"--log": (".mcap",), "--carmen-log": (".log", ".clf")}


def build_parser(prog: str = "python -m tnapf_sim.mapping") -> argparse.ArgumentParser:
    from tnapf_sim.world.spec import available_worlds

    ap = parser(prog, DESCRIPTION)
    ap.add_argument(
        "--world",
        default=None,
        help=f"a shipped world ({', '.join(available_worlds())}), a world file, or a generated world "
        f"(barn:SEED, rooms:SEED, clutter:SEED; docs/worlds.md) (default: {MODE_DEFAULTS['world']})",
    )
    add_out(ap, "out/mapping")
    ap.add_argument("--seed", type=_seed, default=0, help="seed of the sensor noise and the filter")
    add_param_argument(ap, "a gmapping parameter, e.g. --param particles=80 --param srr=0.1 (repeatable)")
    ap.add_argument(
        "--odometry-noise",
        type=float,
        default=None,
        help=f"scale the simulated odometry errors (default: {MODE_DEFAULTS['odometry_noise']:g})",
    )
    ap.add_argument("--gui", action="store_true", help="show the PyBullet window")
    ap.add_argument(
        "--input",
        type=Path,
        default=None,
        help="map a recording instead of driving the simulator: a CARMEN log (.log, .clf, plain or "
        "gzipped) or a ROS 2 recording (.mcap, or a rosbag2 folder with mcap or sqlite3 storage)",
    )
    ap.add_argument(
        "--stretch",
        type=positive_int,
        default=None,
        metavar="N",
        help="with --input, which continuous stretch of the recording to map, from 1 (default: the "
        "first). A recording is cut where the robot restarts (each drive of a tnapf-sim run log, a "
        "teleport, an odometry reset, a restarted clock), since one map cannot span a restart",
    )
    ap.add_argument(
        "--perturb-odometry",
        type=_noise,
        default=None,
        metavar="REL,DEG_PER_M",
        help="with --input of a corrected log (poses already optimised): take its poses as the reference "
        "and map from odometry made of them, each scan-to-scan increment's translation and rotation "
        "scaled by 1 + REL x a normal draw and a steady turn of DEG_PER_M degrees per metre added "
        "(seeded by --seed; e.g. 0.05,2); quality.json then holds ATE and RPE against the reference",
    )
    ap.add_argument(
        "--scan-topic",
        default=None,
        help=f"the LaserScan topic of a ROS 2 recording (default: {MODE_DEFAULTS['scan_topic']})",
    )
    ap.add_argument(
        "--odom-topic", default=None, help="an Odometry topic to take odometry from (default: /tf)"
    )
    ap.add_argument(
        "--odom-frame",
        default=None,
        help="the odometry frame of /tf transforms to the robot's base "
        f"(default: {MODE_DEFAULTS['odom_frame']})",
    )
    ap.add_argument(
        "--max-range",
        type=float,
        default=None,
        help="readings at or beyond this (m) are no return (default: the sensor's; 80 m for CARMEN FLASER)",
    )
    ap.add_argument(
        "--extent",
        type=_extent,
        default=None,
        metavar="XMIN,YMIN,XMAX,YMAX",
        help="the map's area (m; default: the driven area grown by the integrated range)",
    )
    ap.add_argument(
        "--carmen-log",
        type=Path,
        default=None,
        help="also write the simulated drive as a CARMEN log (ROBOTLASER1 with odometry, TRUEPOS)",
    )
    ap.add_argument(
        "--log",
        type=Path,
        default=None,
        help="also write the drive as an MCAP file of ROS 2 messages (scans, odometry, tf, map; "
        "see docs/logs.md)",
    )
    return ap


def _noise(text: str) -> tuple[float, float]:
    try:
        rel, drift = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected REL,DEG_PER_M (e.g. 0.05,2), got {text!r}") from None
    if not (rel >= 0 and math.isfinite(rel) and math.isfinite(drift)):
        raise argparse.ArgumentTypeError(f"expected a non-negative REL and a finite DEG_PER_M, got {text!r}")
    return rel, drift


def _seed(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:  # numpy's SeedSequence takes non-negative entropy only
        raise argparse.ArgumentTypeError(f"expected a non-negative integer, got {text!r}")
    return value


def _extent(text: str):
    try:
        values = [float(v) for v in text.split(",")]
        if len(values) != 4 or not all(math.isfinite(v) for v in values):
            raise ValueError
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected XMIN,YMIN,XMAX,YMAX in metres, got {text!r}") from None
    if not (values[0] < values[2] and values[1] < values[3]):
        raise argparse.ArgumentTypeError(f"expected XMIN < XMAX and YMIN < YMAX, got {text!r}")
    return tuple(values)


#: Flags of one kind of mapping only: given with the other kind, they would be passed over
#: without a word.
SIMULATION_ONLY = ("--world", "--odometry-noise", "--gui")
RECORDING_ONLY = ("--max-range", "--extent", "--scan-topic", "--odom-topic", "--odom-frame")


#: The defaults of those flags, filled in by :func:`with_mode_defaults` once the check is done: the
#: parser leaves them None, so a flag given at its default value still counts as given.
MODE_DEFAULTS = {"world": "corridor", "odometry_noise": 1.0, "scan_topic": "/scan", "odom_frame": "odom"}


def with_mode_defaults(args: argparse.Namespace) -> argparse.Namespace:
    """``args`` with :data:`MODE_DEFAULTS` where a flag was not given."""
    for dest, default in MODE_DEFAULTS.items():
        if getattr(args, dest) is None:
            setattr(args, dest, default)
    return args


def flags_given(args, flags: tuple[str, ...]) -> list[tuple[str, bool]]:
    """Each of ``flags`` and whether it was given (see :data:`MODE_DEFAULTS`)."""
    return [(flag, getattr(args, flag[2:].replace("-", "_")) not in (None, False)) for flag in flags]
