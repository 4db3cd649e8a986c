"""The classic artificial potential field (Khatib), the method the paper's Figure 6 criticises:
attraction plus repulsion, followed downhill on the grid.

The potential of a cell is ``0.5 k_att d^2`` (``d`` its Euclidean distance to the goal, in cells)
plus, within ``influence`` cells of an obstacle, ``0.5 k_rep (1 / rho - 1 / influence)^2`` (``rho``
the distance from its centre to the nearest blocked cell's centre). From the start the robot
steps to the legal 8-neighbour of lowest potential while that is lower than where it stands; the
potential falls at every step, so no cell is visited twice and the walk ends on a finite map.

Where it ends short of the goal it has met one of the paper's three failures, told apart by
where it stalled:

- ``GOAL_UNREACHABLE_NEAR_OBSTACLE``: within ``influence`` of the goal, and the goal itself lies
  within ``influence`` of an obstacle (repulsion there outweighs attraction: Figure 6(c));
- ``TRAPPED``: among two or more separate obstacles within ``influence`` (a trap area: 6(b));
- ``LOCAL_MINIMUM``: anywhere else, typically in front of an obstacle on the line to the goal (6(a)).
"""

from __future__ import annotations

import time

import numpy as np
from scipy import ndimage

from tnapf_sim.planning._apf_kernel import descend
from tnapf_sim.planning._kernel_codes import CORNER_CODES
from tnapf_sim.planning._kernels_common import SQRT2
from tnapf_sim.planning.options import Option, choice, positive_float
from tnapf_sim.planning.problem import PlanningProblem
from tnapf_sim.planning.registry import register_planner
from tnapf_sim.planning.results import PlanResult, PlanStatus

_REASONS = {
    PlanStatus.LOCAL_MINIMUM: "the descent stalled in a local minimum of the potential",
    PlanStatus.TRAPPED: "the descent stalled in a trap among several obstacles",
    PlanStatus.GOAL_UNREACHABLE_NEAR_OBSTACLE: "the goal lies near an obstacle whose repulsion keeps the "
    "robot from it",
}


def potential_field(blocked: np.ndarray, goal: tuple[int, int], k_att: float, k_rep: float, influence: float):
    """The attractive plus repulsive potential of every cell (inf on obstacles)."""
    h, w = blocked.shape
    rr, cc = np.mgrid[0:h, 0:w]
    attraction = 0.5 * k_att * ((rr - goal[0]) ** 2 + (cc - goal[1]) ** 2)
    if blocked.any():
        rho = ndimage.distance_transform_edt(~blocked)
    else:
        rho = np.full(blocked.shape, np.inf)
    with np.errstate(divide="ignore"):
        near = (rho > 0) & (rho <= influence)
        repulsion = np.where(near, 0.5 * k_rep * (1.0 / np.where(near, rho, 1.0) - 1.0 / influence) ** 2, 0.0)
    return np.where(blocked, np.inf, attraction + repulsion), rho


def _failure(blocked, rho, stall, goal, influence) -> PlanStatus:
    near_goal = np.hypot(stall[0] - goal[0], stall[1] - goal[1]) <= influence
    if near_goal and rho[goal] <= influence:
        return PlanStatus.GOAL_UNREACHABLE_NEAR_OBSTACLE
    labels, _ = ndimage.label(blocked, structure=np.ones((3, 3), bool))
    h, w = blocked.shape
    reach = int(np.ceil(influence))
    r0, r1 = max(0, stall[0] - reach), min(h, stall[0] + reach + 1)
    c0, c1 = max(0, stall[1] - reach), min(w, stall[1] + reach + 1)
    rr, cc = np.mgrid[r0:r1, c0:c1]
    within = np.hypot(rr - stall[0], cc - stall[1]) <= influence
    regions = set(np.unique(labels[r0:r1, c0:c1][within]).tolist()) - {0}
    return PlanStatus.TRAPPED if len(regions) >= 2 else PlanStatus.LOCAL_MINIMUM


@register_planner(
    "apf",
    {
        "k_att": Option(1.0, positive_float, "attraction gain (potential 0.5 k_att d^2, d in cells)"),
        "k_rep": Option(100.0, positive_float, "repulsion gain (0.5 k_rep (1/rho - 1/influence)^2)"),
        "influence": Option(3.0, positive_float, "distance (cells) within which obstacles repel"),
        "corner_cutting": Option("forbid", choice(*CORNER_CODES), "the corner rule of a diagonal step"),
    },
    "classic artificial potential field: attraction plus repulsion, steepest descent (fails in minima)",
)
def apf(problem: PlanningProblem, k_att, k_rep, influence, corner_cutting) -> PlanResult:
    blocked, start, goal, resolution = problem.blocked, problem.start, problem.goal, problem.resolution
    t0 = time.perf_counter()
    field, rho = potential_field(blocked != 0, goal, k_att, k_rep, influence)
    path, evals = descend(field, blocked, start[0], start[1], goal[0], goal[1], CORNER_CODES[corner_cutting])
    elapsed = time.perf_counter() - t0
    end = (int(path[-1, 0]), int(path[-1, 1]))
    steps = np.abs(np.diff(path, axis=0)).sum(axis=1)
    length = float((steps == 1).sum() + SQRT2 * (steps == 2).sum())
    ok = end == tuple(goal)
    status = PlanStatus.OK if ok else _failure(blocked != 0, rho, end, goal, influence)
    details = {"stalled_at": None if ok else end, "walked": path, "potential": field}
    return PlanResult(
        success=ok,
        path=path if ok else np.empty((0, 2), np.int64),
        length_m=length * resolution if ok else float("inf"),
        length_cells=length if ok else float("inf"),
        nodes_searched=int(np.count_nonzero(evals)),
        nodes_expanded=len(path),
        time_s=0.0,
        planner="",
        reason="" if ok else _REASONS[status],
        status=status,
        search_counts=evals,
        details=details,
        search_time_s=elapsed,
        nodes_paper=int(evals.sum()),
    )
