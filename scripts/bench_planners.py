"""Time our compiled planners against pyastar2d (C++) and `pathfinding` (pure Python) in one run.

    pip install -e '.[bench]'
    python scripts/bench_planners.py [--scenarios 20] [--big-queries 3]

Problems: Moving AI maps (the hardest scenarios of each file) and a 1024 x 1024 random map.
Ours and `pathfinding` solve the same problem (octile costs, no corner cutting); pyastar2d solves an
easier one (unit diagonal cost, corner cutting allowed), so its ratio flatters it. Times are medians
of repeated calls after a warm-up; the figures printed are ratios against our optimal A*.
"""

from __future__ import annotations

import argparse
import functools
import importlib.util
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit

from tnapf_sim.experiments.table1 import Table1Config, make_map
from tnapf_sim.grid.movingai import read_map, read_scen
from tnapf_sim.planning import plan

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data" / "movingai"
sys.path.insert(0, str(ROOT))  # the tests' scipy oracle, so the account below uses the same one

from tests.planning.helpers import TNAPF_LEGACY_OPTIONS, distances  # noqa: E402
from tnapf_sim.planning._kernels_common import DC, DR, heuristic  # noqa: E402


def median_time(fn, repeats: int) -> float:
    fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def ours(blocked, s, g, planner, **opts):
    def run():
        r = plan(blocked, s, g, planner=planner, **opts)
        assert r.success or planner == "apf"  # the classic field stalls by design
        return r

    return run


def pyastar(weights, s, g):
    import pyastar2d

    def run():
        assert pyastar2d.astar_path(weights, s, g, allow_diagonal=True) is not None

    return run


def pathfinding_run(blocked, s, g):
    from pathfinding.core.diagonal_movement import DiagonalMovement
    from pathfinding.core.grid import Grid
    from pathfinding.finder.a_star import AStarFinder

    grid = Grid(matrix=(~blocked).astype(int).tolist())
    finder = AStarFinder(diagonal_movement=DiagonalMovement.only_when_no_obstacle)

    def run():
        grid.cleanup()
        path, _ = finder.find_path(grid.node(s[1], s[0]), grid.node(g[1], g[0]), grid)
        assert path

    return run


def bench_problem(name, blocked, queries, repeats, pf_queries):
    weights = np.where(blocked, np.inf, 1.0).astype(np.float32)
    contenders = {
        "ours astar octile": lambda s, g: ours(blocked, s, g, "astar", heuristic="octile"),
        "ours astar manhattan": lambda s, g: ours(blocked, s, g, "astar", heuristic="manhattan"),
        "ours tnapf": lambda s, g: ours(blocked, s, g, "tnapf"),
        "ours tnapf, earlier options": lambda s, g: ours(blocked, s, g, "tnapf", **TNAPF_LEGACY_OPTIONS),
        "ours tnapf, no rectangles": lambda s, g: ours(blocked, s, g, "tnapf", rectangles=False),
        "ours global_planner": lambda s, g: ours(blocked, s, g, "global_planner"),
        "ours jps": lambda s, g: ours(blocked, s, g, "jps"),
        "ours theta_star": lambda s, g: ours(blocked, s, g, "theta_star"),
        "ours lazy_theta_star": lambda s, g: ours(blocked, s, g, "lazy_theta_star"),
        "ours apf (fails in minima)": lambda s, g: ours(blocked, s, g, "apf"),
        "ours astar, pyastar2d's problem": lambda s, g: ours(
            blocked, s, g, "astar", heuristic="chebyshev", diagonal_cost=1.0, corner_cutting="allow"
        ),
        "pyastar2d (C++)": lambda s, g: pyastar(weights, s, g),
        "pathfinding (Python)": lambda s, g: pathfinding_run(blocked, s, g),
    }
    for label, module in (("pyastar2d (C++)", "pyastar2d"), ("pathfinding (Python)", "pathfinding")):
        if importlib.util.find_spec(module) is None:
            print(f"  {label}: not installed (pip install -e '.[bench]')")
            del contenders[label]
    times = {label: [] for label in contenders}
    # Every contender is timed on a query before the next query starts, so a slow spell of a
    # shared machine falls on all of them alike instead of on whichever ran then.
    for i, (s, g) in enumerate(queries):
        for label, make in contenders.items():
            if "pathfinding" in label:
                if i < pf_queries:
                    times[label].append(median_time(make(s, g), 1))
            else:
                times[label].append(median_time(make(s, g), repeats))
    rows = {label: (t, len(t)) for label, t in times.items()}
    base = rows["ours astar octile"][0]
    print(f"\n{name}: {blocked.shape[0]} x {blocked.shape[1]}, {len(queries)} queries")
    for label, (t, n) in rows.items():
        ratio = sum(t) / sum(base[:n])
        print(f"  {label:<32} total {sum(t) * 1e3:10.2f} ms over {n:>3} queries   {ratio:8.2f} x ours")
    return rows


