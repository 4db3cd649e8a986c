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


def _touches(cell, a, b) -> bool:
    """Whether the closed segment a-b meets the closed square of ``cell`` (Liang-Barsky clipping):
    an oracle independent of the walk under test."""
    t0, t1 = 0.0, 1.0
    for p, d, centre in ((a[0], b[0] - a[0], cell[0]), (a[1], b[1] - a[1], cell[1])):
        lo, hi = centre - 0.5, centre + 0.5
        if d == 0:
            if not lo <= p <= hi:
                return False
            continue
        ta, tb = sorted(((lo - p) / d, (hi - p) / d))
        t0, t1 = max(t0, ta), min(t1, tb)
        if t0 > t1:
            return False
    return True


def test_line_of_sight_between_continuous_points_matches_exact_clipping():
    # global_planner's path is a polyline of fractional (row, col) points; the pipeline smooths
    # it as it is (run --smoothing shortcut had crashed on it)
    rng = np.random.default_rng(7)
    for _ in range(400):
        blocked = rng.random((9, 9)) < 0.15
        a, b = rng.uniform(0, 8, 2), rng.uniform(0, 8, 2)
        if rng.random() < 0.3:  # endpoints on cell centres, edges and corners too
            a, b = np.round(a * 2) / 2, np.round(b * 2) / 2
        expected = not any(blocked[r, c] for r in range(9) for c in range(9) if _touches((r, c), a, b))
        assert line_is_free(blocked, a, b) == expected, (a, b)


def test_shortcut_of_a_polyline_keeps_float_points_and_stays_in_free_cells():
    blocked = np.zeros((8, 8), bool)
    blocked[3:6, 4] = True
    line = np.array([(0.0, 0.0), (0.7, 1.3), (1.4, 2.6), (1.5, 4.0), (2.2, 5.1), (4.0, 5.6), (7.0, 7.0)])
    cut = shortcut(line, blocked)
    assert cut.dtype == float and cut[0].tolist() == [0.0, 0.0] and cut[-1].tolist() == [7.0, 7.0]
    assert 2 < len(cut) < len(line)
    for p, q in zip(line[:-1], line[1:], strict=True):  # the polyline itself is free
        assert line_is_free(blocked, p, q)
    for p, q in zip(cut[:-1], cut[1:], strict=True):
        assert line_is_free(blocked, p, q)


# Hand-worked corner cases. Between the centres of (0, 0) and (1, 1) the segment passes exactly
# through the corner shared by (0, 1) and (1, 0): 'forbid' needs both free, 'allow_one' one,
# 'allow' neither. From (0, 0) to (2, 2) it passes two corners, (0.5, 0.5) and (1.5, 1.5).
@pytest.mark.parametrize(
    ("walls", "a", "b", "expected"),
    [
        ([], (0, 0), (1, 1), {"forbid": True, "allow_one": True, "allow": True}),
        ([(0, 1)], (0, 0), (1, 1), {"forbid": False, "allow_one": True, "allow": True}),
        ([(1, 0)], (1, 1), (0, 0), {"forbid": False, "allow_one": True, "allow": True}),
        ([(0, 1), (1, 0)], (0, 0), (1, 1), {"forbid": False, "allow_one": False, "allow": True}),
        ([(1, 2), (2, 1)], (0, 0), (2, 2), {"forbid": False, "allow_one": False, "allow": True}),
        ([(1, 1)], (0, 0), (2, 2), {"forbid": False, "allow_one": False, "allow": False}),
        ([(0, 1)], (0, 0), (2, 1), {"forbid": True, "allow_one": True, "allow": True}),  # passed by
        ([(1, 0)], (0, 0), (2, 1), {"forbid": False, "allow_one": False, "allow": False}),  # crossed
        ([(0, 2)], (0.5, 0.5), (1.5, 1.5), {"forbid": True, "allow_one": True, "allow": True}),
        ([(1, 2)], (0.3, 0.3), (1.9, 1.9), {"forbid": False, "allow_one": True, "allow": True}),
        ([(1, 2), (2, 1)], (0.3, 0.3), (1.9, 1.9), {"forbid": False, "allow_one": False, "allow": True}),
    ],
)
def test_the_corner_rule_on_hand_worked_segments(walls, a, b, expected):
    blocked = np.zeros((3, 3), bool)
    for cell in walls:
        blocked[cell] = True
    got = {rule: line_is_free(blocked, a, b, corner_cutting=rule) for rule in expected}
    assert got == expected


def test_the_default_rule_is_forbid_and_out_of_grid_ends_are_not_free():
    corner = np.zeros((2, 2), bool)
    corner[0, 1] = True
    assert line_is_free(corner, (0, 0), (1, 1)) == line_is_free(corner, (0, 0), (1, 1), "forbid") is False
    assert not line_is_free(np.zeros((2, 2), bool), (0, 0), (2, 2), "allow")
    assert not line_is_free(np.zeros((2, 2), bool), (-0.7, 0.0), (1.0, 1.0), "allow")  # row -0.7: outside
