"""Campaign jobs: what one job of a study computes, the table rows it gives, and the summary of many.

A :class:`Job` is plain data (its kind and JSON parameters), so it can be sent to any worker and
its key follows from its content alone. ``run_job`` is what a worker calls; ``job_rows`` turns a
job's result into rows of the results table (one per planner and run, or per map and planner for
Table 1), under the names metrics.json uses; ``summarize_rows`` gives per-group counts, success
rates and means with 95 % intervals. Nothing here knows how jobs are scheduled (that is
``tnapf_sim.sweep``).
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from tnapf_sim.experiments.stats import mean_ci

#: What a job can be: one navigation run (one world, one seed, every planner), or a chunk of
#: Table 1's maps of one obstacle ratio.
JOB_KINDS = ("navigation", "table1")
#: Bumped when a job's results change meaning, so a resumed study does not mix old results in.
RESULTS_VERSION = 1


def canonical_json(data: Any) -> str:
    return json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=True)


@dataclass(frozen=True)
class Job:
    """One unit of work: ``kind`` (see :data:`JOB_KINDS`) and the JSON ``params`` it depends on."""

    kind: str
    params: dict[str, Any]

    @property
    def key(self) -> str:
        """A name derived from the job's content: the same job has the same key on any machine."""
        material = canonical_json({"kind": self.kind, "params": self.params, "version": RESULTS_VERSION})
        return f"{self.kind}-{hashlib.sha256(material.encode()).hexdigest()[:20]}"


# -- navigation ------------------------------------------------------------------------------------