def bench_table1(maps: int, repeats: int) -> dict:
    """TNAPF's search time on Table 1 maps with the paper's reading (the defaults) against the
    earlier options, each timed on a map before the next map, as ratios per obstacle ratio."""
    cfg = Table1Config(maps=maps)
    print(f"\nTable 1 maps ({maps} per ratio): compiled search time, mean per query")
    contenders = {
        "tnapf (defaults)": {},
        "tnapf (earlier options)": TNAPF_LEGACY_OPTIONS,
    }
    out = {}
    for ri, ratio in enumerate(cfg.ratios):
        times = {label: [] for label in contenders}
        base = []
        for mi in range(maps):
            grid, start, goal, _ = make_map(cfg, ri, mi)
            for label, opts in contenders.items():
                plan(grid, start, goal, planner="tnapf", **opts)
                runs = [plan(grid, start, goal, planner="tnapf", **opts) for _ in range(repeats)]
                times[label].append(statistics.median(r.search_time_s for r in runs))
            plan(grid, start, goal, planner="astar")
            base.append(
                statistics.median(
                    plan(grid, start, goal, planner="astar").search_time_s for _ in range(repeats)
                )
            )
        new, old = (float(np.mean(times[k])) for k in contenders)
        out[ratio] = new / old
        print(
            f"  ratio {ratio:.2f}: defaults {new * 1e6:6.1f} us, earlier options {old * 1e6:6.1f} us, "
            f"Manhattan A* {np.mean(base) * 1e6:6.1f} us; defaults / earlier = {new / old:.2f} (<= 1.5)"
        )
    return out


@njit
def queue_free_sweep(blocked, sr, sc, gr, gc, cells):
    """The A* kernel's work per cell (framed grid, corner rule, g, parent, heuristic, evaluation
    counts) with its open list replaced by a FIFO queue that costs nothing to order: a floor on the
    time of any search that expands `cells` cells this way. Returns the cells expanded."""
    h, w = blocked.shape
    fw = w + 2
    n = (h + 2) * fw
    inv_fw = 1.0 / fw
    state = np.full(n, 1, np.uint8)
    for r in range(h):
        for c in range(w):
            if blocked[r, c] == 0:
                state[(r + 1) * fw + c + 1] = 0
    offset = np.empty(8, np.int64)
    for k in range(8):
        offset[k] = DR[k] * fw + DC[k]
    g = np.empty(n)
    f = np.empty(n)
    parent = np.empty(n, np.int32)
    evals = np.zeros(n, np.int32)
    queue = np.empty(n, np.int64)
    start = (sr + 1) * fw + sc + 1
    g[start] = 0.0
    state[start] = 3
    queue[0] = start
    head, tail = 0, 1
    while head < tail and head < cells:
        u = queue[head]
        head += 1
        state[u] = 2
        ur = int((u + 0.5) * inv_fw) - 1
        uc = u - (ur + 1) * fw - 1
        for k in range(8):
            v = u + offset[k]
            sv = state[v]
            if sv == 1 or sv == 2:
                continue
            if k & 1:
                if state[u + DR[k] * fw] == 1 or state[u + DC[k]] == 1:
                    continue
                ng = g[u] + 1.4142135623730951
            else:
                ng = g[u] + 1.0
            evals[v] += 1
            if sv == 0 or ng < g[v]:
                g[v] = ng
                parent[v] = u
                f[v] = ng + heuristic(2, ur + DR[k], uc + DC[k], gr, gc)
                if sv == 0:
                    state[v] = 3
                    queue[tail] = v
                    tail += 1
    return head


