"""The compiled kernels a test run uses, compiled into numba's cache before the tests start
(tests/conftest.py runs this on a cold cache): ``python -m tests.precompile GROUP``.

Numba compiles on one core, so the kernels are split in two groups of about equal compile time
(measured on a cold cache: about 75 s each on this project's 2-core CI machine) that two
processes compile at once. The planners of :data:`FIRST` (the slowest to compile) make the
first group; every other planner, the controllers, the particle filters and one navigation
drive the second, whose drive comes last so that it finds the first group's planners cached.
"""

from __future__ import annotations

import sys

#: The planners the first group compiles (about half the compile time); a planner not named here,
#: a new one too, is the second group's.
FIRST = ("tnapf", "jps", "navfn", "smac_2d")
GROUPS = ("planners", "stack")


def _plan_each(names) -> None:
    import numpy as np

    from tnapf_sim.planning import plan

    blocked = np.zeros((8, 8), bool)
    blocked[2:6, 4] = True
    for name in names:
        plan(blocked, (0, 0), (7, 7), planner=name)


def _stack() -> None:
    import numpy as np

    from tnapf_sim.control.cost_view import CostView
    from tnapf_sim.control.dwb import DWB
    from tnapf_sim.control.mppi import MPPI, MPPIConfig
    from tnapf_sim.localization.amcl import AmclLocalizer
    from tnapf_sim.nav.config import NavConfig
    from tnapf_sim.nav.mapping_run import run_mapping
    from tnapf_sim.nav.pipeline import NavigationRequest, run_navigation
    from tnapf_sim.planning import available_planners
    from tnapf_sim.sim.lidar import beam_angles
    from tnapf_sim.types import Pose2D, Scan, Twist2D
    from tnapf_sim.world import load_world, rasterize, resolve_world

    _plan_each(name for name in available_planners() if name not in FIRST)
    view = CostView(np.zeros((20, 20), np.uint8), 0.1)
    for controller in (DWB(), MPPI(MPPIConfig(batch_size=4))):  # the controllers' kernels
        controller.set_costmap(view)
        controller.set_path(np.array([[0.5, 1.0], [1.5, 1.0]]))
        controller.compute_command(Pose2D(0.5, 1.0, 0.0), Twist2D())
    world = load_world(resolve_world("corridor"))
    run_mapping(world, seed=0, max_time=20.0)  # the filter's and the matcher's kernels
    amcl = AmclLocalizer(rasterize(world, 0.05), seed=0)  # AMCL's kernels (not the drive's default)
    amcl.reset(world.start, world.start)
    angles = beam_angles(360)
    amcl.correct(Scan(0.0, angles, np.full(360, 1.0), np.ones(360, bool), 0.15, 12.0), world.start)
    request = NavigationRequest(
        world, {"global_planner": {}, "tnapf": {}, "astar": {"heuristic": "octile"}}, seed=0,
        grid=rasterize(world, 0.05), map_source="truth", navigation=NavConfig(planning_repeats=1),
    )  # fmt: skip
    run_navigation(request)


def main(argv: list[str]) -> int:
    if len(argv) != 1 or argv[0] not in GROUPS:
        print(f"usage: python -m tests.precompile {{{','.join(GROUPS)}}}", file=sys.stderr)
        return 2
    if argv[0] == "planners":
        import numpy as np

        from tnapf_sim.grid.random_maps import random_map
        from tnapf_sim.planning import available_planners

        _plan_each(name for name in FIRST if name in available_planners())
        random_map((8, 8), 0.2, np.random.default_rng(0), (0, 0), (7, 7))  # the clustered generator's kernel
    else:
        _stack()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
