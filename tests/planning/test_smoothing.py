"""Line-of-sight shortcutting, applied alike to every planner's path."""

import numpy as np
import pytest

from tnapf_sim.planning.smoothing import line_is_free, shortcut, smooth


def test_line_of_sight_counts_every_cell_the_segment_touches():
    blocked = np.zeros((5, 5), bool)
    assert line_is_free(blocked, (0, 0), (4, 4))
    blocked[2, 2] = True
    assert not line_is_free(blocked, (0, 0), (4, 4))
    # a segment through a corner between two diagonal obstacles touches both: not free
    corner = np.zeros((3, 3), bool)
    corner[0, 1] = corner[1, 0] = True
    assert not line_is_free(corner, (0, 0), (1, 1))
    assert line_is_free(blocked, (0, 0), (0, 4))


def test_shortcut_keeps_the_ends_drops_what_is_in_sight_and_never_crosses_an_obstacle():
    blocked = np.zeros((7, 7), bool)
    blocked[1:6, 3] = True
    path = np.array([(0, 0), (0, 1), (0, 2), (0, 3), (0, 4), (1, 5), (2, 5), (3, 5), (4, 5), (5, 5), (6, 6)])
    cut = shortcut(path, blocked)
    assert tuple(cut[0]) == (0, 0) and tuple(cut[-1]) == (6, 6)
    assert 2 < len(cut) < len(path)
    for a, b in zip(cut[:-1], cut[1:], strict=True):
        assert line_is_free(blocked, tuple(a), tuple(b))
    free = np.zeros((7, 7), bool)
    assert shortcut(path, free).tolist() == [[0, 0], [6, 6]]


def test_smooth_dispatches_and_rejects_unknown_methods():
    path = np.array([(0, 0), (0, 1), (0, 2)])
    blocked = np.zeros((3, 3), bool)
    assert smooth(path, blocked, "none").tolist() == path.tolist()
    assert smooth(path, blocked, "shortcut").tolist() == [[0, 0], [0, 2]]
    with pytest.raises(ValueError, match="unknown smoothing 'spline'"):
        smooth(path, blocked, "spline")
