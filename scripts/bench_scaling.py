"""What a query costs against map size, for every registered planner: square random maps (25 %
uniform obstacles) from 64 to 4096 cells a side, corner to corner, search time and peak memory per
query, printed and drawn as a log-log figure.

    python scripts/bench_scaling.py                   # 64 ... 2048: a few minutes
    python scripts/bench_scaling.py --sizes 64,256,1024,4096 --out out/scaling.png
"""

from __future__ import annotations

import argparse
import time
import tracemalloc
from pathlib import Path

import numpy as np

from tnapf_sim.planning import available_planners, plan

#: Planners whose cost is measured with options other than their defaults.
OPTIONS = {"astar": {"heuristic": "octile"}}


def random_map(size: int, seed: int = 0) -> tuple[np.ndarray, tuple, tuple]:
    rng = np.random.default_rng([seed, size])
    blocked = rng.random((size, size)) < 0.25
    blocked[:8, :8] = False
    blocked[-8:, -8:] = False
    return blocked, (0, 0), (size - 1, size - 1)


def measure(name: str, blocked, start, goal) -> tuple[float, float, bool]:
    """(search seconds, peak MiB allocated by the call, success) of one query after a warm-up."""
    opts = OPTIONS.get(name, {})
    plan(blocked[:4, :4] * 0, (0, 0), (3, 3), planner=name, **opts)  # load the kernels
    tracemalloc.start()
    t0 = time.perf_counter()
    r = plan(blocked, start, goal, planner=name, **opts)
    wall = time.perf_counter() - t0
    peak = tracemalloc.get_traced_memory()[1] / 2**20
    tracemalloc.stop()
    return (r.search_time_s or wall), peak, r.success


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", default="64,128,256,512,1024,2048")
    ap.add_argument("--planners", default=",".join(available_planners()))
    ap.add_argument("--out", type=Path, default=Path("out/scaling.png"))
    args = ap.parse_args()
    sizes = [int(v) for v in args.sizes.split(",")]
    planners = [p.strip() for p in args.planners.split(",")]
    table = {p: [] for p in planners}
    print(f"{'planner':<18}" + "".join(f"{s:>16}" for s in sizes) + "   (search ms / peak MiB)")
    for p in planners:
        for size in sizes:
            blocked, s, g = random_map(size)
            table[p].append(measure(p, blocked, s, g))
        print(f"{p:<18}" + "".join(f"{t * 1e3:>9.1f}/{m:<6.0f}" for t, m, _ in table[p]))
    failed = {
        p: [s for s, (_, _, ok) in zip(sizes, rows, strict=True) if not ok] for p, rows in table.items()
    }
    print("no path found (by design or by the bound): " + str({p: v for p, v in failed.items() if v}))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_t, ax_m) = plt.subplots(1, 2, figsize=(11, 4.5))
    for p, rows in table.items():
        ax_t.loglog(sizes, [t for t, _, _ in rows], marker="o", label=p)
        ax_m.loglog(sizes, [max(m, 1e-3) for _, m, _ in rows], marker="o", label=p)
    ax_t.set(xlabel="map side (cells)", ylabel="search time per query (s)", title="time")
    ax_m.set(xlabel="map side (cells)", ylabel="peak memory per query (MiB)", title="memory")
    ax_t.legend(fontsize=7)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
