"""plan()'s cheaper result packing and option checks behave as dataclasses.replace and a fresh
check would: new objects, every field kept, a bad option refused on every call."""

import dataclasses

import numpy as np
import pytest

from tnapf_sim.errors import UnknownOptionError
from tnapf_sim.planning import PlanResult, PlanStatus, plan, registry
from tnapf_sim.planning._kernel_codes import FOUND
from tnapf_sim.planning.registry import register_planner
from tnapf_sim.planning.results import _UNSEEN, kernel_result, replaced


def _result() -> PlanResult:
    blocked = np.zeros((6, 6), bool)
    blocked[1:5, 3] = True
    return plan(blocked, (0, 0), (5, 5), planner="astar", heuristic="octile")


def test_replaced_is_dataclasses_replace_on_a_new_object():
    r = _result()
    ours = replaced(r, planner="x", time_s=1.5)
    theirs = dataclasses.replace(r, planner="x", time_s=1.5)
    assert ours is not r and type(ours) is PlanResult
    for f in dataclasses.fields(PlanResult):
        a, b = getattr(ours, f.name), getattr(theirs, f.name)
        assert np.array_equal(a, b) if isinstance(a, np.ndarray) else a == b, f.name
    assert r.planner == "astar" and r.time_s != 1.5  # the original kept
    with pytest.raises(dataclasses.FrozenInstanceError):
        ours.planner = "y"  # still frozen
    with pytest.raises(TypeError, match="no field 'plannr'"):
        replaced(r, plannr="x")


def test_kernel_result_sets_every_field_as_the_constructor_would():
    path = np.array([[0, 0], [1, 1]], np.int64)
    evals = np.zeros((2, 2), np.int32)
    evals[1, 1] = 1
    ours = kernel_result(FOUND, path, 2**0.5, evals, 2, 0.1, 1e-6, {"k": 1}, 8)
    # and the mark that plan() has not seen it yet, which is no field
    assert set(vars(ours)) == {f.name for f in dataclasses.fields(PlanResult)} | {_UNSEEN}
    assert _UNSEEN not in vars(replaced(ours)) and _UNSEEN not in repr(ours)
    built = PlanResult(
        success=True, path=path, length_m=0.1 * 2**0.5, length_cells=2**0.5, nodes_searched=1,
        nodes_expanded=2, time_s=0.0, planner="", reason="", search_counts=evals, details={"k": 1},
        search_time_s=1e-6, nodes_paper=8, status=PlanStatus.OK,
    )  # fmt: skip
    for f in dataclasses.fields(PlanResult):
        a, b = getattr(ours, f.name), getattr(built, f.name)
        assert np.array_equal(a, b) if isinstance(a, np.ndarray) else a == b, f.name


def test_options_already_checked_are_still_refused_when_bad_and_told_apart_by_type():
    blocked = np.zeros((6, 6), bool)
    plan(blocked, (0, 0), (5, 5), planner="tnapf", rectangles=True)
    for _ in range(2):  # a refused value is never kept as checked
        with pytest.raises(UnknownOptionError, match="expected true or false, got 1"):
            plan(blocked, (0, 0), (5, 5), planner="tnapf", rectangles=1)  # equal to True as a key
        with pytest.raises(UnknownOptionError, match="no option 'heuristc'"):
            plan(blocked, (0, 0), (5, 5), planner="astar", heuristc="octile")
    # an unhashable value is checked each time rather than kept
    with pytest.raises(UnknownOptionError):
        plan(blocked, (0, 0), (5, 5), planner="astar", heuristic=["octile"])
    a = plan(blocked, (0, 0), (5, 5), planner="astar", heuristic="octile")
    b = plan(blocked, (0, 0), (5, 5), planner="astar", heuristic="octile")
    assert a.details == b.details == {"heuristic": "octile"} and a is not b


def test_plan_fills_a_fresh_result_in_but_copies_one_a_planner_returns_again(monkeypatch):
    monkeypatch.setattr(registry, "_REGISTRY", dict(registry._REGISTRY))
    kept = {}

    @register_planner("keeps_its_result", {}, "returns the same result on every call")
    def keeps(problem):
        if "r" not in kept:
            path = np.array([problem.start, problem.goal], np.int64)
            kept["r"] = kernel_result(FOUND, path, 1.0, np.zeros((2, 2), np.int32), 1, 1.0, 1e-6)
        return kept["r"]

    blocked = np.zeros((2, 2), bool)
    first = plan(blocked, (0, 0), (0, 1), planner="keeps_its_result")
    assert first.planner == "keeps_its_result" and first.straight_steps == 1 and _UNSEEN not in vars(first)
    time_first = first.time_s
    second = plan(blocked, (0, 0), (0, 1), planner="keeps_its_result")
    third = plan(blocked, (0, 0), (0, 1), planner="keeps_its_result")
    # the first call filled in the result it was given (nobody else had seen it); the later ones
    # copy it, so the result handed out first never changes afterwards
    assert first is kept["r"] and second is not first and third is not second
    assert first.time_s == time_first and second.straight_steps == 1
    # astar's own results are new objects, and none carries the mark out of plan()
    a = plan(blocked, (0, 0), (1, 1), planner="astar")
    b = plan(blocked, (0, 0), (1, 1), planner="astar")
    assert a is not b and _UNSEEN not in vars(a) and a.time_s > 0 and a.diagonal_steps == 1
