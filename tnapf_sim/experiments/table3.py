"""The paper's Table 3 from navigation runs: the table, and statistics over seeds."""

from __future__ import annotations

import math

import numpy as np

from tnapf_sim.stats import mean_ci, mean_pm

#: Table 3's rows: the paper's A* (ROS global_planner on the cost grid), the paper's planner on
#: the same grid (lethal and inscribed cells blocked, as a replacement of global_planner's
#: expander sees them), and our optimal 8-neighbour A* for reference.
DEFAULT_PLANNERS = ("global_planner", "tnapf", "astar")
#: Options a Table 3 row runs with unless told otherwise: the reference A* is the optimal one.
ROW_OPTIONS = {"astar": {"heuristic": "octile"}}
#: The row the paper's planner is compared against, as in the paper, and the paper's planner.
BASELINE = "global_planner"
PROPOSED = "tnapf"

#: The paper's Table 3 (TurtleBot 2 in its 5.5 x 6 m corridor, ROS global_planner, 0.1 m grid).
PAPER_TABLE3 = {
    "global_planner": {"path_length_cm": 686.140, "planning_time_s": 6.785},
    "tnapf": {"path_length_cm": 658.698, "planning_time_s": 6.018},
    "optimization_pct": {"length": 3.999, "time": 11.304},
}


def optimization_pct(base: dict, proposed: dict) -> dict:
    """The paper's "optimization effect": how much lower the proposed figure is, in % of the base."""

    def pct(key: str) -> float | None:
        b, p = base.get(key), proposed.get(key)
        if b is None or p is None or not np.isfinite(b) or not np.isfinite(p) or b == 0:
            return None
        return 100.0 * (b - p) / b

    return {
        "length": pct("path_length_cm"),
        "time": pct("planning_time_s"),
        "nodes": pct("nodes_searched"),
        "nodes_paper": pct("nodes_paper"),
    }


#: Figures of a run that depend on the machine's speed (``time`` is inside ``optimization_pct``).
WALL_CLOCK = frozenset({"planning_time_s", "mapping_wall_time_s", "time"})


def without_wall_clock(metrics):
    """A run's metrics without the figures that depend on the machine's speed: what a
    regression compares and what the golden file holds."""
    if isinstance(metrics, dict):
        # the paper's own figures are constants, whatever their names
        return {
            k: v if k == "paper" else without_wall_clock(v) for k, v in metrics.items() if k not in WALL_CLOCK
        }
    if isinstance(metrics, (list, tuple)):
        return [without_wall_clock(v) for v in metrics]
    return metrics


ROW_NAMES = {
    "global_planner": "A* (ROS global_planner)",
    "tnapf": "proposed (TNAPF)",
    "astar": "A* (8-neighbour)",
}


def row_name(name: str, entry: dict | None = None) -> str:
    if name == "astar" and entry is not None:
        heuristic = entry.get("options", {}).get("heuristic", "manhattan")
        return "A* (octile, optimal)" if heuristic == "octile" else f"A* ({heuristic})"
    return ROW_NAMES.get(name, name)


def _f(value, fmt: str, missing: str = "-") -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return missing
    return format(value, fmt)


def _fault_lines(metrics: dict) -> list[str]:
    """What the faults did in each drive and what the robot did about it (nothing without faults)."""
    lines = []
    for name, p in metrics["planners"].items():
        d = p.get("drive") or {}
        events = d.get("fault_events") or []
        used = {k: v for k, v in (d.get("recovery_counts") or {}).items() if v}
        if not events and not used and not d.get("replans") and not d.get("relocalizations"):
            continue
        happened = "; ".join(f"{e['t_s']:.1f} s {e['event']}" for e in events) or "no events"
        done = ", ".join(f"{k} x{v}" for k, v in used.items()) or "none"
        lines.append(
            f"  {row_name(name, p)}: {happened}; replans {d.get('replans', 0)}, recoveries: {done}, "
            f"relocalisations {d.get('relocalizations', 0)}, ended at {d.get('end_time_s', 0.0):.1f} s"
        )
    return lines


