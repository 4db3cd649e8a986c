"""Table 1 laid out for reading (the paper's rows beside ours) and as CSV, from the summary and
records of :mod:`tnapf_sim.experiments.table1`."""

from __future__ import annotations

from collections.abc import Sequence

from tnapf_sim.experiments.table1 import PAPER_MIN_SHORTENING_PCT
from tnapf_sim.stats import mean_pm


def format_table(summary: dict) -> str:
    """The paper's Table 1 layout, ours beside theirs, per obstacle ratio."""
    lines = [
        "optimization effect = how much lower TNAPF's figure is than the Manhattan A*'s, in % of the "
        "A*'s (positive: TNAPF lower; the paper's convention)"
    ]
    head = (
        f"{'obstacle ratio / planner':<28}{'search time (ms)':>20}{'path length (cm)':>20}"
        f"{'nodes (paper count)':>22}{'nodes (cells)':>18}{'gap to optimum %':>18}"
    )
    lines.append(head)
    lines.append("-" * len(head))

    def fmt(ci, scale=1.0, digits=2):
        # "-": nothing to compare, no run (or no pair of runs) succeeded
        return mean_pm(ci, f".{digits}f", sign="±", scale=scale)

    names = {
        "astar_manhattan": "A* (Manhattan, paper's)",
        "astar_octile": "A* (octile, optimal)",
        "global_planner": "ROS global_planner",
        "tnapf": "TNAPF (proposed)",
    }
    for entry in summary["ratios"]:
        lines.append(f"ratio {entry['ratio']:.2f}  ({entry['maps']} maps)")
        extra = {label: label for label in entry["planners"] if label not in names}
        for label, name in {**names, **extra}.items():
            p = entry["planners"].get(label)
            if p is None:
                continue
            lines.append(
                f"  {name:<26}{fmt(p['search_time_s'], 1e3, 4):>20}{fmt(p['length_cm']):>20}"
                f"{fmt(p['nodes_paper'], 1, 1):>22}{fmt(p['nodes_searched'], 1, 1):>18}"
                f"{fmt(p['gap_to_optimal_pct']):>18}"
            )
        o = entry["optimization_pct"]
        lines.append(
            f"  {'optimization effect % (ours)':<26}{fmt(o['time_pct']):>20}{fmt(o['length_pct']):>20}"
            f"{fmt(o['nodes_paper_pct'], 1, 1):>22}{fmt(o['nodes_pct'], 1, 1):>18}"
        )
        if "paper" in entry:
            pp = entry["paper"]
            for planner, name in (("astar", "A* (paper)"), ("tnapf", "proposed (paper)")):
                r = pp[planner]
                lines.append(
                    f"  {name:<26}{r['search_time_s'] * 1e3:>20.1f}{r['length_cm']:>20.2f}"
                    f"{r['nodes_searched']:>22.1f}"
                )
            po = pp["optimization_pct"]
            lines.append(
                f"  {'optimization effect % (paper)':<26}{po['time_pct']:>20.2f}{po['length_pct']:>20.2f}"
                f"{po['nodes_pct']:>22.1f}"
            )
        lines.append(
            f"  TNAPF shorter than Manhattan A* on {entry['tnapf_shorter_than_astar_pct']:.1f}% of maps, "
            f"at least {PAPER_MIN_SHORTENING_PCT} % shorter (the paper's smallest) on "
            f"{entry['tnapf_shorter_by_paper_min_pct']:.1f}%"
        )
    pa = summary["paper_averages"]
    lines.append(
        f"the paper's stated average effects (%): time {pa['time_pct']:.2f}, length {pa['length_pct']:.2f}, "
        f"nodes {pa['nodes_pct']:.2f}"
    )
    lines.append(
        "times in ms: the paper's of its MATLAB code, ours of the compiled search, so compare the % only; "
        "the paper's node counts are evaluations with repeats, as our paper count"
    )
    return "\n".join(lines)


def records_csv(records: Sequence[dict]) -> str:
    cols = ["success", "length_cm", "nodes_searched", "nodes_expanded", "nodes_paper", "search_time_s"]
    header = ["ratio", "map", "draws", "obstacles", "planner", *cols]
    rows = [",".join(header)]
    for r in records:
        for label in (k for k, v in r.items() if isinstance(v, dict) and "success" in v):
            rows.append(
                ",".join(
                    str(x)
                    for x in [
                        r["ratio"],
                        r["map"],
                        r["draws"],
                        r["obstacles"],
                        label,
                        *(r[label][c] for c in cols),
                    ]
                )
            )
    return "\n".join(rows) + "\n"
