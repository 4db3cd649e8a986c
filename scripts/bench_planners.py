"""Planner speed: fresh random maps (the floors), pyastar2d's own problem, Moving AI maps, Table 1.

    pip install -e '.[bench]'
    python scripts/bench_planners.py random [--seed S] [--maps 20] [--densities 0.1,0.2,0.3,0.4]
        [--sizes 256,512,1024,2048] [--planners astar_manhattan,tnapf,jps,...]
    python scripts/bench_planners.py pyastar2d [--seed S] [--scenarios 20] [--maps 4] [--min-time 0.02]
    python scripts/bench_planners.py movingai [--scenarios 20] [--big-queries 3]
    python scripts/bench_planners.py table1 [--maps 300]

``random`` (the default) draws uniform random maps from a seed given on the command line, or from
a fresh one printed at the start so that a run can be repeated: 10-40 % obstacles, 256 to 2048
cells a side, per map one reachable query (corner to corner or edge to edge) and one whose goal is
sealed in a small pocket. It reports the distribution (median, 90th percentile, worst) of every
planner's time over octile A*'s on the same query, and TNAPF's length over the optimum, and checks
TNAPF's floors (90th percentile <= 1.5x, worst <= 3x, reachable and unreachable alike).

``pyastar2d`` poses pyastar2d's problem (unit diagonal cost, corner cutting, Chebyshev heuristic)
to our A* and to pyastar2d on Moving AI maps of every shipped family and on random maps, with the
expansions each tie rule among equal F would take. ``movingai`` is the per-map table of every
contender on our problem; ``table1`` splits TNAPF's time per query on Table 1 maps.

Timings are ratios against octile A* (or pyastar2d) timed on the same query just before, so a slow
spell of a shared machine falls on both.
"""

from __future__ import annotations

import argparse
import functools
import heapq
import importlib.util
import secrets
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit
from scipy import ndimage

from tnapf_sim.experiments.table1 import Table1Config, make_map
from tnapf_sim.grid.movingai import read_map, read_scen
from tnapf_sim.planning import plan

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data" / "movingai"
SHARED_DATA = ROOT.parent / "shared" / "data" / "movingai"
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


# ----------------------------------------------------------------------------------------------
# random: fresh maps, reachable and unreachable goals, distributions of ratios to octile A*

#: Every planner the random section can time, as plan() options (pyastar2d is its own).
RANDOM_CONTENDERS = {
    "astar_octile": ("astar", {"heuristic": "octile"}),
    "astar_manhattan": ("astar", {"heuristic": "manhattan"}),
    "dijkstra": ("dijkstra", {}),
    "tnapf": ("tnapf", {}),
    "jps": ("jps", {}),
    "theta_star": ("theta_star", {}),
    "lazy_theta_star": ("lazy_theta_star", {}),
    "global_planner": ("global_planner", {}),
    "astar_pyastar2d_rules": (
        "astar",
        {"heuristic": "chebyshev", "diagonal_cost": 1.0, "corner_cutting": "allow"},
    ),
}
DEFAULT_RANDOM = "astar_manhattan,tnapf,jps,theta_star,global_planner,astar_pyastar2d_rules,pyastar2d"
FOUR = ndimage.generate_binary_structure(2, 1)


def _component_cell(rng, labels, label, r0, c0, box, corner):
    """A random cell of component ``label`` in the box of side ``box`` at (r0, c0); if it has none
    there, the component's cell nearest ``corner``."""
    rr, cc = np.nonzero(labels[r0 : r0 + box, c0 : c0 + box] == label)
    if len(rr):
        i = int(rng.integers(len(rr)))
        return int(rr[i] + r0), int(cc[i] + c0)
    rr, cc = np.nonzero(labels == label)
    i = int(np.argmin(np.abs(rr - corner[0]) + np.abs(cc - corner[1])))
    return int(rr[i]), int(cc[i])


