"""What ``tnapf-sim run`` checks of its settings before any work, and where it says they came from."""

from __future__ import annotations

import math

from tnapf_sim.cli.common import say


def check_numbers(args) -> None:
    """Bad numbers end here, named by their flags, before any work."""
    if args.seed is not None and args.seed < 0:
        raise ValueError(f"--seed must be at least 0 (seeds are numpy SeedSequence entropy), got {args.seed}")
    if args.seeds is not None and args.seeds < 1:
        raise ValueError(f"--seeds must be at least 1, got {args.seeds}")
    if args.inflation is not None and not (math.isfinite(args.inflation) and args.inflation > 0):
        raise ValueError(f"--inflation must be a positive number of metres, got {args.inflation:g}")
    if args.footprint_padding is not None and not math.isfinite(args.footprint_padding):
        raise ValueError(f"--footprint-padding must be a number of metres, got {args.footprint_padding:g}")
    if args.workers < 1:
        raise ValueError(f"--workers must be at least 1, got {args.workers}")
    if args.fps < 1:
        raise ValueError(f"--fps must be at least 1, got {args.fps}")


def check_inflation(cfg, world, flags: str) -> None:
    """A costmap that cannot give a drivable plan ends here, before mapping (``flags`` names where
    its settings came from); an inscribed radius below the robot's, which lets paths pass where
    the base does not fit, is said once."""
    from tnapf_sim.errors import ConfigError

    footprint = cfg.sim.robot.footprint
    try:
        padded = cfg.navigation.costmap.padded(footprint)
    except (ConfigError, ValueError) as exc:
        raise ValueError(f"{flags}: {exc}") from None
    radius = padded.inscribed_radius
    room = min(world.clearance(world.start.x, world.start.y), world.clearance(world.goal.x, world.goal.y))
    if radius >= room:
        raise ValueError(
            f"{flags}: the inscribed radius {radius:g} m reaches the world's start or goal, only "
            f"{room:.2f} m from an obstacle, so it would lie inside the inflated obstacles; pad less"
        )
    robot = footprint.inscribed_radius
    if radius < robot:
        say("run", f"warning: {flags}: the inscribed radius {radius:g} m is less than the robot's "
                   f"radius ({robot:g} m): paths may pass where the base does not fit, and only the "
                   "drive's command check and recoveries stand in the way")  # fmt: skip


#: How the messages of settings that a configuration file can hold begin (the map's and the
#: world's name their own files).
_FROM_CONFIG = ("navigation.", "faults.", "planner '", "options given for planner")


def with_source(message: str, args) -> str:
    """``message`` (a setting refused once the whole configuration is put together) with the
    file it was read from in front, when a file gave it and no flag did: a --faults file for
    faults, else the --config file."""
    if not message.startswith(_FROM_CONFIG):
        return message
    if message.startswith("faults.") and args.faults is not None and not args.fault:
        return f"{args.faults}: {message}"
    flagged = any(f"'{name}'" in message for _, name, _ in args.planner_option) or (
        message.startswith("faults.") and (args.fault or args.faults is not None)
    )
    return message if args.config is None or flagged else f"{args.config}: {message}"