def format_run(metrics: dict) -> str:
    """One run laid out like the paper's Table 3, our extra columns in a second block."""
    lines = []
    where = (
        "" if metrics["world"] == "corridor" else "; the paper's columns are its corridor's, for reference"
    )
    lines.append(
        f"Table 3 - world {metrics['world']}, seed {metrics['seed']} "
        f"(paper: TurtleBot 2, 5.5 x 6 m corridor{where})"
    )
    lines.append(
        f"{'':26}{'path length (cm)':>24}{'search time (s)':>24}{'nodes (paper count)':>20}"
        f"{'nodes (cells)':>14}"
    )
    lines.append(f"{'':26}{'paper':>12}{'ours':>12}{'paper':>12}{'ours':>12}{'ours':>20}{'ours':>14}")
    for name, p in metrics["planners"].items():
        paper = PAPER_TABLE3.get(name, {})
        lines.append(
            f"{row_name(name, p):26}{_f(paper.get('path_length_cm'), '.3f'):>12}"
            f"{_f(p.get('path_length_cm'), '.3f'):>12}{_f(paper.get('planning_time_s'), '.3f'):>12}"
            f"{_f(p.get('planning_time_s'), '.6f'):>12}{_f(p.get('nodes_paper'), 'd'):>20}"
            f"{_f(p.get('nodes_searched'), 'd'):>14}"
        )
    opt = metrics.get("optimization_pct")
    if opt:
        po = PAPER_TABLE3["optimization_pct"]
        lines.append(
            f"{'optimization effect (%)':26}{po['length']:>12.3f}{_f(opt['length'], '.3f'):>12}"
            f"{po['time']:>12.3f}{_f(opt['time'], '.3f'):>12}{_f(opt.get('nodes_paper'), '.1f'):>20}"
            f"{_f(opt['nodes'], '.1f'):>14}"
        )
        lines.append(f"{'':26}(TNAPF against {row_name(BASELINE)}, as in the paper)")
    lines.append("")
    drives = [p["drive"] for p in metrics["planners"].values() if p.get("drive")]
    # as wide as the longest outcome ("no (goal_unreachable)"), so the columns stay aligned
    width = max([8] + [len(f"no ({d['reason']})") + 1 for d in drives if not d["reached_goal"]])
    lines.append(
        f"{'drive':26}{'reached':>{width}}{'collisions':>11}{'final err (m)':>14}"
        f"{'loc err mean/max (m)':>22}{'x-track (m)':>12}{'driven (cm)':>12}{'time (s)':>9}"
        f"{'clearance (m)':>14}"
    )
    for name, p in metrics["planners"].items():
        d = p.get("drive")
        if not d:
            lines.append(f"{row_name(name, p):26}  not driven: {p.get('reason') or 'no path'}")
            continue
        reached = "yes" if d["reached_goal"] else f"no ({d['reason']})"
        lines.append(
            f"{row_name(name, p):26}{reached:>{width}}{d['collisions']:>11d}"
            f"{d['final_position_error_m']:>14.3f}"
            f"{d['mean_localization_error_m']:>12.3f} / {d['max_localization_error_m']:.3f}"
            f"{d['cross_track_rmse_m']:>12.3f}{d['driven_length_cm']:>12.1f}"
            f"{_f(d['time_to_goal_s'], '.2f'):>9}{d['min_clearance_m']:>14.3f}"
        )
    lines.extend(_fault_lines(metrics))
    lines.append("")
    lines.extend(_notes(metrics))
    return "\n".join(lines)


#: Below this occupied F1 against the world's ground truth, the printout warns that the map and
#: the world may not belong together.
POOR_MAP_F1 = 0.5


def _notes(metrics: dict) -> list[str]:
    """The lines under the tables: the map, the planning grid, what was changed from the paper's
    settings and how to read the times."""
    m = metrics["map"]
    lines: list[str] = []
    ate = (
        f", ATE {m['ate_m']:.3f} m (raw odometry {m['odometry_ate_m']:.3f} m)"
        if m.get("ate_m") is not None
        else ""
    )
    f1 = (
        f"occupied F1 {m['f1']:.3f}, free IoU {m['iou_free']:.3f}"
        if m.get("f1") is not None
        else "no ground truth"
    )
    lines.append(f"map: {m['source']} at {m['resolution']:g} m, {f1}{ate}")
    if m.get("f1") is not None and m["f1"] < POOR_MAP_F1:
        # a built map scores 0.99 on the shipped worlds; this low, the map is most likely another
        # world's, or its origin was moved
        lines.append(
            f"warning: the map agrees poorly with the world's ground truth (occupied F1 {m['f1']:.2f}): "
            "is it this world's map, with its origin?"
        )
    if m.get("route_finished") is False or m.get("mapping_collisions"):
        finished = m.get("route_finished") is not False
        ended = "reached its end" if finished else "did not reach the end of its route"
        lines.append(
            f"warning: the mapping drive {ended}, with {m.get('mapping_collisions') or 0} contact(s): "
            "the map may miss what it did not see"
        )
    c = metrics["costmap"]
    lines.append(
        f"planning grid {c['resolution']:g} m, inscribed radius {c['inscribed_radius_m']:g} m (robot "
        f"{c['robot_radius_m']:g} + padding {c['footprint_padding_m']:g}), inflation "
        f"{c['inflation_radius_m']:g} m, "
        f"smoothing {metrics['smoothing']}; times are medians of repeated calls after a warm-up"
    )
    if metrics["smoothing"] != "none":
        smoothed = [
            f"{row_name(name, p)} {p['smoothed_length_cm']:.1f}"
            for name, p in metrics["planners"].items()
            if p.get("smoothed_length_cm") is not None
        ]
        if smoothed:  # the table's lengths are the planners' own paths, as the paper compares them
            kind = metrics["smoothing"]
            lines.append(f"path length after {kind} smoothing (cm, driven): " + ", ".join(smoothed))
    changed = {name: p["overrides"] for name, p in metrics["planners"].items() if p.get("overrides")}
    if changed:
        lines.append(
            "planner options changed from the paper's: "
            + "; ".join(
                f"{name} " + ", ".join(f"{k}={v}" for k, v in opts.items()) for name, opts in changed.items()
            )
        )
    lines.append(
        "the paper's times are ROS seconds on a netbook, ours compiled: compare the % only; paper count: "
        "8 per 8-neighbour expansion, 4 per global_planner expansion, 3 per three-neighbour look"
    )
    return lines