def random_map_account(blocked, queries, rows) -> float | None:
    """Why no optimal search on our problem meets pyastar2d on the random map: the cells it must
    expand (scipy's distances), what bidirectional search would expand instead, and the time of
    expanding them with an open list that costs nothing."""
    print("\nrandom 1024 x 1024: the work the problem sets (cells; scipy's Dijkstra as the oracle)")
    h, w = blocked.shape
    rr, cc = np.indices((h, w))
    mask = blocked.astype(np.uint8)
    sweep, reference = [], []
    have_pyastar = "pyastar2d (C++)" in rows
    weights = np.where(blocked, np.inf, 1.0).astype(np.float32)

    def octile(p):
        dr, dc = np.abs(rr - p[0]), np.abs(cc - p[1])
        return np.maximum(dr, dc) + (np.sqrt(2.0) - 1.0) * np.minimum(dr, dc)

    for i, (s, g) in enumerate(queries):
        ds, dt = distances(blocked, [s, g], "forbid")
        best = ds[g]
        to_goal, to_start = octile(g), octile(s)
        must = int(np.count_nonzero(ds + to_goal < best - 1e-9))
        # MM (Holte et al., 2016) expands a cell forward only while g < C*/2, backward likewise.
        mm = int(np.count_nonzero((ds + to_goal < best) & (ds < best / 2))) + int(
            np.count_nonzero((dt + to_start < best) & (dt < best / 2))
        )
        bidijkstra = int(np.count_nonzero(ds < best / 2) + np.count_nonzero(dt < best / 2))
        r = plan(blocked, s, g, planner="astar", heuristic="octile")
        easy = plan(
            blocked, s, g, planner="astar", heuristic="chebyshev", diagonal_cost=1.0, corner_cutting="allow"
        )
        queue_free_sweep(mask, s[0], s[1], g[0], g[1], 10)
        # Timed here beside pyastar2d again, query by query, so the ratio is of one moment.
        sweep.append(median_time(functools.partial(queue_free_sweep, mask, *s, *g, must), 3))
        if have_pyastar:
            reference.append(median_time(pyastar(weights, s, g), 3))
        print(
            f"  query {i}: C* / octile h = {best / to_goal[s]:.3f}; f < C*: {must:,}; octile A* expanded "
            f"{r.nodes_expanded:,}; MM would {mm:,}, bidirectional Dijkstra {bidijkstra:,}; "
            f"A* on pyastar2d's problem expands {easy.nodes_expanded:,}"
        )
    if not have_pyastar:
        return None
    ratio = sum(sweep) / sum(reference)
    print(
        f"  as many cells through the A* kernel's per-cell work with a queue that costs nothing: "
        f"{sum(sweep) * 1e3:.1f} ms, {ratio:.2f} x pyastar2d's time"
    )
    return ratio


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenarios", type=int, default=20, help="hardest scenarios per Moving AI map")
    ap.add_argument("--pathfinding-scenarios", type=int, default=5)
    ap.add_argument("--big-queries", type=int, default=3)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--data", type=Path, default=DATA)
    ap.add_argument("--table1-maps", type=int, default=300, help="Table 1 maps per ratio (0: skip)")
    args = ap.parse_args()
    for name in ("tnapf", "astar", "global_planner", "jps", "theta_star", "lazy_theta_star", "apf"):
        plan(np.zeros((4, 4), bool), (0, 0), (3, 3), planner=name)
    plan(np.zeros((4, 4), bool), (0, 0), (3, 3), planner="tnapf", **TNAPF_LEGACY_OPTIONS)
    table1 = bench_table1(args.table1_maps, args.repeats) if args.table1_maps else {}
    summary = {}
    for m in ("Boston_0_256", "den312d", "arena"):
        grid = read_map(args.data / f"{m}.map")
        scen = sorted(read_scen(args.data / f"{m}.map.scen"), key=lambda s: -s.optimal_length)[
            : args.scenarios
        ]
        rows = bench_problem(
            m, grid.blocked(), [(s.start, s.goal) for s in scen], args.repeats, args.pathfinding_scenarios
        )
        summary[m] = rows
    rng = np.random.default_rng(0)
    blocked = rng.random((1024, 1024)) < 0.25
    queries = []
    while len(queries) < args.big_queries:
        s = tuple(int(v) for v in rng.integers(0, 64, 2))
        g = tuple(int(v) for v in 1023 - rng.integers(0, 64, 2))
        if (
            not blocked[s]
            and not blocked[g]
            and plan(blocked, s, g, planner="astar", heuristic="octile").success
        ):
            queries.append((s, g))
    # pathfinding takes about 3 s a query here; all of them are timed, as one query's ratio moved
    # from 26 to 44 between runs.
    summary["random1024"] = bench_problem(
        "random 1024 x 1024 (25% uniform)", blocked, queries, 3, len(queries)
    )
    queue_free = random_map_account(blocked, queries, summary["random1024"])

    b = summary["Boston_0_256"]
    print("\nfloors:")
    optimal = ("ours astar octile", "ours jps")
    for m, rows in summary.items():
        if "pyastar2d (C++)" not in rows:
            break
        best = min(optimal, key=lambda k: sum(rows[k][0]))
        r = sum(rows[best][0]) / sum(rows["pyastar2d (C++)"][0])
        print(f"  {m}: fastest optimal ({best[5:]}) / pyastar2d on its easier problem = {r:.2f} (floor <= 1)")
    if queue_free is not None:
        print(f"  random1024: the per-cell work alone, with a free open list / pyastar2d = {queue_free:.2f}")
    big = summary["random1024"]
    r = sum(big["ours tnapf"][0]) / sum(big["ours astar octile"][0])
    print(f"  random 1024: TNAPF / octile A* = {r:.2f} (floor: <= 2)")
    for ratio, r in table1.items():
        print(
            f"  Table 1 maps, ratio {ratio:.2f}: TNAPF defaults / earlier options = {r:.2f} (floor: <= 1.5)"
        )
    if "pyastar2d (C++)" in b:
        r = sum(b["ours astar octile"][0]) / sum(b["pyastar2d (C++)"][0])
        r2 = sum(b["ours astar, pyastar2d's problem"][0]) / sum(b["pyastar2d (C++)"][0])
        print(f"  Boston_0_256: ours (octile, no corner cutting) / pyastar2d = {r:.2f} (floor: <= 1.5)")
        print(f"  Boston_0_256: ours on pyastar2d's own problem / pyastar2d = {r2:.2f}")
    for m, rows in summary.items():
        if "pathfinding (Python)" in rows:
            t, n = rows["pathfinding (Python)"]
            ratio = sum(t) / sum(rows["ours astar octile"][0][:n])
            print(f"  {m}: pathfinding / ours = {ratio:.1f} (floor: >= 30)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
