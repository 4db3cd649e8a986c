"""Table 1 of the paper, reproduced: A* (Manhattan), optimal A* (octile) and TNAPF on 20 x 20 maps.

Each map is drawn from its own seed (``[seed, ratio index, map index]``), so results do not depend
on how the maps are split between worker processes (the runner of ``tnapf_sim.sweep``).
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import asdict, dataclass, field

import numpy as np

from tnapf_sim.grid.occupancy import OccupancyGrid
from tnapf_sim.grid.random_maps import GENERATORS, random_map
from tnapf_sim.planning import plan
from tnapf_sim.stats import mean_ci
from tnapf_sim.sweep.jobs import Job, canonical_json, register_kind

#: The paper's Table 1 rows, by obstacle ratio: (map, planner, search time s, length cm, nodes).
PAPER_ROWS = {
    0.15: [
        ("a", "astar", 3.275, 303.85, 288),
        ("a", "tnapf", 0.739, 292.12, 32),
        ("d", "astar", 2.818, 303.85, 256),
        ("d", "tnapf", 0.785, 286.27, 30),
    ],
    0.25: [
        ("b", "astar", 5.943, 321.42, 464),
        ("b", "tnapf", 1.106, 303.85, 48),
        ("e", "astar", 4.913, 327.28, 392),
        ("e", "tnapf", 1.110, 309.71, 44),
    ],
    0.35: [
        ("c", "astar", 4.903, 335.56, 368),
        ("c", "tnapf", 1.229, 315.56, 47),
        ("f", "astar", 6.947, 333.13, 496),
        ("f", "tnapf", 1.459, 309.71, 47),
    ],
}
#: The paper's stated averages over all maps (abstract): length, time, nodes reduction in %.
PAPER_AVERAGES = {"length_pct": 5.58, "time_pct": 77.05, "nodes_pct": 88.85}

#: Planner runs per map: label -> (planner name, options). The paper's Table 1 A* is the
#: 8-neighbour Manhattan one; global_planner (its Table 3 A*) is run on the same binary maps.
RUNS = {
    "astar_manhattan": ("astar", {"heuristic": "manhattan"}),
    "astar_octile": ("astar", {"heuristic": "octile"}),
    "global_planner": ("global_planner", {}),
    "tnapf": ("tnapf", {}),
}
#: The smallest shortening the paper reports on any Table 1 map (its map (a)), in %.
PAPER_MIN_SHORTENING_PCT = 3.86
BASELINE = "astar_manhattan"
OPTIMAL = "astar_octile"


@dataclass(frozen=True)
class Table1Config:
    """A Table 1 run: maps per obstacle ratio, the seed of the map draws, the map edge (cells),
    the ratios, the generator and its blob size, the cell size (m), timed calls per planner and
    map, worker processes, options over TNAPF's defaults (ablations), and more registered
    planners to run beside :data:`RUNS` with their defaults (``planners``, labelled by name)."""

    maps: int = 100
    seed: int = 0
    size: int = 20
    ratios: tuple[float, ...] = (0.15, 0.25, 0.35)
    generator: str = "clustered"
    blob_size: float = 8.0
    resolution: float = 0.1
    repeats: int = 5
    workers: int = 2
    tnapf_options: dict = field(default_factory=dict)
    planners: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        from tnapf_sim.planning.registry import planner_spec

        for name in self.planners:
            try:
                planner_spec(name)
            except KeyError as exc:  # UnknownPlannerError: the registered names, the closest one
                raise ValueError(f"planners: {exc}") from None
            if name in RUNS:
                raise ValueError(f"planners: {name!r} already runs in every Table 1")
        if self.maps < 1:
            raise ValueError(f"maps must be >= 1, got {self.maps}")
        if self.seed < 0:
            raise ValueError(f"seed must be >= 0, got {self.seed}")
        if not (self.blob_size >= 1 and math.isfinite(self.blob_size)):
            raise ValueError(f"blob_size must be a number of cells >= 1, got {self.blob_size:g}")
        if self.size < 2:
            raise ValueError(f"size must be >= 2, got {self.size}")
        if self.generator not in GENERATORS:
            raise ValueError(f"generator must be one of {', '.join(GENERATORS)}, got {self.generator!r}")
        if not self.ratios or any(not 0 <= r < 1 for r in self.ratios):
            raise ValueError(f"ratios must be numbers in [0, 1), got {self.ratios}")
        repeated = sorted({r for r in self.ratios if self.ratios.count(r) > 1})
        if repeated:
            # each ratio is one group of maps, table row and figure: a second would merge into it
            twice = ", ".join(f"{r:g}" for r in repeated)
            raise ValueError(f"ratios must differ, got {twice} more than once")
        if self.repeats < 1 or self.workers < 1:
            raise ValueError("repeats and workers must be >= 1")


def runs(cfg: Table1Config) -> dict[str, tuple[str, dict]]:
    """The planner runs of a Table 1: :data:`RUNS` and the config's extra planners."""
    return {**RUNS, **{name: (name, {}) for name in cfg.planners}}


