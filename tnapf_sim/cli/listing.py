"""``tnapf-sim planners`` and ``tnapf-sim worlds``: what can be named on the other commands."""

from __future__ import annotations

import sys

from tnapf_sim.cli.common import parser


def _planners() -> str:
    from tnapf_sim.planning import available_planners
    from tnapf_sim.planning.registry import planner_spec

    lines = []
    for name, summary in available_planners().items():
        lines.append(f"{name}: {summary}")
        for key, option in planner_spec(name).options.items():
            lines.append(f"    {key} = {option.default!r}: {option.doc}")
    return "\n".join(lines)


def _worlds() -> str:
    from tnapf_sim.world import load_world, resolve_world
    from tnapf_sim.world.spec import available_worlds

    lines = []
    for name in available_worlds():
        world = load_world(resolve_world(name))
        lines.append(f"{name}: {world.description}")
    return "\n".join(lines)


def main(what: str, argv: list[str] | None = None) -> int:
    text = {
        "planners": "the registered planners, each option with its default",
        "worlds": "the shipped worlds",
    }
    parser(f"tnapf-sim {what}", f"List {text[what]}.").parse_args(argv)
    print(_planners() if what == "planners" else _worlds())
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "planners", sys.argv[2:]))
