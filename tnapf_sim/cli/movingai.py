"""``tnapf-sim movingai MAP SCEN`` (also ``python -m tnapf_sim.movingai``): a Moving AI scenario file."""

from __future__ import annotations

import sys
import time
from pathlib import Path

from tnapf_sim.cli.common import guarded, parser
from tnapf_sim.errors import TnapfError
from tnapf_sim.experiments.movingai import TOLERANCE, run

DESCRIPTION = """\
Run a Moving AI scenario file against its optima: optimal A* (octile) must reproduce every listed
optimal length to 1e-6; TNAPF must return a valid path for every scenario, and its mean and worst
suboptimality are reported.

Exit status: 0 when every optimum is reproduced and every TNAPF path is valid, 1 otherwise, 2 for
bad input, 130 when interrupted."""


def main(argv: list[str] | None = None, prog: str = "python -m tnapf_sim.movingai") -> int:
    ap = parser(prog, DESCRIPTION)
    ap.add_argument("map", type=Path, help="a Moving AI .map file")
    ap.add_argument("scen", type=Path, help="its .map.scen scenario file")
    ap.add_argument("--limit", type=int, default=None, help="run at most this many scenarios")
    ap.add_argument("--stride", type=int, default=1, help="take every k-th scenario")
    args = ap.parse_args(argv)
    return guarded("movingai", lambda: _main(args))


def _main(args) -> int:
    if args.stride < 1 or (args.limit is not None and args.limit < 1):
        print("movingai: error: --stride and --limit must be >= 1", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    try:
        r = run(args.map, args.scen, args.limit, args.stride)
    except TnapfError as exc:
        print(f"movingai: error: {exc}", file=sys.stderr)
        return 2
    print(
        f"{r['map']}: {r['scenarios']} scenarios in {time.perf_counter() - t0:.1f} s\n"
        f"  optimal A* (octile): {r['scenarios'] - r['optimal_mismatches']}/{r['scenarios']} optima "
        f"reproduced within {TOLERANCE:g} (max error {r['max_abs_error']:.2e}), "
        f"{r['astar_octile_time_s']:.3f} s searching\n"
        f"  TNAPF: {r['scenarios'] - r['tnapf_invalid']}/{r['scenarios']} valid paths, suboptimality "
        f"mean {r['tnapf_mean_suboptimality_pct']:.2f}% / max {r['tnapf_max_suboptimality_pct']:.2f}%, "
        f"{r['tnapf_time_s']:.3f} s searching\n"
        f"  jump point search: {r['scenarios'] - r['jps_mismatches']}/{r['scenarios']} optima reproduced, "
        f"{r['jps_time_s']:.3f} s searching\n"
        f"  Theta* (any-angle): length / grid optimum mean {r['theta_star_mean_ratio']:.4f}, max "
        f"{r['theta_star_max_ratio']:.4f}, {r['theta_star_time_s']:.3f} s searching"
    )
    for line, listed, found in r["optimal_mismatch_lines"][:10]:
        print(f"  {args.scen}: line {line}: optimum {listed:g} listed, octile A* found {found:g}")
    if len(r["optimal_mismatch_lines"]) > 10:
        print(f"  ... and {len(r['optimal_mismatch_lines']) - 10} more")
    return 1 if r["optimal_mismatches"] or r["tnapf_invalid"] or r["jps_mismatches"] else 0


if __name__ == "__main__":
    sys.exit(main())