def _timed_plan(grid, start, goal, name, options, repeats):
    plan(grid, start, goal, planner=name, **options)  # warm-up: caches, branch predictors
    results = [plan(grid, start, goal, planner=name, **options) for _ in range(repeats)]
    return results[0], statistics.median(r.search_time_s for r in results)


def make_map(cfg: Table1Config, ratio_index: int, map_index: int) -> tuple[OccupancyGrid, tuple, tuple, int]:
    """The map a run uses (grid, start, goal, generator draws): the same for any worker count."""
    ratio = cfg.ratios[ratio_index]
    rng = np.random.default_rng([cfg.seed, ratio_index, map_index])
    start, goal = (0, 0), (cfg.size - 1, cfg.size - 1)
    blocked, draws = random_map(
        (cfg.size, cfg.size), ratio, rng, start, goal, generator=cfg.generator, blob_size=cfg.blob_size
    )
    return OccupancyGrid.from_blocked(blocked, resolution=cfg.resolution), start, goal, draws


def figure10_results(cfg: Table1Config, ratio_index: int) -> tuple[OccupancyGrid, tuple, tuple, dict]:
    """The first map of a ratio planned by the paper's A* and by TNAPF, for the Figure 10 analogue."""
    grid, start, goal, _ = make_map(cfg, ratio_index, 0)
    results = {}
    for label in ("astar_manhattan", "tnapf"):
        name, options = RUNS[label]
        opts = {**options, **cfg.tnapf_options} if name == "tnapf" else options
        results[label] = plan(grid, start, goal, planner=name, **opts)
    return grid, start, goal, results


def run_map(cfg: Table1Config, ratio_index: int, map_index: int) -> dict:
    """Generate one map and run every planner on it; returns one record."""
    ratio = cfg.ratios[ratio_index]
    grid, start, goal, draws = make_map(cfg, ratio_index, map_index)
    blocked = grid.occupied
    record = {"ratio": ratio, "map": map_index, "draws": draws, "obstacles": int(blocked.sum())}
    for label, (name, options) in runs(cfg).items():
        opts = {**options, **cfg.tnapf_options} if name == "tnapf" else options
        res, t = _timed_plan(grid, start, goal, name, opts, cfg.repeats)
        rec = {
            "success": res.success,
            "length_cm": round(res.length_m * 100.0, 6),
            "nodes_searched": res.nodes_searched,
            "nodes_expanded": res.nodes_expanded,
            "nodes_paper": res.nodes_paper,
            "straight_steps": res.straight_steps,
            "diagonal_steps": res.diagonal_steps,
            "monotone": res.monotone,
            "search_time_s": t,
        }
        if name == "tnapf":
            rec.update({k: v for k, v in res.details.items() if isinstance(v, (int, bool))})
        record[label] = rec
    return record


#: Maps per job when Table 1 is split between workers.
CHUNK = 50


def table1_params(cfg_data: dict, ratio_index: int, first: int, stop: int) -> dict:
    """A chunk of Table 1: maps ``first`` to ``stop - 1`` of one ratio (``cfg_data`` is a
    Table1Config as data, its worker count left out: it does not change a figure)."""
    data = {k: v for k, v in cfg_data.items() if k != "workers"}
    return {"table1": data, "ratio_index": int(ratio_index), "maps": [int(first), int(stop)]}


