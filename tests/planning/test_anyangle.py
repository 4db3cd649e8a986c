"""Theta* and Lazy Theta* on 10,000 generated maps, each under a drawn corner rule, checked against
oracles of their own: scipy's component labelling for reachability, scipy's Dijkstra for the octile
optimum, and a segment test written here from geometry (which cell interiors a segment meets, which
cell corners it passes through) rather than by walking the grid as the kernel does."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.planning.helpers import OVER_OPTIMUM, optimum, reachable, uniform_problems
from tnapf_sim.planning import PlanStatus, plan

MAPS = 10_000
PLANNERS = ("theta_star", "lazy_theta_star")


def crossed_cells(a, b):
    """Cells (centres at integers, squares of side 1) whose open interior the segment a-b meets."""
    a = np.asarray(a, float)
    d = np.asarray(b, float) - a
    lo = np.floor(np.minimum(a, a + d) - 0.5).astype(int)
    hi = np.ceil(np.maximum(a, a + d) + 0.5).astype(int)
    rr, cc = np.meshgrid(np.arange(lo[0], hi[0] + 1), np.arange(lo[1], hi[1] + 1), indexing="ij")
    enter = np.zeros(rr.shape)
    leave = np.ones(rr.shape)
    for axis, centre in ((0, rr), (1, cc)):
        if d[axis] == 0:
            inside = np.abs(a[axis] - centre) < 0.5
            leave = np.where(inside, leave, -1.0)
        else:
            t1 = (centre - 0.5 - a[axis]) / d[axis]
            t2 = (centre + 0.5 - a[axis]) / d[axis]
            enter = np.maximum(enter, np.minimum(t1, t2))
            leave = np.minimum(leave, np.maximum(t1, t2))
    hit = leave - enter > 1e-9  # a segment through a corner only touches the cells beside it
    return list(zip(rr[hit].tolist(), cc[hit].tolist(), strict=True))


def corners_passed(a, b):
    """Cell corners (half-integer points) strictly inside the segment a-b, in exact arithmetic."""
    (ar, ac), (br, bc) = a, b
    dr, dc = br - ar, bc - ac
    out = []
    if dr == 0 or dc == 0:
        return out  # a segment along a row or column of centres never meets a corner
    for k in range(min(ar, br), max(ar, br)):
        # the row coordinate k + 1/2 is reached at t = (2k + 1 - 2 ar) / (2 dr)
        num = (2 * k + 1 - 2 * ar) * dc  # then the column is ac + num / (2 dr)
        twice_col = 2 * ac * dr + num  # 2 * dr * column
        if twice_col % dr == 0 and (twice_col // dr) % 2 == 1:
            out.append((k, (twice_col // dr - 1) // 2))  # the corner's lower-left cell
    return out


def segment_problem(blocked, a, b, policy):
    h, w = blocked.shape
    for r, c in crossed_cells(a, b):
        if not (0 <= r < h and 0 <= c < w) or blocked[r, c]:
            return f"segment {a}->{b} crosses cell {(r, c)}"
    for k, j in corners_passed(a, b):
        # the segment passes between two diagonal cells of the four around the corner; the other
        # two are beside it
        going_up_right = (b[0] - a[0]) * (b[1] - a[1]) > 0
        beside = [(k + 1, j), (k, j + 1)] if going_up_right else [(k, j), (k + 1, j + 1)]
        free = [not blocked[r, c] for r, c in beside]
        if (policy == "forbid" and not all(free)) or (policy == "allow_one" and not any(free)):
            return f"segment {a}->{b} passes the corner at {k + 0.5, j + 0.5} against {policy!r}"
    return None


def problems():
    return uniform_problems(17, MAPS, 31, 0.45)


@pytest.fixture(scope="module")
def outcomes():
    rows = []
    for i, blocked, start, goal, policy in problems():
        exists = reachable(blocked, start, goal, policy)
        best = optimum(blocked, start, goal, policy) if exists else math.inf
        results = {p: plan(blocked, start, goal, planner=p, corner_cutting=policy) for p in PLANNERS}
        rows.append((i, blocked, start, goal, policy, exists, best, results))
    return rows


def test_a_path_is_found_exactly_when_one_exists(outcomes):
    for i, _, _, _, policy, exists, _, results in outcomes:
        for name, r in results.items():
            assert r.success == exists, (i, name, policy)
            assert r.status == (PlanStatus.OK if exists else PlanStatus.NO_PATH), (i, name)


def test_every_segment_has_line_of_sight_under_the_corner_rule(outcomes):
    checked = 0
    for i, blocked, start, goal, policy, _, _, results in outcomes:
        for name, r in results.items():
            if not r.success:
                continue
            pts = [tuple(map(int, p)) for p in r.path]
            assert pts[0] == start and pts[-1] == goal, (i, name)
            for a, b in zip(pts, pts[1:], strict=False):
                problem = segment_problem(blocked, a, b, policy)
                assert problem is None, (i, name, problem)
                checked += 1
    assert checked > 20_000


def test_lengths_lie_between_the_straight_line_and_the_octile_optimum(outcomes):
    shorter = 0
    over = {name: 0 for name in PLANNERS}
    for i, _, start, goal, _, exists, best, results in outcomes:
        if not exists:
            continue
        for name, r in results.items():
            straight = math.dist(start, goal)
            pts = r.polyline
            assert r.length_cells == pytest.approx(
                float(np.sum(np.hypot(*np.diff(pts, axis=0).T))), rel=1e-12
            )
            assert straight - 1e-9 <= r.length_cells <= best * (1 + OVER_OPTIMUM[name]) + 1e-9, (i, name)
            shorter += r.length_cells < best - 1e-9
            over[name] += r.length_cells > best * (1 + 1e-9)
    assert shorter > 1000  # any-angle paths do cut the grid's corners
    # Theta* never exceeds the optimum here; Lazy Theta*'s fallback parent sometimes does
    assert over == {"theta_star": 0, "lazy_theta_star": 22}


def test_start_equal_to_goal_and_the_iteration_bound():
    blocked = np.zeros((5, 5), bool)
    for name in PLANNERS:
        same = plan(blocked, (2, 2), (2, 2), planner=name)
        assert same.success and same.length_cells == 0 and same.path.tolist() == [[2, 2]]
        bounded = plan(blocked, (0, 0), (4, 4), planner=name, max_expansions=2)
        assert bounded.status == PlanStatus.ITERATION_BOUND and not bounded.success