def summarize_runs(runs: list[dict]) -> dict:
    """Statistics over seeds, per planner: counts, and means with 95 % t intervals."""
    summary: dict = {"seeds": [r["seed"] for r in runs], "planners": {}}
    names = list(runs[0]["planners"])
    for name in names:
        entries = [r["planners"][name] for r in runs]
        drives = [e["drive"] for e in entries if e.get("drive")]
        summary["planners"][name] = {
            "runs": len(entries),
            "planned": sum(bool(e["success"]) for e in entries),
            "reached_goal": sum(bool(d["reached_goal"]) for d in drives),
            "collisions": sum(d["collisions"] for d in drives),
            "path_length_cm": mean_ci(
                [e["path_length_cm"] for e in entries if e["path_length_cm"] is not None]
            ),
            "planning_time_s": mean_ci(
                [e["planning_time_s"] for e in entries if e["planning_time_s"] is not None]
            ),
            "nodes_searched": mean_ci(
                [e["nodes_searched"] for e in entries if e["nodes_searched"] is not None]
            ),
            "nodes_paper": mean_ci([e["nodes_paper"] for e in entries if e.get("nodes_paper") is not None]),
            "label": row_name(name, entries[0]),
            "final_position_error_m": mean_ci([d["final_position_error_m"] for d in drives]),
            "max_final_position_error_m": max((d["final_position_error_m"] for d in drives), default=None),
            "mean_localization_error_m": mean_ci([d["mean_localization_error_m"] for d in drives]),
            "max_localization_error_m": max((d["max_localization_error_m"] for d in drives), default=None),
            "time_to_goal_s": mean_ci(
                [d["time_to_goal_s"] for d in drives if d["time_to_goal_s"] is not None]
            ),
            "min_clearance_m": min((d["min_clearance_m"] for d in drives), default=None),
        }
    summary["map"] = {
        "f1": mean_ci([r["map"]["f1"] for r in runs if r["map"].get("f1") is not None]),
        "ate_m": mean_ci([r["map"]["ate_m"] for r in runs if r["map"].get("ate_m") is not None]),
    }
    opts = [r["optimization_pct"] for r in runs if r.get("optimization_pct")]
    if opts:
        summary["optimization_pct"] = {
            k: mean_ci([o[k] for o in opts if o.get(k) is not None])
            for k in ("length", "time", "nodes", "nodes_paper")
        }
    return summary


def format_summary(summary: dict) -> str:
    n = len(summary["seeds"])
    lines = [f"over {n} seeds ({summary['seeds'][0]}..{summary['seeds'][-1]}): mean +- 95 % CI"]
    lines.append(
        f"{'':26}{'reached':>9}{'collisions':>11}{'path (cm)':>18}{'nodes (paper)':>18}{'final err (m)':>18}"
        f"{'max final':>10}{'loc err (m)':>18}{'max loc':>9}"
    )
    for s in summary["planners"].values():

        def ci(d, fmt):
            return mean_pm(d, fmt)

        lines.append(
            f"{s['label']:26}{s['reached_goal']:>4d}/{s['runs']:<4d}{s['collisions']:>11d}"
            f"{ci(s['path_length_cm'], '.1f'):>18}{ci(s['nodes_paper'], '.1f'):>18}"
            f"{ci(s['final_position_error_m'], '.3f'):>18}{_f(s['max_final_position_error_m'], '.3f'):>10}"
            f"{ci(s['mean_localization_error_m'], '.3f'):>18}{_f(s['max_localization_error_m'], '.3f'):>9}"
        )
    if "optimization_pct" in summary:
        o = summary["optimization_pct"]
        lines.append(
            f"optimization effect of TNAPF vs {row_name(BASELINE)} (%): "
            + ", ".join(
                f"{k} {mean_pm(o[k], '.2f')}" for k in ("length", "time", "nodes", "nodes_paper") if o[k]["n"]
            )
        )
    return "\n".join(lines)
