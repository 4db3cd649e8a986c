"""Navigation runs as the experiments run them, and as the sweep engine's ``navigation`` job kind.

A :class:`~tnapf_sim.experiments.run_config.RunConfig` (what ``tnapf-sim run`` reads) becomes a
checked :class:`~tnapf_sim.nav.pipeline.NavigationRequest` with Table 3's rows (:func:`prepare`:
the world loaded and every setting checked, once); :func:`run_table3` runs it and adds what the
paper compares: the rows' overrides, TNAPF's "optimization effect" against its baseline and the
paper's own figures, in the form metrics.json has them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, fields
from typing import Any

from tnapf_sim.errors import UnknownOptionError, suggest
from tnapf_sim.experiments.run_config import RunConfig
from tnapf_sim.experiments.table3 import (
    BASELINE,
    DEFAULT_PLANNERS,
    PAPER_TABLE3,
    PROPOSED,
    ROW_OPTIONS,
    optimization_pct,
)
from tnapf_sim.nav.config import NavConfig
from tnapf_sim.nav.controllers import CONTROLLERS
from tnapf_sim.nav.observers import RunObserver
from tnapf_sim.nav.pipeline import NavigationRequest, NavigationRun, run_navigation
from tnapf_sim.sim import SimConfig
from tnapf_sim.sim.faults import FaultsConfig
from tnapf_sim.slam import GmappingConfig
from tnapf_sim.sweep.jobs import Job, canonical_json, register_kind
from tnapf_sim.world import WorldSpec


@dataclass
class Table3Run(NavigationRun):
    """A navigation run with Table 3's comparison: ``table`` is what metrics.json holds."""

    table: dict[str, Any] = field(default_factory=dict)


