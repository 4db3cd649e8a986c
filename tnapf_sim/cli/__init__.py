"""The ``tnapf-sim`` command: one entry point with a subcommand per job.

Each subcommand's ``main`` is in ``tnapf_sim.cli.<name>`` (the listings' in ``cli.listing``),
which this dispatcher calls with its own name in the usage lines; run, table1, mapping,
movingai and report are also modules of their own (``python -m tnapf_sim.run`` and so on).
"""

from __future__ import annotations

import importlib
import sys

from tnapf_sim.errors import suggest

#: Subcommand -> (module whose main() it runs, one-line summary).
SUBCOMMANDS = {
    "run": ("tnapf_sim.cli.run", "the paper's Table 3 in simulation: map, plan, drive and measure"),
    "table1": ("tnapf_sim.cli.table1", "the paper's Table 1 on random 20 x 20 maps"),
    "mapping": (
        "tnapf_sim.cli.mapping",
        "drive a world's mapping route and build its map with gmapping-lite",
    ),
    "movingai": ("tnapf_sim.cli.movingai", "run a Moving AI scenario file against its optima"),
    "sweep": ("tnapf_sim.cli.sweep", "a study of many runs from a spec, here or on a Dask cluster"),
    "campaign": (
        "tnapf_sim.cli.campaign",
        "sweep each fault over its severities: success rate, collisions, recoveries",
    ),
    "report": ("tnapf_sim.cli.report", "a Markdown report from run (and table1) outputs"),
    "planners": ("tnapf_sim.cli.listing", "the registered planners, their options and defaults"),
    "worlds": ("tnapf_sim.cli.listing", "the shipped worlds and their difficulty; generated worlds written"),
}

USAGE = """\
usage: tnapf-sim COMMAND [options]      (tnapf-sim COMMAND --help for each command's options)

A testbed for grid path planning on a simulated differential-drive robot, around the paper's
three-neighbour A* with an attraction-only potential field (TNAPF).

commands:
{commands}

tnapf-sim --version prints the installed version.

Every command also runs as python -m tnapf_sim.cli COMMAND, and run, table1, mapping, movingai
and report as modules of their own: python -m tnapf_sim.run, python -m tnapf_sim.table1, ...
"""


def usage() -> str:
    width = max(len(name) for name in SUBCOMMANDS)
    rows = "\n".join(f"  {name:<{width}}  {summary}" for name, (_, summary) in SUBCOMMANDS.items())
    return USAGE.format(commands=rows)


def version() -> str:
    """The installed distribution's version (the checkout's own when run from it uninstalled)."""
    from importlib.metadata import PackageNotFoundError
    from importlib.metadata import version as installed

    try:
        return installed("tnapf_sim")
    except PackageNotFoundError:
        return "unknown (not installed)"


def main(argv: list[str] | None = None) -> int:
    try:
        status = _dispatch(list(sys.argv[1:] if argv is None else argv))
        sys.stdout.flush()  # see cli.common.guarded: a closed pipe is answered here
        return status
    except BrokenPipeError:  # a listing or the usage piped into head, say
        from tnapf_sim.cli.common import reader_gone

        return reader_gone()


def _dispatch(argv: list[str]) -> int:
    if not argv or argv[0] in ("-h", "--help"):
        print(usage(), end="")
        return 0 if argv else 2
    if argv[0] in ("-V", "--version"):
        print(f"tnapf-sim {version()}")
        return 0
    name, rest = argv[0], argv[1:]
    if name not in SUBCOMMANDS:
        extra = suggest(name, SUBCOMMANDS)
        print(
            f"tnapf-sim: error: unknown command {name!r} (commands: {', '.join(SUBCOMMANDS)}){extra}",
            file=sys.stderr,
        )
        return 2
    module = importlib.import_module(SUBCOMMANDS[name][0])
    if name in ("planners", "worlds"):
        return module.main(name, rest)
    return module.main(rest, prog=f"tnapf-sim {name}")