class Table1Kind:
    """A chunk of Table 1's maps of one ratio, every planner on each: ``{"records": [...]}`` as
    Table 1's CSV has them."""

    name = "table1"
    coordinates = ("ratio", "variant", "planner")
    summarised = ("path_length_cm", "search_time_s", "nodes_searched", "nodes_paper")
    success = "success"
    figures = (
        ("path_length_cm", "path_cm", 1.0), ("nodes_paper", "nodes_paper", 1.0),
        ("search_time_s", "search_us", 1e6),
    )  # fmt: skip

    def run(self, params: dict) -> dict:
        from tnapf_sim.config_tree import build

        cfg = build(Table1Config, params["table1"], "table1")
        first, stop = params["maps"]
        return {"records": [run_map(cfg, params["ratio_index"], m) for m in range(first, stop)]}

    def rows(self, params: dict, result: dict) -> list[dict]:
        from tnapf_sim.config_tree import build

        variant = canonical_json(params["table1"].get("tnapf_options", {}))
        extra = params["table1"].get("tnapf_options", {})
        rows = []
        for record in result["records"]:
            for label, (name, options) in runs(build(Table1Config, params["table1"], "table1")).items():
                rec = record[label]
                rows.append({
                    "ratio": record["ratio"], "map": record["map"], "variant": variant, "planner": label,
                    "options": canonical_json({**options, **extra} if name == "tnapf" else options),
                    "success": rec["success"], "path_length_cm": rec["length_cm"],
                    "nodes_searched": rec["nodes_searched"], "nodes_expanded": rec["nodes_expanded"],
                    "nodes_paper": rec["nodes_paper"], "search_time_s": rec["search_time_s"],
                })  # fmt: skip
        return rows

    def failed_rows(self, params: dict) -> list[dict]:
        return [
            {"ratio": None, "map": None, "variant": None, "planner": None, "options": None, "success": False}
        ]


TABLE1 = register_kind(Table1Kind())


def table1_jobs(cfg: Table1Config, chunk: int = CHUNK) -> Iterator:
    """Table 1 as jobs of at most ``chunk`` maps of one ratio, in ratio then map order, made one
    at a time (a billion maps are twenty million jobs: the runner draws them as it needs them)."""
    from tnapf_sim.config_tree import to_data

    data = to_data(cfg)
    for ri in range(len(cfg.ratios)):
        for first in range(0, cfg.maps, chunk):
            yield Job("table1", table1_params(data, ri, first, min(first + chunk, cfg.maps)))