def planner_rows(planners: Sequence[str], overrides: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Each row's options: its Table 3 defaults (:data:`ROW_OPTIONS`) under the user's overrides.

    Raises:
        UnknownOptionError: overrides for a planner that is not run (with the closest name).
    """
    for name in overrides:
        if name not in planners:
            raise UnknownOptionError(
                f"options given for planner {name!r}, which is not run "
                f"(planners: {', '.join(planners)}){suggest(name, planners)}"
            )
    return {name: {**ROW_OPTIONS.get(name, {}), **overrides.get(name, {})} for name in planners}


def changed_options(name: str, given: dict[str, Any]) -> dict[str, Any]:
    """The options of ``given`` that change row ``name`` from its Table 3 settings (its
    :data:`ROW_OPTIONS` over the planner's defaults), compared as the planner reads them: one
    set to the value it has anyway (``tnapf.heuristic=manhattan``, the paper's) is no change."""
    from tnapf_sim.planning import resolve_options

    row = ROW_OPTIONS.get(name, {})
    before, after = resolve_options(name, row), resolve_options(name, {**row, **given})
    return {k: v for k, v in given.items() if k not in before or before[k] != after[k]}


def prepare(cfg: RunConfig, world: WorldSpec | None = None) -> NavigationRequest:
    """The checked request of one seed's run (``cfg.seed``); ``world`` when it is loaded already."""
    from tnapf_sim.world import load_world, resolve_world

    if world is None:
        world = load_world(resolve_world(cfg.world))
    grid = None
    if cfg.map is not None:
        from tnapf_sim.grid.rosmap import load_map

        grid = load_map(cfg.map)
        if grid.origin[2] != 0.0:
            from tnapf_sim.errors import InputFileError

            raise InputFileError(
                f"{cfg.map}: origin: the map's yaw is {grid.origin[2]:g}; the planning grid and its "
                "obstacle layer need an unrotated map (origin [x, y, 0])"
            )
    return NavigationRequest(
        world=world, planners=planner_rows(cfg.planners, cfg.planner_options), seed=cfg.seed, grid=grid,
        map_source=str(cfg.map or ""), navigation=cfg.navigation, sim=cfg.sim, slam=cfg.slam,
        faults=cfg.faults,
    )  # fmt: skip


def run_table3(
    request: NavigationRequest,
    overrides: dict[str, dict[str, Any]] | None = None,
    observer: RunObserver | None = None,
) -> Table3Run:
    """Run ``request`` and lay it out as Table 3: each row's ``overrides`` (what differs from the
    paper's settings), the optimization effect of TNAPF against the baseline row when both ran,
    and the paper's figures."""
    run = run_navigation(request, observer)
    for name, entry in run.metrics.planners.items():
        entry.overrides = changed_options(name, (overrides or {}).get(name, {}))
    table = run.metrics.to_json()
    rows = table["planners"]
    if BASELINE in rows and PROPOSED in rows:
        table["optimization_pct"] = optimization_pct(rows[BASELINE], rows[PROPOSED])
    table["paper"] = PAPER_TABLE3
    return Table3Run(**vars(run), table=table)


def run_config(
    cfg: RunConfig, world: WorldSpec | None = None, observer: RunObserver | None = None
) -> Table3Run:
    """One seed's Table 3 run of ``cfg`` (typed in, typed out)."""
    return run_table3(prepare(cfg, world), cfg.planner_options, observer)


def other_seeds(
    cfg: RunConfig, workers: int = 1, on_seed: Callable[[int, dict], None] | None = None
) -> list[dict[str, Any]]:
    """The metrics of every seed of ``cfg`` after the first, as jobs of the sweep engine (plain
    data): in this process with one worker, on an embedded Dask cluster with more; ``on_seed``
    is told each seed's metrics as they arrive. The jobs are made as the engine asks for them,
    so a run of many seeds starts at once.

    Raises:
        JobFailedError: a seed's run failed (its seed and error text).
    """
    from tnapf_sim.errors import JobFailedError
    from tnapf_sim.sweep.runner import run_jobs

    def arrived(record, _outcome):
        if record["status"] == "done" and on_seed is not None:
            on_seed(record["params"]["seed"], record["result"]["metrics"])

    jobs = (Job("navigation", config_params(cfg, cfg.seed + k)) for k in range(1, cfg.seeds))
    outcome = run_jobs(jobs, workers=workers, inline=workers == 1, on_record=arrived, raise_errors=True)
    failed = [r for r in outcome.records.values() if r["status"] != "done"]
    if failed:
        raise JobFailedError(f"seed {failed[0]['params']['seed']}: {failed[0]['error']}")
    return [r["metrics"] for r in outcome.results()]


# -- the sweep engine's navigation jobs -------------------------------------------------------------


def navigation_params(
    world: str,
    seed: int,
    planners: Sequence[str],
    planner_options: dict[str, dict[str, Any]],
    config: dict[str, Any],
    faults: dict[str, Any] | None = None,
    controller: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """The parameters of a navigation job; ``config`` is run-configuration data other than the
    world, seed, planners and their options (``navigation``, ``sim``, ``slam``, ``map``).
    ``controller`` (``{"name", "params"}``, a spec's controller axis) is kept only when given, so
    a job without one is the job it always was (same key)."""
    params = {
        "world": world,
        "seed": int(seed),
        "planners": list(planners),
        "planner_options": {k: dict(v) for k, v in planner_options.items()},
        "config": dict(config),
        "faults": dict(faults or {}),
    }
    if controller is not None:
        given = dict(controller.get("params") or {})
        params["controller"] = {"name": str(controller["name"]), "params": given}
    return params


#: The controller that reads its parameters from ``navigation.controller``; every other one
#: reads ``navigation.controller_params`` (see ``nav.controllers``).
PURE_PURSUIT = "regulated_pure_pursuit"
_DEFAULT_CONTROLLER = next(f.default for f in fields(NavConfig) if f.name == "controller_plugin")


def controller_section(name: str) -> str:
    """The ``navigation`` key that holds controller ``name``'s parameters."""
    return "controller" if CONTROLLERS.canonical(name) == PURE_PURSUIT else "controller_params"


def job_controller(params: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    """The controller a navigation job drives with, by canonical name, and the parameters it was
    given: the job's controller axis, or else what its run configuration sets."""
    if params.get("controller"):
        given = params["controller"]
        return CONTROLLERS.canonical(given["name"]), dict(given.get("params") or {})
    navigation = params.get("config", {}).get("navigation") or {}
    name = CONTROLLERS.canonical(str(navigation.get("controller_plugin", _DEFAULT_CONTROLLER)))
    return name, dict(navigation.get(controller_section(name)) or {})


def navigation_config(params: dict[str, Any]) -> RunConfig:
    """The RunConfig a navigation job runs with (checked: bad keys raise ConfigError)."""
    from tnapf_sim.config_tree import build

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
    if params.get("controller"):
        name, given = job_controller(params)
        navigation = dict(data.get("navigation") or {})
        navigation["controller_plugin"] = name
        navigation[controller_section(name)] = given
        data["navigation"] = navigation
    return build(RunConfig, data, "config")


def config_params(cfg: RunConfig, seed: int) -> dict[str, Any]:
    """The job parameters of ``cfg``'s run with ``seed`` (the inverse of :func:`navigation_config`)."""
    from tnapf_sim.config_tree import to_data

    data = to_data(cfg)
    own = {"world", "seed", "seeds", "planners", "planner_options", "faults"}
    config = {k: v for k, v in data.items() if k not in own}
    faults = data["faults"] if cfg.faults.any else None  # as a sweep's job has them
    return navigation_params(cfg.world, seed, cfg.planners, cfg.planner_options, config, faults)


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
#: The per-planner figures of a drive that metrics.json does not hold (the job's ``comparison``;
#: see ``nav.outcome.DriveOutcome.comparison_json``): curvature, jerk, control time per step.
NAVIGATION_COMPARISON_FIGURES = (
    "mean_curvature_per_m", "rms_jerk_mps3", "rms_angular_jerk_radps3", "control_time_mean_ms",
    "control_time_p90_ms", "control_steps",
)  # fmt: skip


class NavigationKind:
    """One navigation run (one world, one seed, one controller, every planner): ``{"metrics",
    "config", "comparison"}``, ``comparison`` holding each driven planner's
    :data:`NAVIGATION_COMPARISON_FIGURES`."""

    name = "navigation"
    coordinates = ("world", "variant", "faults", "controller", "controller_params", "planner")
    summarised = (
        "path_length_cm", "planning_time_s", "nodes_searched", "nodes_paper", "final_position_error_m",
        "mean_localization_error_m", "time_to_goal_s", "collisions", "driven_length_cm",
        "min_clearance_m", "cross_track_rmse_m", "mean_curvature_per_m", "rms_jerk_mps3",
        "control_time_mean_ms", "control_time_p90_ms",
    )  # fmt: skip
    success = "reached_goal"
    figures = (
        ("path_length_cm", "path_cm", 1.0), ("nodes_paper", "nodes_paper", 1.0),
        ("final_position_error_m", "final_err_m", 1.0), ("time_to_goal_s", "t_goal_s", 1.0),
    )  # fmt: skip

    def run(self, params: dict[str, Any]) -> dict[str, Any]:
        from tnapf_sim.config_tree import to_data

        cfg = navigation_config(params)
        run = run_config(cfg)
        comparison = {
            name: entry.drive.comparison_json()
            for name, entry in run.metrics.planners.items()
            if entry.drive is not None
        }
        return {"metrics": run.table, "config": to_data(cfg), "comparison": comparison}

    def _base(self, params: dict[str, Any], name: str) -> dict[str, Any]:
        campaign = params.get("campaign") or {}
        controller, controller_params = job_controller(params)
        return {
            "world": params["world"],
            "seed": params["seed"],
            "variant": canonical_json(params["planner_options"]),
            "faults": canonical_json(params.get("faults", {})),
            "controller": controller,
            "controller_params": canonical_json(controller_params),
            "planner": name,
            "options": canonical_json(params["planner_options"].get(name, {})),
            "fault": campaign.get("fault"),
            "severity": campaign.get("severity"),
        }

    def rows(self, params: dict[str, Any], result: dict[str, Any]) -> list[dict[str, Any]]:
        metrics = result["metrics"]
        comparison = result.get("comparison") or {}  # absent in records of earlier versions
        rows = []
        for name, entry in metrics["planners"].items():
            drive = entry.get("drive") or {}
            row = self._base(params, name)
            row.update({k: entry.get(k) for k in NAVIGATION_FIGURES})
            row.update({k: drive.get(k) for k in NAVIGATION_DRIVE_FIGURES})
            row.update({k: (comparison.get(name) or {}).get(k) for k in NAVIGATION_COMPARISON_FIGURES})
            if not drive:
                row["reached_goal"] = False
            row["drive_status"] = drive.get("status")
            row["end_time_s"] = drive.get("end_time_s")
            row["relocalizations"] = drive.get("relocalizations")
            row["map_f1"] = metrics["map"].get("f1")
            row["map_ate_m"] = metrics["map"].get("ate_m")
            rows.append(row)
        return rows

    def failed_rows(self, params: dict[str, Any]) -> list[dict[str, Any]]:
        return [{**self._base(params, name), "reached_goal": False} for name in params["planners"]]


NAVIGATION = register_kind(NavigationKind())


def run_world(
    world: WorldSpec,
    planners: Sequence[str] = DEFAULT_PLANNERS,
    seed: int = 0,
    grid=None,
    map_source: str = "",
    config: NavConfig | None = None,
    sim_config: SimConfig | None = None,
    slam_config: GmappingConfig | None = None,
    planner_options: dict[str, dict[str, Any]] | None = None,
    faults: FaultsConfig | None = None,
    observer: RunObserver | None = None,
) -> Table3Run:
    """Table 3 in ``world``, as a script or a test calls it: the rows ``planners`` with their Table
    3 defaults under ``planner_options``, mapped unless ``grid`` is given."""
    overrides = {k: dict(v) for k, v in (planner_options or {}).items()}
    request = NavigationRequest(
        world=world, planners=planner_rows(tuple(planners), overrides), seed=seed, grid=grid,
        map_source=map_source, navigation=config or NavConfig(), sim=sim_config or SimConfig(),
        slam=slam_config or GmappingConfig(), faults=faults or FaultsConfig(),
    )  # fmt: skip
    return run_table3(request, overrides, observer)
