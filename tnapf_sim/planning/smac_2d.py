"""Nav2's Smac Planner 2D (``smac_2d``), registered behind :func:`tnapf_sim.planning.plan`.

An 8-connected A* on the costmap: a move into a cell of cost ``c`` costs its length (1 or sqrt 2
cells) times ``1 + cost_travel_multiplier x c / 252``; the heuristic is the Euclidean distance to
the goal in cells; cells at or above 253 (and unknown ones unless ``allow_unknown``) are not
entered. When the goal cannot be reached exactly, the node nearest the goal by heuristic is
accepted if it lies within ``tolerance``. The path is then smoothed by Smac's simple smoother
(``smoother_*`` options), which never moves a point onto a cell above 252.

The compiled parts are in ``_smac_2d_kernel``; docs/planners.md says where this differs from Nav2.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from tnapf_sim.planning._kernel_codes import BOUND_HIT, NO_PATH
from tnapf_sim.planning._navfn_kernel import points_to_cells
from tnapf_sim.planning._smac_2d_kernel import (
    BEST_NODE,
    END_NODE,
    ITERATIONS,
    SLICE_CHECK,
    SLICE_EXHAUSTED,
    smac_2d_path,
    smac_2d_slice,
    smac_2d_state,
)
from tnapf_sim.planning.navfn import costmap_costs, non_negative_float
from tnapf_sim.planning.options import Option, boolean, non_negative_int, positive_float, positive_int
from tnapf_sim.planning.problem import PlanningProblem
from tnapf_sim.planning.registry import register_planner
from tnapf_sim.planning.results import PlanResult, kernel_result

#: Smac smooths only segments longer than this many poses.
MIN_SMOOTHED_POSES = 10
#: Every value of Smac's max_iterations / max_on_approach_iterations at or below 0 means "none".
UNBOUNDED = np.iinfo(np.int64).max


def _bound(value) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"expected an integer (0 or less: no bound), got {value!r}")
    return int(value)


_OPTIONS = {
    "tolerance": Option(
        0.125, non_negative_float, "m: the goal may be replaced by the best node this near to it"
    ),
    "cost_travel_multiplier": Option(
        2.0, non_negative_float, "weight of the cell cost in each move's cost (0: shortest path)"
    ),
    "allow_unknown": Option(True, boolean, "let the search enter unknown (255) cells"),
    "max_iterations": Option(1000000, _bound, "bound on expansions (0 or less: none)"),
    "max_on_approach_iterations": Option(
        1000, _bound, "expansions once within tolerance before the best node is taken (0 or less: none)"
    ),
    "max_planning_time": Option(2.0, positive_float, "s: the search returns its best within tolerance after"),
    "terminal_checking_interval": Option(5000, positive_int, "expansions between two looks at the clock"),
    "downsample_costmap": Option(False, boolean, "search a coarser costmap (each cell the max of its block)"),
    "downsampling_factor": Option(1, positive_int, "cells per side of a coarse cell when downsampling"),
    "smoother_max_iterations": Option(1000, non_negative_int, "smoother.max_iterations (0: no smoothing)"),
    "smoother_w_data": Option(0.2, non_negative_float, "smoother.w_data: pull toward the search's path"),
    "smoother_w_smooth": Option(0.3, non_negative_float, "smoother.w_smooth: pull toward the neighbours"),
    "smoother_tolerance": Option(1e-10, positive_float, "smoother.tolerance: summed change (m) that ends it"),
    "smoother_do_refinement": Option(True, boolean, "smoother.do_refinement: smooth the result again"),
    "smoother_refinement_num": Option(2, non_negative_int, "smoother.refinement_num: how many more times"),
}


def _downsample(costs: np.ndarray, factor: int) -> np.ndarray:
    """CostmapDownsampler: each coarse cell the highest cost of its block (edge blocks clipped)."""
    h, w = costs.shape
    hh, ww = -(-h // factor), -(-w // factor)
    padded = np.zeros((hh * factor, ww * factor), np.uint8)
    padded[:h, :w] = costs
    return padded.reshape(hh, factor, ww, factor).max(axis=(1, 3))


def _search(costs, start, goal, options):
    """createPath on a (coarse) cost grid: (end node or -1, parent links, iterations, the
    iteration bound, whether the time ran out, the visited mask)."""
    h, w = costs.shape
    flat = costs.ravel()
    s, t = start[0] * w + start[1], goal[0] * w + goal[1]
    # Smac looks at the clock before its first expansion; that look is made here only when the
    # kernel still has to be compiled (a fresh cache), so that compiling is not counted
    # (``overloads``, not ``signatures``: the latter hashes every type on each call, 17 us here)
    compiled = bool(smac_2d_slice.overloads)
    multiplier = np.float32(options["cost_travel_multiplier"])
    g, parent, visited, hi, hc, state, best_h, travel = smac_2d_state(
        flat, s, multiplier, options["allow_unknown"], not compiled
    )
    max_it = options["max_iterations"]
    approach = options["max_on_approach_iterations"]
    max_it = UNBOUNDED if max_it <= 0 else max_it
    approach = UNBOUNDED if approach <= 0 else approach
    tolerance = np.float32(options["tolerance"] / options["_resolution"])
    interval = options["terminal_checking_interval"]
    deadline = time.perf_counter() + options["max_planning_time"]
    timed_out = False
    # each slice returns at its next terminal check: at most max_it / interval + 2 slices
    while True:
        code = smac_2d_slice(
            travel, w, t, float(goal[1]), float(goal[0]), tolerance, max_it, approach, interval,
            g, parent, visited, hi, hc, state, best_h,
        )  # fmt: skip
        if code != SLICE_CHECK:
            break
        if state[ITERATIONS] == 0:
            deadline = time.perf_counter() + options["max_planning_time"]
        elif time.perf_counter() >= deadline:
            timed_out, code = True, SLICE_EXHAUSTED
            break
    end = int(state[END_NODE])
    if code == SLICE_EXHAUSTED:
        end = int(state[BEST_NODE]) if best_h[0] < tolerance else -1
    if end >= 0 and parent[end] < 0:
        end = -1  # backtracePath fails on a node without a parent
    return end, parent, int(state[ITERATIONS]), max_it, timed_out, visited.reshape(h, w).astype(np.int32)


@register_planner(
    "smac_2d",
    _OPTIONS,
    "Nav2's Smac Planner 2D: 8-connected cost-aware A* with Euclidean heuristic and simple smoother",
)
def smac_2d(problem: PlanningProblem, **options) -> PlanResult:
    start, goal, resolution = problem.start, problem.goal, problem.resolution
    downsample = options["downsample_costmap"] and options["downsampling_factor"] > 1
    factor = options["downsampling_factor"] if downsample else 1
    t0 = time.perf_counter()
    # the start's own cell is never looked at (it is expanded first), so it needs no clearing
    costs = costmap_costs(problem.costmap)
    fine_shape = costs.shape
    if factor > 1:
        costs = _downsample(costs, factor)
    s = (start[0] // factor, start[1] // factor)
    t = (goal[0] // factor, goal[1] // factor)
    details = {"downsampling_factor": factor, "timed_out": False, "smoother_converged": False}
    if s == t:
        # Smac answers a start and goal in one cell with the goal alone; the start is kept here so
        # that every path runs from the start to the goal
        points = np.array([start, goal], np.float64)[: 1 if start == goal else 2]
        iterations, evals = 0, np.zeros(fine_shape, np.int32)
        length = float(np.hypot(goal[0] - start[0], goal[1] - start[1]))
    else:
        end, parent, iterations, max_it, timed_out, evals = _search(
            costs, s, t, {**options, "_resolution": resolution * factor}
        )
        details["timed_out"] = timed_out
        if factor > 1:
            evals = np.kron(evals, np.ones((factor, factor), np.int32))[: fine_shape[0], : fine_shape[1]]
        if end < 0:
            code = BOUND_HIT if iterations >= max_it or timed_out else NO_PATH
            details["iterations"] = iterations
            result = kernel_result(
                code,
                np.empty((0, 2), np.int64),
                np.inf,
                evals,
                iterations,
                resolution,
                time.perf_counter() - t0,
                details,
                8 * iterations,
            )
            if timed_out:
                reason = f"max_planning_time {options['max_planning_time']:g} s ran out before the goal"
                result = dataclasses.replace(result, reason=reason)
            return result
        passes = 1 + (options["smoother_refinement_num"] if options["smoother_do_refinement"] else 0)
        points, details["smoother_converged"], length = smac_2d_path(
            parent,
            end,
            costs,
            factor,
            resolution * factor,
            MIN_SMOOTHED_POSES,
            options["smoother_w_data"],
            options["smoother_w_smooth"],
            options["smoother_tolerance"],
            options["smoother_max_iterations"],
            passes,
        )
        if factor > 1 and end == t[0] * costs.shape[1] + t[1]:
            # reached_goal_cell: the last pose is the goal's own (without downsampling it is already)
            points[-1] = goal
            length = float(np.sum(np.hypot(*np.diff(points, axis=0).T)))
    details["iterations"] = iterations
    # built whole (not kernel_result then replace): a dataclass copy costs as much as a small search
    return PlanResult(
        success=True,
        path=points_to_cells(points),
        length_m=length * resolution,
        length_cells=length,
        nodes_searched=int(np.count_nonzero(evals)),
        nodes_expanded=iterations,
        time_s=0.0,
        planner="",
        search_counts=evals,
        details=details,
        search_time_s=time.perf_counter() - t0,
        nodes_paper=8 * iterations,
        polyline=points,
    )