def job_count(cfg: Table1Config, chunk: int = CHUNK) -> int:
    """How many jobs :func:`table1_jobs` makes."""
    return len(cfg.ratios) * -(-cfg.maps // chunk)


def run_table1(cfg: Table1Config, progress: Callable[[int], None] | None = None) -> list[dict]:
    """All records, ordered by ratio then map index; ``cfg.workers`` > 1 runs the chunks on an
    embedded Dask cluster (the maps do not depend on which worker draws them)."""
    from tnapf_sim.sweep.runner import run_jobs

    def arrived(record, _outcome):
        if progress is not None and record["status"] == "done":
            progress(len(record["result"]["records"]))

    inline = cfg.workers == 1 or job_count(cfg) == 1
    outcome = run_jobs(table1_jobs(cfg), workers=cfg.workers, inline=inline, on_record=arrived)
    return [rec for result in outcome.results() for rec in result["records"]]


def _pct(base: float, new: float) -> float:
    return 100.0 * (base - new) / base if base > 0 else 0.0


def summarize(cfg: Table1Config, records: Sequence[dict]) -> dict:
    """Per-ratio means with 95% CIs, paired optimisation effects and gaps to the optimum."""
    by_ratio = []
    for ratio in cfg.ratios:
        recs = [r for r in records if r["ratio"] == ratio]
        entry: dict = {"ratio": ratio, "maps": len(recs), "planners": {}}
        for label in runs(cfg):
            ok = [r[label] for r in recs if r[label]["success"]]
            entry["planners"][label] = {
                "success_rate": len(ok) / len(recs),
                "search_time_s": mean_ci([r["search_time_s"] for r in ok]),
                "length_cm": mean_ci([r["length_cm"] for r in ok]),
                "nodes_searched": mean_ci([r["nodes_searched"] for r in ok]),
                "nodes_expanded": mean_ci([r["nodes_expanded"] for r in ok]),
                "nodes_paper": mean_ci([r["nodes_paper"] for r in ok]),
                "monotone_pct": 100.0 * float(np.mean([r["monotone"] for r in ok])) if ok else 0.0,
                "gap_to_optimal_pct": mean_ci(
                    [
                        100.0 * (r[label]["length_cm"] / r[OPTIMAL]["length_cm"] - 1.0)
                        for r in recs
                        if r[label]["success"] and r[OPTIMAL]["length_cm"] > 0
                    ]
                ),
            }
        pairs = [r for r in recs if r[BASELINE]["success"] and r["tnapf"]["success"]]
        entry["optimization_pct"] = {
            "time_pct": mean_ci(
                [_pct(r[BASELINE]["search_time_s"], r["tnapf"]["search_time_s"]) for r in pairs]
            ),
            "length_pct": mean_ci([_pct(r[BASELINE]["length_cm"], r["tnapf"]["length_cm"]) for r in pairs]),
            "nodes_pct": mean_ci(
                [_pct(r[BASELINE]["nodes_searched"], r["tnapf"]["nodes_searched"]) for r in pairs]
            ),
            "nodes_paper_pct": mean_ci(
                [_pct(r[BASELINE]["nodes_paper"], r["tnapf"]["nodes_paper"]) for r in pairs]
            ),
        }
        entry["tnapf_shorter_by_paper_min_pct"] = (
            100.0
            * float(
                np.mean(
                    [
                        _pct(r[BASELINE]["length_cm"], r["tnapf"]["length_cm"]) >= PAPER_MIN_SHORTENING_PCT
                        for r in pairs
                    ]
                )
            )
            if pairs
            else 0.0
        )
        tn = [r["tnapf"] for r in recs]
        entry["tnapf_modes"] = {
            k: mean_ci([t[k] for t in tn])
            for k in (
                "potential_field_steps",
                "three_neighbor_searches",
                "three_neighbor_expansions",
                "rotations",
                "full_expansion_fallbacks",
                "chain_backoffs",
                "rectangles_filled",
                "rectangles_rejected_cover",
                "rectangles_rejected_cut",
                "loops_removed",
            )
        }
        entry["tnapf_shorter_than_astar_pct"] = (
            100.0 * float(np.mean([r["tnapf"]["length_cm"] < r[BASELINE]["length_cm"] - 1e-9 for r in pairs]))
            if pairs
            else 0.0
        )
        entry["mean_draws_per_map"] = float(np.mean([r["draws"] for r in recs]))
        paper = PAPER_ROWS.get(ratio, [])
        if paper:
            entry["paper"] = _paper_summary(paper)
        by_ratio.append(entry)
    return {"config": asdict(cfg), "ratios": by_ratio, "paper_averages": PAPER_AVERAGES}


def _paper_summary(rows: Iterable[tuple]) -> dict:
    rows = list(rows)
    out: dict = {}
    for planner in ("astar", "tnapf"):
        sel = [r for r in rows if r[1] == planner]
        out[planner] = {
            "search_time_s": float(np.mean([r[2] for r in sel])),
            "length_cm": float(np.mean([r[3] for r in sel])),
            "nodes_searched": float(np.mean([r[4] for r in sel])),
        }
    # Effects recomputed from the paper's own rows: the printed effect columns are not all
    # consistent with the rows beside them.
    maps = sorted({r[0] for r in rows})
    eff = {"time_pct": [], "length_pct": [], "nodes_pct": []}
    for m in maps:
        a = next(r for r in rows if r[0] == m and r[1] == "astar")
        t = next(r for r in rows if r[0] == m and r[1] == "tnapf")
        eff["time_pct"].append(_pct(a[2], t[2]))
        eff["length_pct"].append(_pct(a[3], t[3]))
        eff["nodes_pct"].append(_pct(a[4], t[4]))
    out["optimization_pct"] = {k: float(np.mean(v)) for k, v in eff.items()}
    out["maps"] = maps
    return out