def navigation_params(
    world: str,
    seed: int,
    planners: Sequence[str],
    planner_options: dict[str, dict[str, Any]],
    config: dict[str, Any],
    faults: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """The parameters of a navigation job; ``config`` is run-configuration data other than the
    world, seed, planners and their options (``navigation``, ``sim``, ``slam``, ``map``)."""
    return {
        "world": world,
        "seed": int(seed),
        "planners": list(planners),
        "planner_options": {k: dict(v) for k, v in planner_options.items()},
        "config": dict(config),
        "faults": dict(faults or {}),
    }


def navigation_config(params: dict[str, Any]):
    """The RunConfig a navigation job runs with (checked: bad keys raise ConfigError)."""
    from tnapf_sim.config_tree import build
    from tnapf_sim.nav.run_config import RunConfig

    data = {
        **params["config"],
        "world": params["world"],
        "seed": params["seed"],
        "seeds": 1,
        "planners": params["planners"],
        "planner_options": params["planner_options"],
    }
    if params.get("faults"):
        if "faults" in params["config"]:
            raise ValueError("faults are set both in the job's config and its own faults key")
        data["faults"] = params["faults"]
    return build(RunConfig, data, "config")


def navigation_job(
    params: dict[str, Any], *, figure: bool = False, recorder=None, progress=None, log=None
) -> dict[str, Any]:
    """One navigation run. Returns ``{"metrics": ..., "config": ...}`` (metrics.json's run and the
    whole configuration it ran with) and, with ``figure``, what the run's figures and trajectory
    files are made from (``"figure"``: world, grid, costmap, paths, drives, mapping)."""
    from tnapf_sim.config_tree import to_data
    from tnapf_sim.nav.pipeline import run_navigation
    from tnapf_sim.world import load_world, resolve_world

    cfg = navigation_config(params)
    world = load_world(resolve_world(cfg.world))
    grid = None
    if cfg.map is not None:
        from tnapf_sim.grid.rosmap import load_map

        grid = load_map(cfg.map)
    run = run_navigation(
        world, cfg.planners, seed=cfg.seed, grid=grid, map_source=str(cfg.map or ""),
        config=cfg.navigation, sim_config=cfg.sim, slam_config=cfg.slam, recorder=recorder,
        planner_options=cfg.planner_options, progress=progress, log=log, faults=cfg.faults,
    )  # fmt: skip
    result: dict[str, Any] = {"metrics": run.metrics.to_json(), "config": to_data(cfg)}
    if figure:
        result["figure"] = {
            "world": world,
            "grid": run.grid,
            "costmap": run.costmap,
            "paths": run.paths,
            "drives": run.drives,
            "mapping": run.mapping,
        }
    return result


#: The per-planner figures of a navigation row, as metrics.json names them.
NAVIGATION_FIGURES = (
    "success", "status", "reason", "path_length_cm", "smoothed_length_cm", "planning_time_s",
    "nodes_searched", "nodes_expanded", "nodes_paper", "waypoints",
)  # fmt: skip
NAVIGATION_DRIVE_FIGURES = (
    "reached_goal", "collisions", "final_position_error_m", "mean_localization_error_m",
    "max_localization_error_m", "cross_track_rmse_m", "driven_length_cm", "time_to_goal_s",
    "min_clearance_m", "recoveries", "replans",
)  # fmt: skip


def _navigation_rows(params: dict[str, Any], result: dict[str, Any]) -> list[dict[str, Any]]:
    metrics = result["metrics"]
    rows = []
    for name, entry in metrics["planners"].items():
        drive = entry.get("drive") or {}
        row = {
            "world": params["world"],
            "seed": params["seed"],
            "variant": canonical_json(params["planner_options"]),
            "faults": canonical_json(params.get("faults", {})),
            "planner": name,
            "options": canonical_json(params["planner_options"].get(name, {})),
            "fault": (params.get("campaign") or {}).get("fault"),
            "severity": (params.get("campaign") or {}).get("severity"),
        }
        row.update({k: entry.get(k) for k in NAVIGATION_FIGURES})
        row.update({k: drive.get(k) for k in NAVIGATION_DRIVE_FIGURES})
        if not drive:
            row["reached_goal"] = False
        row["drive_status"] = drive.get("status")
        row["end_time_s"] = drive.get("end_time_s")
        row["relocalizations"] = drive.get("relocalizations")
        row["map_f1"] = metrics["map"].get("f1")
        row["map_ate_m"] = metrics["map"].get("ate_m")
        rows.append(row)
    return rows


# -- Table 1 ---------------------------------------------------------------------------------------


def table1_params(cfg_data: dict[str, Any], ratio_index: int, first: int, stop: int) -> dict[str, Any]:
    """A chunk of Table 1: maps ``first`` to ``stop - 1`` of one ratio (``cfg_data`` is a
    Table1Config as data, its worker count left out: it does not change a figure)."""
    data = {k: v for k, v in cfg_data.items() if k != "workers"}
    return {"table1": data, "ratio_index": int(ratio_index), "maps": [int(first), int(stop)]}


def table1_job(params: dict[str, Any]) -> dict[str, Any]:
    """Every planner on each map of the chunk: ``{"records": [...]}`` as Table 1's CSV has them."""
    from tnapf_sim.config_tree import build
    from tnapf_sim.experiments.table1 import Table1Config, run_map

    cfg = build(Table1Config, params["table1"], "table1")
    first, stop = params["maps"]
    return {"records": [run_map(cfg, params["ratio_index"], m) for m in range(first, stop)]}


def _table1_rows(params: dict[str, Any], result: dict[str, Any]) -> list[dict[str, Any]]:
    from tnapf_sim.config_tree import build
    from tnapf_sim.experiments.table1 import Table1Config, runs

    variant = params["table1"].get("tnapf_options", {})
    planners = runs(build(Table1Config, params["table1"], "table1"))
    rows = []
    for record in result["records"]:
        for label, (name, options) in planners.items():
            rec = record[label]
            rows.append({
                "ratio": record["ratio"],
                "map": record["map"],
                "variant": canonical_json(variant),
                "planner": label,
                "options": canonical_json({**options, **variant} if name == "tnapf" else options),
                "success": rec["success"],
                "path_length_cm": rec["length_cm"],
                "nodes_searched": rec["nodes_searched"],
                "nodes_expanded": rec["nodes_expanded"],
                "nodes_paper": rec["nodes_paper"],
                "search_time_s": rec["search_time_s"],
            })  # fmt: skip
    return rows


# -- every kind ------------------------------------------------------------------------------------


def run_job(job: Job, **hooks: Any) -> dict[str, Any]:
    """The result of one job (JSON data, plus ``figure`` arrays when asked for). ``hooks``
    (``figure``, ``recorder``, ``progress``) apply to navigation jobs run in this process."""
    if job.kind == "navigation":
        return navigation_job(job.params, **hooks)
    if job.kind == "table1":
        return table1_job(job.params)
    raise ValueError(f"unknown job kind {job.kind!r} (kinds: {', '.join(JOB_KINDS)})")


#: The columns a summary groups by. A job runs every planner with one combination of the spec's
#: option grid (its ``variant``), so rows of one planner under different variants are different
#: runs of the same maps and seeds: they are grouped apart, not pooled.
COORDINATES = {
    "navigation": ("world", "variant", "faults", "planner"),
    "table1": ("ratio", "variant", "planner"),
}
#: Columns a row may hold that depend on the machine's speed or on where it ran.
WALL_CLOCK_COLUMNS = frozenset({"planning_time_s", "search_time_s", "job_seconds", "worker"})


def job_rows(job: Job, record: dict[str, Any]) -> list[dict[str, Any]]:
    """The results-table rows of a finished or failed job record (see ``sweep.runner``): a failed
    job gives one row per planner it would have run, with its error text and no figures."""
    base = {"job": job.key, "kind": job.kind, "job_status": record["status"], "error": record.get("error")}
    if record["status"] == "done":
        rows = (_navigation_rows if job.kind == "navigation" else _table1_rows)(job.params, record["result"])
    elif job.kind == "navigation":
        p = job.params
        rows = [
            {"world": p["world"], "seed": p["seed"], "variant": canonical_json(p["planner_options"]),
             "faults": canonical_json(p.get("faults", {})), "planner": name,
             "options": canonical_json(p["planner_options"].get(name, {})), "reached_goal": False}
            for name in p["planners"]
        ]  # fmt: skip
    else:
        rows = [
            {"ratio": None, "map": None, "variant": None, "planner": None, "options": None, "success": False}
        ]
    return [{**base, **row} for row in rows]


def _number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


#: The figures summarised per group, by kind: (column, what a failed run counts as).
SUMMARISED = {
    "navigation": (
        "path_length_cm", "planning_time_s", "nodes_searched", "nodes_paper", "final_position_error_m",
        "mean_localization_error_m", "time_to_goal_s", "collisions",
    ),
    "table1": ("path_length_cm", "search_time_s", "nodes_searched", "nodes_paper"),
}  # fmt: skip


def summarize_rows(kind: str, rows: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per group of the study's coordinates: how many rows, how many jobs failed, the success
    rate (goal reached; for Table 1, a path found) and each figure's mean with its 95 % interval
    over the rows that have it."""
    groups: dict[tuple, list[dict[str, Any]]] = {}
    coords = COORDINATES[kind]
    for row in rows:
        if row["job_status"] != "done" and kind == "table1":
            continue  # a failed chunk has no planner rows to group
        groups.setdefault(tuple(row.get(c) for c in coords), []).append(row)
    out = []
    success = "reached_goal" if kind == "navigation" else "success"
    for group_key, members in groups.items():
        ok = sum(bool(r.get(success)) for r in members)
        entry: dict[str, Any] = dict(zip(coords, group_key, strict=True))
        entry.update(
            count=len(members),
            failed_jobs=sum(r["job_status"] != "done" for r in members),
            success_rate=ok / len(members),
        )
        for column in SUMMARISED[kind]:
            entry[column] = mean_ci([r[column] for r in members if _number(r.get(column))])
        out.append(entry)
    return out


def format_summary_table(kind: str, groups: Sequence[dict[str, Any]]) -> str:
    """The per-group summary as a text table (mean +- 95 % interval)."""
    coords = COORDINATES[kind]
    # (column, heading, scale)
    if kind == "navigation":
        figures = (("path_length_cm", "path_cm", 1.0), ("nodes_paper", "nodes_paper", 1.0),
                   ("final_position_error_m", "final_err_m", 1.0))  # fmt: skip
    else:
        figures = (("path_length_cm", "path_cm", 1.0), ("nodes_paper", "nodes_paper", 1.0),
                   ("search_time_s", "search_us", 1e6))  # fmt: skip

    def ci(d: dict, scale: float) -> str:
        return f"{d['mean'] * scale:.4g} +- {d['ci'] * scale:.2g}" if d["n"] else "-"

    table = [[*coords, "runs", "failed", "success", *(heading for _, heading, _ in figures)]]
    for entry in groups:
        table.append([
            *(str(entry[c]) for c in coords), str(entry["count"]), str(entry["failed_jobs"]),
            f"{100 * entry['success_rate']:.0f} %", *(ci(entry[f], scale) for f, _, scale in figures),
        ])  # fmt: skip
    widths = [max(len(row[i]) for row in table) for i in range(len(table[0]))]
    return "\n".join(
        "  ".join(cell.ljust(w) for cell, w in zip(row, widths, strict=True)).rstrip() for row in table
    )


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