def draw_random_problem(rng, size, density, edge_to_edge):
    """A uniform random map (each cell blocked with probability ``density``), a reachable query
    in its largest component (corner to corner, or middle of the left edge to middle of the right
    one) and an unreachable one: the same start, the goal in a 3 x 3 pocket walled in near the far
    end. No corner cutting, so reachability is 4-connectivity. Returns (blocked, reachable query,
    pocket map, unreachable query)."""
    blocked = rng.random((size, size)) < density
    labels, _ = ndimage.label(~blocked, FOUR)
    counts = np.bincount(labels.ravel())
    counts[0] = 0
    big = int(np.argmax(counts))
    box = max(8, size // 16)
    if edge_to_edge:
        mid = size // 2 - box // 2
        s = _component_cell(rng, labels, big, mid, 0, box, (size // 2, 0))
        g = _component_cell(rng, labels, big, mid, size - box, box, (size // 2, size - 1))
    else:
        s = _component_cell(rng, labels, big, 0, 0, box, (0, 0))
        g = _component_cell(rng, labels, big, size - box, size - box, box, (size - 1, size - 1))
    pocket = blocked.copy()
    pr = int(rng.integers(size - box, size - 3))
    pc = int(rng.integers(size - box, size - 3))
    pocket[pr - 2 : pr + 3, pc - 2 : pc + 3] = True
    pocket[pr - 1 : pr + 2, pc - 1 : pc + 2] = False
    pocket[s] = False
    return blocked, (s, g), pocket, (s, (pr, pc))


def _timed(blocked, s, g, label, weights):
    """(wall time, result or None) of one call of contender ``label``."""
    if label == "pyastar2d":
        import pyastar2d

        t0 = time.perf_counter()
        pyastar2d.astar_path(weights, s, g, allow_diagonal=True)
        return time.perf_counter() - t0, None
    name, opts = RANDOM_CONTENDERS[label]
    r = plan(blocked, s, g, planner=name, **opts)
    return r.time_s, r


def _best(blocked, s, g, label, weights, repeats):
    """The fastest of ``repeats`` calls: (time, its result)."""
    return min((_timed(blocked, s, g, label, weights) for _ in range(repeats)), key=lambda x: x[0])


def _distribution(values):
    v = np.asarray(values, float)
    return float(np.median(v)), float(np.percentile(v, 90)), float(v.max())


def bench_random(args) -> int:
    seed = args.seed if args.seed is not None else secrets.randbits(32)
    print(f"random maps from seed {seed} (repeat with --seed {seed}); timings on this machine's load")
    densities = [float(x) for x in args.densities.split(",")]
    sizes = [int(x) for x in args.sizes.split(",")]
    labels = [x for x in args.planners.split(",") if x]
    for label in labels:
        if label != "pyastar2d" and label not in RANDOM_CONTENDERS:
            raise SystemExit(
                f"--planners: unknown {label!r}; expected some of {sorted(RANDOM_CONTENDERS)}, pyastar2d"
            )
    if "pyastar2d" in labels and importlib.util.find_spec("pyastar2d") is None:
        print("  pyastar2d: not installed (pip install -e '.[bench]'), left out")
        labels.remove("pyastar2d")
    for label in ["astar_octile", *labels]:  # compile before the clock runs
        if label != "pyastar2d":
            name, opts = RANDOM_CONTENDERS[label]
            plan(np.zeros((4, 4), bool), (0, 0), (3, 3), planner=name, **opts)
    failed = []
    for di, density in enumerate(densities):
        ratios = {}  # (label, kind, size) -> list of time ratios to octile A*
        base_times = {}  # (kind, size) -> list of octile A* times
        over = {}  # size -> TNAPF length / optimum
        for mi in range(args.maps):
            size = sizes[mi % len(sizes)]
            rng = np.random.default_rng([seed, di, mi])
            blocked, (s, g), pocket, (us, ug) = draw_random_problem(rng, size, density, mi % 2 == 1)
            for kind, grid, (qs, qg) in (("reachable", blocked, (s, g)), ("unreachable", pocket, (us, ug))):
                weights = np.where(grid, np.inf, 1.0).astype(np.float32)
                # at least two calls each: a kernel keeps its scratch between calls on maps of one
                # size, so the first call on a map whose size differs from the last pays the pages
                repeats = 3 if size <= 512 else 2
                # the baseline before and after the contenders, so a slow spell of the machine
                # during the query shows in both; the faster of the two is the baseline
                tb, rb = _best(grid, qs, qg, "astar_octile", None, repeats)
                times = {label: _best(grid, qs, qg, label, weights, repeats) for label in labels}
                tb = min(tb, _best(grid, qs, qg, "astar_octile", None, repeats)[0])
                base_times.setdefault((kind, size), []).append(tb)
                for label, (t, r) in times.items():
                    ratios.setdefault((label, kind, size), []).append(t / tb)
                    if kind == "reachable" and not rb.success:
                        raise RuntimeError(f"seed {seed} map {mi}: the reachable query has no path")
                    if kind == "unreachable" and rb.success:
                        raise RuntimeError(f"seed {seed} map {mi}: the pocket is not sealed")
                    if label == "tnapf" and kind == "reachable":
                        over.setdefault(size, []).append(r.length_cells / rb.length_cells)
        print(f"\ndensity {density:.0%}: {args.maps} maps, sizes {sizes}; time / octile A* on the same query")
        print(
            f"  {'planner':<24}{'goal':<12}{'size':>6}{'n':>4}{'median':>9}{'p90':>9}{'worst':>9}"
            "   octile A* median"
        )
        for kind in ("reachable", "unreachable"):
            for label in labels:
                for size in [*sizes, "all"]:
                    if size == "all":
                        vals = [v for sz in sizes for v in ratios.get((label, kind, sz), [])]
                        base = [v for sz in sizes for v in base_times.get((kind, sz), [])]
                    else:
                        vals = ratios.get((label, kind, size), [])
                        base = base_times.get((kind, size), [])
                    if not vals:
                        continue
                    med, p90, worst = _distribution(vals)
                    print(
                        f"  {label:<24}{kind:<12}{size!s:>6}{len(vals):>4}{med:9.2f}{p90:9.2f}{worst:9.2f}"
                        f"   {np.median(base) * 1e3:9.1f} ms"
                    )
        if over:
            allover = [v for sz in sizes for v in over.get(sz, [])]
            med, p90, worst = _distribution(allover)
            print(f"  TNAPF length / optimum (reachable): median {med:.3f}, p90 {p90:.3f}, worst {worst:.3f}")
        if "tnapf" in labels:
            for kind in ("reachable", "unreachable"):
                vals = [v for sz in sizes for v in ratios.get(("tnapf", kind, sz), [])]
                med, p90, worst = _distribution(vals)
                ok = p90 <= 1.5 and worst <= 3.0
                if not ok:
                    failed.append((density, kind))
                print(
                    f"  floor, TNAPF / octile A*, {kind}: p90 {p90:.2f} (<= 1.5), worst {worst:.2f} (<= 3): "
                    f"{'met' if ok else 'NOT MET'}"
                )
    print(f"\nseed {seed}: TNAPF floors {'met' if not failed else 'not met at ' + repr(failed)}")
    return 0 if not failed else 1


# ----------------------------------------------------------------------------------------------
# pyastar2d: the same problem as pyastar2d (unit diagonal cost, corner cutting, Chebyshev)

PYASTAR_RULES = {"heuristic": "chebyshev", "diagonal_cost": 1.0, "corner_cutting": "allow"}
#: Tie rules among equal F for the expansion count: ours (lower H, i.e. larger G, then lower
#: cell index), plain (lower cell index only) and the opposite (larger H, i.e. smaller G).
TIE_RULES = ("larger g", "cell index", "smaller g")


@njit(cache=False)
def _expansions_under_tie_rule(blocked, sr, sc, gr, gc, rule):
    """Cells an A* with unit steps in 8 directions (corner cutting allowed) and the Chebyshev
    heuristic expands before it takes the goal, when equal F values go to the larger G (rule 0),
    to the lower cell index (rule 1) or to the smaller G (rule 2); F and H are whole numbers on
    this problem, so each rule is one integer key in a binary heap (lazy deletion). Rule 0 is the
    order of our A* kernel, whose count it must reproduce."""
    h, w = blocked.shape
    n = h * w
    g = np.full(n, 1 << 40, np.int64)
    closed = np.zeros(n, np.bool_)
    span = 1 << 22
    while span < n:
        span <<= 1
    heap = [np.int64(0)]
    heap.pop()
    s = sr * w + sc
    t = gr * w + gc
    g[s] = 0
    h0 = max(abs(sr - gr), abs(sc - gc))
    tie = h0 if rule == 0 else (0 if rule == 1 else 8191 - h0)
    heapq.heappush(heap, ((h0 * 8192 + tie) * span) + s)
    expanded = 0
    while len(heap) > 0:
        key = heapq.heappop(heap)
        u = key % span
        if closed[u]:
            continue
        closed[u] = True
        expanded += 1
        if u == t:
            return expanded
        ur = u // w
        uc = u - ur * w
        for k in range(8):
            vr = ur + DR[k]
            vc = uc + DC[k]
            if vr < 0 or vr >= h or vc < 0 or vc >= w or blocked[vr, vc]:
                continue
            v = vr * w + vc
            if closed[v] or g[u] + 1 >= g[v]:
                continue
            g[v] = g[u] + 1
            hv = max(abs(vr - gr), abs(vc - gc))
            tie = hv if rule == 0 else (0 if rule == 1 else 8191 - hv)
            heapq.heappush(heap, (((g[v] + hv) * 8192 + tie) * span) + v)
    return -1


def _pyastar_queries(rng, blocked, count):
    """``count`` reachable queries (8-connectivity, as corner cutting allows): far corners and edges."""
    labels, _ = ndimage.label(~blocked, ndimage.generate_binary_structure(2, 2))
    counts = np.bincount(labels.ravel())
    counts[0] = 0
    big = int(np.argmax(counts))
    size = blocked.shape[0]
    box = max(8, size // 16)
    out = []
    for i in range(count):
        if i % 2:
            mid = size // 2 - box // 2
            s = _component_cell(rng, labels, big, mid, 0, box, (size // 2, 0))
            g = _component_cell(rng, labels, big, mid, size - box, box, (size // 2, size - 1))
        else:
            s = _component_cell(rng, labels, big, 0, 0, box, (0, 0))
            g = _component_cell(rng, labels, big, size - box, size - box, box, (size - 1, size - 1))
        out.append((s, g))
    return out


def bench_pyastar2d(args) -> int:
    if importlib.util.find_spec("pyastar2d") is None:
        raise SystemExit("pyastar2d is not installed: pip install -e '.[bench]'")
    import pyastar2d

    seed = args.seed if args.seed is not None else secrets.randbits(32)
    print(f"pyastar2d's problem (unit diagonals, corner cutting, Chebyshev); random maps from seed {seed}")
    print(
        f"times: our plan() / pyastar2d.astar_path(), the fastest of at least {args.repeats} calls each "
        f"(more, alternately, until a query has taken {args.min_time:g} s)"
    )
    families = {}
    for m in ("Boston_0_256", "den312d", "arena"):
        path = DATA / f"{m}.map"
        if not path.exists():
            path = SHARED_DATA / f"{m}.map"
        grid = read_map(path)
        scen = sorted(read_scen(path.with_name(path.name + ".scen")), key=lambda s: -s.optimal_length)
        families[f"Moving AI {m}"] = [(grid.blocked(), [(s.start, s.goal) for s in scen[: args.scenarios]])]
    for di, density in enumerate(float(x) for x in args.densities.split(",")):
        maps = []
        for mi in range(args.maps):
            rng = np.random.default_rng([seed, 100 + di, mi])
            blocked = rng.random((args.size, args.size)) < density
            maps.append((blocked, _pyastar_queries(rng, blocked, 2)))
        families[f"random {args.size} at {density:.0%}"] = maps
    plan(np.zeros((4, 4), bool), (0, 0), (3, 3), planner="astar", **PYASTAR_RULES)
    _expansions_under_tie_rule(np.zeros((4, 4), np.bool_), 0, 0, 3, 3, 0)
    worst_all = []
    print(f"\n  {'family':<28}{'queries':>8}{'median':>8}{'worst':>8}   expansions by tie rule (sum)")
    for family, maps in families.items():
        ratios = []
        tie_sums = dict.fromkeys(TIE_RULES, 0)
        for blocked, queries in maps:
            weights = np.where(blocked, np.inf, 1.0).astype(np.float32)
            for s, g in queries:
                ours_t = pya_t = np.inf
                spent = 0.0
                calls = 0
                # at least --repeats calls each, and on a query of microseconds as many as fill
                # --min-time (at most 1000): the best of three 10 us calls still carried a timer
                # tick or a cache miss often enough to move a family's worst ratio by 0.2-0.4
                while calls < args.repeats or (spent < args.min_time and calls < 1000):
                    r = plan(blocked, s, g, planner="astar", **PYASTAR_RULES)
                    ours_t = min(ours_t, r.time_s)
                    t0 = time.perf_counter()
                    p = pyastar2d.astar_path(weights, s, g, allow_diagonal=True)
                    t1 = time.perf_counter()
                    pya_t = min(pya_t, t1 - t0)
                    spent += r.time_s + t1 - t0
                    calls += 1
                if not r.success or p is None or len(p) - 1 != round(r.length_cells):
                    raise RuntimeError(f"{family} {s}->{g}: ours and pyastar2d disagree on the path's cost")
                ratios.append(ours_t / pya_t)
                for ri, rule in enumerate(TIE_RULES):
                    e = _expansions_under_tie_rule(blocked, s[0], s[1], g[0], g[1], ri)
                    if ri == 0 and e != r.nodes_expanded:
                        raise RuntimeError(f"{family} {s}->{g}: the tie-rule count {e} is not our A*'s")
                    tie_sums[rule] += e
        med, _, worst = _distribution(ratios)
        worst_all.append((family, med, worst))
        ties = ", ".join(f"{rule} {count:,}" for rule, count in tie_sums.items())
        print(f"  {family:<28}{len(ratios):>8}{med:8.2f}{worst:8.2f}   {ties}")
    print("\nfloors (ours / pyastar2d: median <= 1.0, worst <= 1.2):")
    met = True
    for family, med, worst in worst_all:
        ok = med <= 1.0 and worst <= 1.2
        met &= ok
        # three decimals: at two, a median of 1.004 reads as the floor's 1.00 and "NOT MET" beside it
        print(f"  {family:<28} median {med:.3f}, worst {worst:.3f}: {'met' if ok else 'NOT MET'}")
    return 0 if met else 1


def bench_movingai(args) -> int:
    for name in ("tnapf", "astar", "global_planner", "jps", "theta_star", "lazy_theta_star", "apf"):
        plan(np.zeros((4, 4), bool), (0, 0), (3, 3), planner=name)
    plan(np.zeros((4, 4), bool), (0, 0), (3, 3), planner="tnapf", **TNAPF_LEGACY_OPTIONS)
    missing = [
        f"{m}.map" for m in ("Boston_0_256", "den312d", "arena") if not (args.data / f"{m}.map").is_file()
    ]
    if missing:
        raise SystemExit(
            f"--data {args.data}: no {', '.join(missing)} there (Moving AI maps with their .scen)"
        )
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
    seed = args.seed if args.seed is not None else secrets.randbits(32)
    print(f"\nrandom 1024 x 1024 map from seed {seed} (repeat with --seed {seed})")
    rng = np.random.default_rng(seed)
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


# ----------------------------------------------------------------------------------------------
# table1: TNAPF's time per query on Table 1 maps, split by part

#: Where the split's timers go in the kernel files: (file, anchor, text put before the anchor).
#: The counters read the CPU's cycle counter (a few ns), so the parts of a 20 x 20 query can be
#: timed; the instrumented copy is compiled apart and never cached.
_SPLIT_EDITS = (
    ("_tnapf_kernel.py", "    h, w = original.shape\n    n = h * w\n", "    t_start = _cycles()\n"),
    (
        "_tnapf_kernel.py",
        "    while True:\n        if cr == gr and cc == gc:",
        "    T[0] += _cycles() - t_start\n",
    ),
    ("_tnapf_kernel.py", "        _carry_witness(work, wit,", "        t0 = _cycles()\n"),
    (
        "_tnapf_kernel.py",
        "        for i in range(m):\n            if original[line_r[i]",
        "        t1 = _cycles()\n        T[1] += t1 - t0\n",
    ),
    (
        "_tnapf_kernel.py",
        "        if witness[0] > 0 and witness[3] == 0:\n",
        "        T[2] += _cycles() - t1\n",
    ),
    ("_tnapf_kernel.py", "        if chain:\n            end = _chain_search(", "        t2 = _cycles()\n"),
    ("_tnapf_kernel.py", "        if end == SEARCH_BOUND_HIT:", "        T[3] += _cycles() - t2\n"),
    ("_tnapf_kernel.py", "    # The switching area as reported", "    t3 = _cycles()\n"),
    (
        "_tnapf_kernel.py",
        "    return status, path, total,",
        "    T[4] += _cycles() - t3\n    T[5] += _cycles() - t_start\n",
    ),
    ("_tnapf_regions.py", "            if filled > 0 and _ring_free_runs(", "            ts0 = _cycles()\n"),
    (
        "_tnapf_regions.py",
        "            if safe:\n                for i in range(filled):",
        "            T[6] += _cycles() - ts0\n",
    ),
)
_CYCLES = """
from llvmlite import ir as _ir
from numba import types as _types
from numba.extending import intrinsic as _intrinsic


@_intrinsic
def _cycles(typingctx):
    def codegen(context, builder, signature, args):
        fnty = _ir.FunctionType(_ir.IntType(64), [])
        fn = builder.module.declare_intrinsic("llvm.readcyclecounter", fnty=fnty)
        return builder.call(fn, [])

    return _types.int64(), codegen
"""
SPLIT_PARTS = (
    "setup and reachability",
    "line seeds",
    "region growth and fills",
    "three-neighbour search",
    "loop cuts",
    "attraction steps and the rest",
    "safety checks",
)


def _instrumented_kernel():
    """A copy of TNAPF's kernel with cycle counters round its parts: ``kernel(*args, T)``."""
    import importlib
    import tempfile

    here = ROOT / "tnapf_sim" / "planning"
    texts = {
        name: (here / name).read_text()
        for name in ("_tnapf_kernel.py", "_tnapf_regions.py", "_tnapf_search.py")
    }
    for name, anchor, before in _SPLIT_EDITS:
        if texts[name].count(anchor) != 1:
            raise SystemExit(
                f"table1 split: {name} no longer has one {anchor.strip()[:40]!r}; update _SPLIT_EDITS"
            )
        texts[name] = texts[name].replace(anchor, before + anchor)
    texts["_tnapf_kernel.py"] = texts["_tnapf_kernel.py"].replace(
        "    max_iter,\n    scratch,\n):", "    max_iter,\n    scratch,\n    T,\n):", 1
    )
    texts["_tnapf_kernel.py"] = texts["_tnapf_kernel.py"].replace("wit, witness,\n", "wit, witness, T,\n", 1)
    texts["_tnapf_regions.py"] = texts["_tnapf_regions.py"].replace(
        "    witness,\n):", "    witness,\n    T,\n):", 1
    )
    folder = Path(tempfile.mkdtemp(prefix="tnapf_split_"))
    for name, text in texts.items():
        text = text.replace("cache=True", "cache=False")
        text = text.replace("tnapf_sim.planning._tnapf_regions", "split_tnapf_regions")
        text = text.replace("tnapf_sim.planning._tnapf_search", "split_tnapf_search")
        (folder / f"split{name[:-3]}.py").write_text(
            text.replace("from numba import njit\n", "from numba import njit\n" + _CYCLES, 1)
        )
    sys.path.insert(0, str(folder))
    return importlib.import_module("split_tnapf_kernel").tnapf_kernel


def bench_table1_split(maps: int, repeats: int) -> None:
    """Per query on Table 1 maps: plan()'s time, the compiled kernel's, the Python around it, and the
    kernel's cycles by part (medians over the maps; shares are means), TNAPF beside Manhattan A*."""
    from tnapf_sim.planning._kernel_codes import WHOLE_REGIONS
    from tnapf_sim.planning._tnapf_kernel import work_bytes

    kernel = _instrumented_kernel()
    cfg = Table1Config(maps=maps)
    print(f"\nTable 1 maps ({maps} per ratio): TNAPF's time per query, split (cycle counters in a copy)")
    for ri, ratio in enumerate(cfg.ratios):
        rows = []
        for mi in range(maps):
            grid, s, g, _ = make_map(cfg, ri, mi)
            b = grid.occupied.astype(np.uint8)
            n = b.size
            args = (
                b,
                s[0],
                s[1],
                g[0],
                g[1],
                1,
                0,
                WHOLE_REGIONS,
                1,
                True,
                True,
                True,
                True,
                True,
                True,
                n * (36 * n + 1),
                np.empty(work_bytes(*b.shape, True), np.uint8),
            )
            counts = []
            for _ in range(repeats + 1):
                T = np.zeros(8, np.int64)
                kernel(*args, T)
                counts.append(T)
            T = min(counts[1:], key=lambda t: t[5])
            parts = [T[0], T[1], T[2] - T[6], T[3], T[4], T[5] - T[0] - T[1] - T[2] - T[3] - T[4], T[6]]
            tn = [plan(grid, s, g, planner="tnapf") for _ in range(repeats)]
            am = [plan(grid, s, g, planner="astar") for _ in range(repeats)]
            rows.append((
                min(r.time_s for r in tn), min(r.search_time_s for r in tn),
                min(r.time_s for r in am), min(r.search_time_s for r in am), [p / T[5] for p in parts],
            ))  # fmt: skip
        med = statistics.median
        tw, tk, aw, ak = (med(r[i] for r in rows) for i in range(4))
        share = np.mean([r[4] for r in rows], axis=0)
        print(
            f"  ratio {ratio:.2f}: TNAPF plan() {tw * 1e6:.1f} us = kernel {tk * 1e6:.1f}"
            f" + Python {(tw - tk) * 1e6:.1f}; Manhattan A* plan() {aw * 1e6:.1f} us = kernel"
            f" {ak * 1e6:.1f} + Python {(aw - ak) * 1e6:.1f}; TNAPF / A* per map (median): plan()"
            f" {med(r[0] / r[2] for r in rows):.2f}, kernel {med(r[1] / r[3] for r in rows):.2f}"
        )
        print(
            "    TNAPF's kernel by part: "
            + ", ".join(f"{p} {f:.0%}" for p, f in zip(SPLIT_PARTS, share, strict=True))
        )


def bench_table1_section(args) -> int:
    bench_table1_split(args.maps, args.repeats)
    bench_table1(args.maps, args.repeats)
    return 0


def _at_least(low, kind=int):
    """An argparse type: a ``kind`` number of at least ``low``."""

    def parse(text):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        if not value >= low:  # NaN too
            raise argparse.ArgumentTypeError(f"expected at least {low}, got {text}")
        return value

    return parse


def _densities(text):
    """An argparse type: comma-separated obstacle densities, each in [0, 0.9]."""
    try:
        values = [float(x) for x in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected numbers such as 0.1,0.3, got {text!r}") from None
    if not all(0.0 <= v <= 0.9 for v in values):
        raise argparse.ArgumentTypeError(f"each density must lie in [0, 0.9], got {text}")
    return text


def main(argv=None) -> int:
    count, seed, size = _at_least(1), _at_least(0), _at_least(32)
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="section")

    def section(name, help, run):
        p = sub.add_parser(name, help=help, formatter_class=argparse.ArgumentDefaultsHelpFormatter)
        p.set_defaults(run=run)
        return p

    rnd = section("random", "fresh random maps: ratios to octile A*, TNAPF's floors (default)", bench_random)
    rnd.add_argument("--seed", type=seed, default=None, help="base seed (default: a fresh one, printed)")
    rnd.add_argument("--maps", type=count, default=20, help="maps per density")
    rnd.add_argument("--densities", type=_densities, default="0.1,0.2,0.3,0.4", help="obstacle densities")
    rnd.add_argument("--sizes", default="256,512,1024,2048", help="map sides, used in turn")
    rnd.add_argument("--planners", default=DEFAULT_RANDOM, help="timed against octile A*")
    pya = section("pyastar2d", "our A* on pyastar2d's problem against pyastar2d", bench_pyastar2d)
    pya.add_argument("--seed", type=seed, default=None, help="seed of the random maps (default: fresh)")
    pya.add_argument("--scenarios", type=count, default=20, help="scenarios per Moving AI map")
    pya.add_argument("--maps", type=count, default=4, help="random maps per density")
    pya.add_argument("--densities", type=_densities, default="0.1,0.2,0.3,0.4", help="obstacle densities")
    pya.add_argument("--size", type=size, default=1024, help="side of the random maps")
    pya.add_argument("--repeats", type=count, default=3, help="calls per query at least, each side")
    pya.add_argument(
        "--min-time", type=_at_least(0.0, float), default=0.02, help="seconds per query, both sides together"
    )
    mai = section("movingai", "every contender on Moving AI maps and one random 1024 map", bench_movingai)
    mai.add_argument("--seed", type=seed, default=None, help="seed of the random map (default: fresh)")
    mai.add_argument("--scenarios", type=count, default=20, help="hardest scenarios per Moving AI map")
    mai.add_argument("--pathfinding-scenarios", type=count, default=5)
    mai.add_argument("--big-queries", type=count, default=3)
    mai.add_argument("--repeats", type=count, default=5)
    mai.add_argument("--data", type=Path, default=DATA)
    t1 = section("table1", "TNAPF's time on Table 1 maps, split by part, against A*", bench_table1_section)
    t1.add_argument("--maps", type=count, default=300, help="maps per ratio")
    t1.add_argument("--repeats", type=count, default=5)
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0].startswith("-") and argv[0] not in ("-h", "--help"):
        argv = ["random", *argv]
    args = ap.parse_args(argv)
    return args.run(args)


if __name__ == "__main__":
    sys.exit(main())
