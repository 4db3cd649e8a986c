"""The searches' exact work on real maps, pinned: any change to the open list's order shows here.

The counts follow from the documented order (lower F, then lower H, then lower cell index) and
were produced unchanged by the previous, lazily-deleting heap, so they belong to the order, not to
one heap implementation. The chain search's figures pin its candidate order (along the pose
vector, then left, then right; lower F, then lower H). Each row: (nodes searched, nodes expanded,
length in cells).
"""

import numpy as np
import pytest

from tests.planning.helpers import TNAPF_LEGACY_OPTIONS, distances, uniform_problems
from tnapf_sim.grid.movingai import read_map
from tnapf_sim.planning import plan

PINNED = {
    ("Boston_0_256", (9, 0), (254, 241)): [
        (14260, 13573, 379.529004),
        (2791, 1948, 386.600072),
        (1057, 1149, 438.055916),
        (40134, 47103, 546.984848),
    ],
    ("Boston_0_256", (227, 4), (7, 181)): [
        (31800, 31160, 379.156421),
        (35373, 34673, 400.771645),
        (6633, 9348, 739.121933),
        (3610, 3294, 593.582828),
    ],
    ("den312d", (8, 61), (72, 52)): [
        (1345, 1211, 115.970563),
        (1035, 885, 115.970563),
        (853, 1003, 139.669048),
        (307, 186, 141.811183),
    ],
    ("den312d", (11, 57), (67, 57)): [
        (1517, 1408, 113.656854),
        (1109, 970, 113.656854),
        (950, 1062, 133.59798),
        (471, 355, 132.669048),
    ],
}
RUNS = [
    ("astar", {"heuristic": "octile"}),
    ("astar", {"heuristic": "manhattan"}),
    ("tnapf", TNAPF_LEGACY_OPTIONS),  # the open list, with the earlier interpretation's options
    ("tnapf", {}),  # the paper's reading: the Figure 5 chain, whole regions, the supercover line
]


@pytest.mark.parametrize("name, start, goal", list(PINNED))
def test_search_work_on_moving_ai_maps_is_pinned(movingai_dir, name, start, goal):
    grid = read_map(movingai_dir / f"{name}.map")
    got = []
    for planner, options in RUNS:
        r = plan(grid, start, goal, planner=planner, **options)
        got.append((r.nodes_searched, r.nodes_expanded, round(r.length_cells, 6)))
    assert got == PINNED[(name, start, goal)]


def test_octile_astar_expands_the_cells_every_admissible_search_must():
    """With the consistent octile heuristic, every cell with g* + h below the optimum C* must be
    expanded by any unidirectional search that proves its path optimal with that heuristic
    (Dechter and Pearl, 1985), and A* expands no cell above C*. The bracket, from scipy's
    distances, is what the benchmark's account of the random map rests on: A*'s work there is the
    problem's, not the open list's."""
    for i, blocked, start, goal, policy in uniform_problems(17, 300, 48, 0.4):
        r = plan(blocked, start, goal, planner="astar", heuristic="octile", corner_cutting=policy)
        d = distances(blocked, [start], policy)[0]
        best = d[goal]
        if not np.isfinite(best):
            assert not r.success
            continue
        rows, cols = np.indices(blocked.shape)
        dr, dc = np.abs(rows - goal[0]), np.abs(cols - goal[1])
        f = d + np.maximum(dr, dc) + (np.sqrt(2.0) - 1.0) * np.minimum(dr, dc)
        below = int(np.count_nonzero(f < best - 1e-9))
        at_most = int(np.count_nonzero(f <= best + 1e-9))
        # The goal itself (f = C*) is the last cell taken from the open list.
        assert below + 1 <= r.nodes_expanded <= at_most, (i, policy, below, r.nodes_expanded, at_most)


def test_band_lists_reuse_dead_entries_without_changing_the_search():
    # 150 x 150 maps are banded (more than _BANDED_CELLS cells). With its default pool the octile
    # search allocates 540-570 list entries on these maps (measured); with 400 it must drop dead
    # entries from the lists to go on, and the work is still the same, cell for cell. With 4
    # entries its open cells cannot fit, and the kernel says so instead of writing past its pool.
    from tnapf_sim.planning._astar_kernel import _BANDED_CELLS, astar

    assert 152 * 152 > _BANDED_CELLS
    for i in range(3):
        rng = np.random.default_rng([41, i])
        blocked = (rng.random((150, 150)) < 0.25).astype(np.uint8)
        blocked[0, 0] = blocked[-1, -1] = 0
        for heur in (1, 2):
            args = (blocked, 0, 0, 149, 149, heur, 0, 10**9, np.sqrt(2.0))
            full, reused = astar(*args, 0), astar(*args, 400)
            assert full[0] == reused[0] and full[4] == reused[4] and full[2] == reused[2]
            assert np.array_equal(full[1], reused[1]) and np.array_equal(full[3], reused[3])
            if heur == 2:
                with pytest.raises(ValueError, match="pool exhausted"):
                    astar(*args, 4)
