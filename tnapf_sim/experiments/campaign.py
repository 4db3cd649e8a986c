"""Fault campaigns: each fault axis swept over its severities, and where each planner breaks.

The jobs are navigation jobs (:mod:`tnapf_sim.experiments.navigation`) whose parameters say which
axis and severity they belong to (``campaign``); :func:`campaign_results` gathers their rows.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

from tnapf_sim.stats import mean_ci


def _number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


# -- fault campaigns -------------------------------------------------------------------------------

#: A planner's success rate below this marks the severity at which it breaks.
BREAKING_SUCCESS = 0.9


def campaign_results(axes: dict[str, list[float]], rows: Iterable[dict[str, Any]]) -> dict[str, Any]:
    """Per fault axis, world and planner: success rate, collisions, final error and recoveries at
    each severity, and the lowest severity at which the success rate falls below 90 % (None when
    it never does). A failed job counts as a drive that did not reach its goal."""
    cells: dict[tuple, list[dict[str, Any]]] = {}
    for row in rows:
        if row.get("fault") is None:
            continue
        cells.setdefault((row["fault"], row["world"], row["planner"], row["severity"]), []).append(row)
    out: dict[str, Any] = {"breaking_success_rate": BREAKING_SUCCESS, "faults": {}}
    for fault, levels in axes.items():
        per_world: dict[str, Any] = {}
        for (f, world, planner, _), _members in sorted(cells.items(), key=lambda kv: str(kv[0])):
            if f != fault:
                continue
            per_world.setdefault(world, {}).setdefault(planner, None)
        for world, planners in per_world.items():
            for planner in planners:
                points = []
                for level in levels:
                    members = cells.get((fault, world, planner, level), [])
                    if not members:
                        continue
                    points.append(_campaign_point(level, members))
                breaking = next((p["severity"] for p in points if p["success_rate"] < BREAKING_SUCCESS), None)
                planners[planner] = {"points": points, "breaks_at": breaking}
        out["faults"][fault] = {"severities": levels, "worlds": per_world}
    return out


def _campaign_point(level: float, members: list[dict[str, Any]]) -> dict[str, Any]:
    def numbers(column: str) -> list[float]:
        return [r[column] for r in members if _number(r.get(column))]

    return {
        "severity": level,
        "runs": len(members),
        "success_rate": sum(bool(r.get("reached_goal")) for r in members) / len(members),
        "collisions": int(sum(r.get("collisions") or 0 for r in members)),
        "final_error_m": mean_ci(numbers("final_position_error_m")),
        "recoveries": mean_ci(numbers("recoveries")),
        "end_time_s": mean_ci(numbers("end_time_s")),
        "statuses": _counts(r.get("drive_status") or r.get("status") or r["job_status"] for r in members),
    }


def _counts(values: Iterable[Any]) -> dict[str, int]:
    out: dict[str, int] = {}
    for v in values:
        out[str(v)] = out.get(str(v), 0) + 1
    return dict(sorted(out.items()))


def format_campaign(results: dict[str, Any]) -> str:
    """Each fault's success rate against severity per world and planner, and where each breaks."""
    lines = []
    for fault, data in results["faults"].items():
        levels = data["severities"]
        lines.append(f"{fault}: success rate at severity " + "  ".join(f"{v:g}" for v in levels))
        for world, planners in data["worlds"].items():
            for planner, entry in planners.items():
                by = {p["severity"]: p for p in entry["points"]}
                rates = "  ".join(f"{by[v]['success_rate']:.2f}" if v in by else "  - " for v in levels)
                coll = sum(p["collisions"] for p in entry["points"])
                breaks = "never" if entry["breaks_at"] is None else f"{entry['breaks_at']:g}"
                lines.append(
                    f"  {world:10} {planner:15} {rates}   collisions {coll}, below 90 % from: {breaks}"
                )
    return "\n".join(lines)
