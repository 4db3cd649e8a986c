"""Property tests over thousands of generated maps, for every planner and corner policy."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from tests.planning.helpers import optimum, reachable
from tnapf_sim.grid.random_maps import random_map
from tnapf_sim.planning import PlanStatus, plan
from tnapf_sim.planning.validate import path_length_cells, path_problem

POLICIES = ("forbid", "allow_one", "allow")


@st.composite
def problems(draw):
    """A map and two free cells, drawn so that hypothesis can shrink a failing map cell by cell."""
    h = draw(st.integers(2, 24))
    w = draw(st.integers(2, 24))
    density = draw(st.integers(0, 55))
    levels = draw(arrays(np.uint8, (h, w), elements=st.integers(0, 99)))
    blocked = levels < density
    free = [tuple(int(v) for v in cell) for cell in np.argwhere(~blocked)]
    if len(free) < 2:
        blocked[0, 0] = blocked[h - 1, w - 1] = False
        free = [(0, 0), (h - 1, w - 1)]
    start = draw(st.sampled_from(free))
    goal = draw(st.sampled_from([c for c in free if c != start]))
    return blocked, start, goal, draw(st.sampled_from(POLICIES))


@settings(max_examples=2500, deadline=None)
@given(problems())
def test_paths_are_legal_and_planners_agree_on_existence(problem):
    blocked, start, goal, policy = problem
    exists = reachable(blocked, start, goal, policy)  # scipy's component labelling
    results = {
        "manhattan": plan(blocked, start, goal, planner="astar", corner_cutting=policy),
        "octile": plan(blocked, start, goal, planner="astar", heuristic="octile", corner_cutting=policy),
        "dijkstra": plan(blocked, start, goal, planner="dijkstra", corner_cutting=policy),
        "tnapf": plan(blocked, start, goal, planner="tnapf", corner_cutting=policy),
        "jps": plan(blocked, start, goal, planner="jps", corner_cutting=policy),
    }
    for name, r in results.items():
        assert r.success == exists, name
        if exists:
            assert path_problem(blocked, r.path, start, goal, policy) is None, name
            assert abs(path_length_cells(r.path) - r.length_cells) < 1e-9, name
            assert r.nodes_searched == np.count_nonzero(r.search_counts)
        else:
            assert r.status == PlanStatus.NO_PATH and len(r.path) == 0
    if exists:
        # the optimum from scipy's Dijkstra on the move graph, not from another of our kernels
        best = optimum(blocked, start, goal, policy)
        assert abs(results["octile"].length_cells - best) < 1e-9
        assert abs(results["dijkstra"].length_cells - best) < 1e-9
        assert abs(results["jps"].length_cells - best) < 1e-9
        optimum_len = best
        assert results["manhattan"].length_cells >= optimum_len - 1e-9
        assert results["tnapf"].length_cells >= optimum_len - 1e-9
    # the any-angle planners find a path exactly when one exists, never longer than Theta*'s
    # measured bound and never shorter than the straight line; the classic field never claims a
    # path that is not there
    for name in ("theta_star", "lazy_theta_star", "apf"):
        r = plan(blocked, start, goal, planner=name, corner_cutting=policy)
        if name == "apf":
            assert not r.success or (exists and path_problem(blocked, r.path, start, goal, policy) is None)
            continue
        assert r.success == exists, name
        if exists:
            straight = float(np.hypot(*np.subtract(goal, start)))
            assert straight - 1e-9 <= r.length_cells <= 1.172 * optimum(blocked, start, goal, policy) + 1e-9
    tn = results["tnapf"].details
    assert tn["iterations"] <= tn["iteration_bound"]
    assert not (tn["virtual_obstacles"] & blocked).any()


@settings(max_examples=400, deadline=None)
@given(
    st.integers(0, 2**32 - 1), st.sampled_from([0.15, 0.25, 0.35]), st.sampled_from(["clustered", "uniform"])
)
def test_table1_maps_hit_the_ratio_and_keep_a_path(seed, ratio, generator):
    blocked, draws = random_map(
        (20, 20), ratio, np.random.default_rng(seed), (0, 0), (19, 19), generator=generator
    )
    assert blocked.sum() == round(ratio * 400) and draws >= 1
    assert not blocked[0, 0] and not blocked[19, 19]
    r = plan(blocked, (0, 0), (19, 19), planner="tnapf")
    assert r.success and path_problem(blocked, r.path, (0, 0), (19, 19)) is None


def test_iteration_bound_is_reported_not_hung():
    blocked = np.zeros((30, 30), bool)
    blocked[5:25, 15] = True
    for name, opt in (("astar", "max_expansions"), ("tnapf", "max_iterations")):
        r = plan(blocked, (15, 0), (15, 29), planner=name, **{opt: 3})
        assert not r.success and r.status == PlanStatus.ITERATION_BOUND
