"""A Moving AI scenario file against its optima: optimal A* and jump point search must reproduce
each, TNAPF must find a valid path for each (its suboptimality is measured), and Theta*'s any-angle
paths are measured against the grid optimum."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tnapf_sim.errors import TnapfError
from tnapf_sim.grid.movingai import read_map, read_scen
from tnapf_sim.planning import plan
from tnapf_sim.planning.validate import path_problem

#: How near an optimal A* length must be to the listed optimum.
TOLERANCE = 1e-6


def run(map_path: Path, scen_path: Path, limit: int | None = None, stride: int = 1) -> dict:
    grid = read_map(map_path)
    scenarios = read_scen(scen_path)[::stride][:limit]
    if not scenarios:
        raise TnapfError(f"{scen_path}: no scenario lines after the header")
    blocked = grid.blocked()
    # the scenario lines whose optimum a search did not reproduce (line, listed, found)
    astar_off: list[tuple[int, float, float]] = []
    worst = 0.0
    mismatches = 0
    invalid = 0
    ratios = []
    jps_mismatches = 0
    theta_ratios = []
    t_opt = t_tn = t_jps = t_theta = 0.0
    # The first call of each kernel loads (or compiles) it; keep that out of the search times.
    for name in ("astar", "tnapf", "jps", "theta_star"):
        plan(np.zeros((2, 2), bool), (0, 0), (1, 1), planner=name)
    for s in scenarios:
        if (s.height, s.width) != grid.shape:
            raise TnapfError(
                f"{scen_path}: scenario for a {s.width} x {s.height} map, map is {grid.width} x {grid.height}"
            )
        for what, cell in (("start", s.start), ("goal", s.goal)):
            if not (0 <= cell[0] < grid.height and 0 <= cell[1] < grid.width) or blocked[cell]:
                inside = 0 <= cell[0] < grid.height and 0 <= cell[1] < grid.width
                raise TnapfError(
                    f"{scen_path}: line {s.line}: the scenario's {what} (x {cell[1]}, y {cell[0]}) is "
                    f"{'on a blocked cell of' if inside else 'outside'} {map_path}"
                )
        opt = plan(grid, s.start, s.goal, planner="astar", heuristic="octile")
        tn = plan(grid, s.start, s.goal, planner="tnapf")
        jp = plan(grid, s.start, s.goal, planner="jps")
        th = plan(grid, s.start, s.goal, planner="theta_star")
        t_opt += opt.search_time_s
        t_tn += tn.search_time_s
        t_jps += jp.search_time_s
        t_theta += th.search_time_s
        jps_mismatches += abs(jp.length_cells - s.optimal_length) > TOLERANCE
        if s.optimal_length > 0 and th.success:
            theta_ratios.append(th.length_cells / s.optimal_length)
        err = abs(opt.length_cells - s.optimal_length)
        worst = max(worst, err)
        if err > TOLERANCE:
            mismatches += 1
            astar_off.append((s.line, s.optimal_length, opt.length_cells))
        if not tn.success or path_problem(blocked, tn.path, s.start, s.goal) is not None:
            invalid += 1
        elif s.optimal_length > 0:
            ratios.append(tn.length_cells / s.optimal_length)
    return {
        "map": str(map_path),
        "scenarios": len(scenarios),
        "optimal_mismatches": int(mismatches),
        "max_abs_error": worst,
        "optimal_mismatch_lines": astar_off,
        "tnapf_invalid": int(invalid),
        "tnapf_mean_suboptimality_pct": 100.0 * (float(np.mean(ratios)) - 1.0) if ratios else 0.0,
        "tnapf_max_suboptimality_pct": 100.0 * (float(np.max(ratios)) - 1.0) if ratios else 0.0,
        "astar_octile_time_s": t_opt,
        "tnapf_time_s": t_tn,
        "jps_mismatches": int(jps_mismatches),
        "jps_time_s": t_jps,
        "theta_star_mean_ratio": float(np.mean(theta_ratios)) if theta_ratios else 1.0,
        "theta_star_max_ratio": float(np.max(theta_ratios)) if theta_ratios else 1.0,
        "theta_star_time_s": t_theta,
    }
