"""Random maps: the obstacle count, the start-goal path, and the compiled clustered generator
against the growth rule written out here in plain Python, draw for draw."""

import numpy as np
import pytest
from scipy import ndimage

from tnapf_sim.grid.random_maps import random_map


def grown_in_python(allowed, count, p_seed, rng):
    """The clustered rule as tnapf_sim.grid.random_maps states it, one draw at a time: with probability
    1 - p_seed the next obstacle is a frontier cell drawn without replacement (skipped if taken
    since), else a random allowed cell still free; every obstacle adds its free 4-neighbours."""
    h, w = allowed.shape
    blocked = np.zeros((h, w), bool)
    free = [tuple(rc) for rc in np.argwhere(allowed)]
    frontier = []
    for _ in range(count):
        cell = None
        if frontier and rng.random() >= p_seed:
            while frontier and cell is None:
                j = int(rng.integers(len(frontier)))
                frontier[j], frontier[-1] = frontier[-1], frontier[j]
                cand = frontier.pop()
                if allowed[cand] and not blocked[cand]:
                    cell = cand
        while cell is None:
            cand = free[int(rng.integers(len(free)))]
            if not blocked[cand]:
                cell = cand
        blocked[cell] = True
        r, c = cell
        for nr, nc in ((r, c + 1), (r + 1, c), (r, c - 1), (r - 1, c)):
            if 0 <= nr < h and 0 <= nc < w and allowed[nr, nc] and not blocked[nr, nc]:
                frontier.append((nr, nc))
    return blocked


def test_the_compiled_growth_draws_as_the_rule_in_python():
    from tnapf_sim.grid._random_maps_kernel import grow_clusters

    for i in range(300):
        rng = np.random.default_rng([3, i])
        h, w = (int(v) for v in rng.integers(1, 45, 2))
        allowed = rng.random((h, w)) < rng.uniform(0.5, 1.0)
        count = int(rng.integers(0, allowed.sum() + 1))
        p_seed = float(rng.choice([1.0, 0.5, 0.125, 0.01]))
        ours, theirs = np.random.default_rng([9, i]), np.random.default_rng([9, i])
        got = grow_clusters(allowed, count, p_seed, ours)
        assert np.array_equal(got, grown_in_python(allowed, count, p_seed, theirs)), i
        assert ours.random() == theirs.random(), i  # the generator is left where the rule leaves it


def test_the_compiled_growth_on_masks_with_no_or_one_allowed_cell_and_too_many_asked():
    from tnapf_sim.grid._random_maps_kernel import grow_clusters

    one = np.zeros((3, 4), bool)
    one[1, 2] = True
    for allowed, count in ((np.zeros((3, 4), bool), 0), (one, 0), (one, 1), (np.ones((1, 7), bool), 7)):
        ours, theirs = np.random.default_rng(2), np.random.default_rng(2)
        got = grow_clusters(allowed, count, 0.25, ours)
        assert np.array_equal(got, grown_in_python(allowed, count, 0.25, theirs))
        assert got.sum() == count and ours.random() == theirs.random()
    with pytest.raises(ValueError, match="more obstacles asked for than allowed cells"):
        grow_clusters(one, 2, 0.25, np.random.default_rng(0))


@pytest.mark.parametrize("generator", ["clustered", "uniform"])
def test_a_map_has_its_exact_ratio_free_ends_and_a_path(generator):
    for i in range(50):
        rng = np.random.default_rng([4, i])
        h, w = (int(v) for v in rng.integers(5, 40, 2))
        ratio = float(rng.uniform(0.0, 0.35))
        start, goal = (0, 0), (h - 1, w - 1)
        blocked, draws = random_map((h, w), ratio, rng, start, goal, generator=generator)
        assert blocked.sum() == round(ratio * h * w) and draws >= 1
        assert not blocked[start] and not blocked[goal]
        labels, _ = ndimage.label(~blocked)  # 4-connected: the forbid rule's reachability
        assert labels[start] == labels[goal] != 0


def test_the_same_generator_state_gives_the_same_map():
    maps = [random_map((30, 30), 0.3, np.random.default_rng(7), (0, 0), (29, 29))[0] for _ in range(2)]
    assert np.array_equal(*maps)
