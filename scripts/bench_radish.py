"""gmapping-lite on the three Radish logs of tests/data/carmen/radish (Intel Research Lab, ACES, MIT
CSAIL) as a SLAM benchmark: each log's corrected poses are the reference, the odometry is made
from them with a seeded noise model (5 % on each increment's translation and rotation and a steady
2 degrees per metre, as ``tnapf-sim mapping --perturb-odometry 0.05,2``), and the trajectory the
filter gives (30 particles, the default settings unless ``--param`` changes one) is scored by ATE
and RPE per metre (evo's definitions; slam.quality). Writes a table (radish.md, radish.json, both
naming the settings changed) and a figure per log (the built map beside the data set's picture,
the trajectories against the reference) to OUT.

    python scripts/bench_radish.py [--out out/radish] [--seed 0] [--seeds 1] [--logs intel,aces,csail]
                                   [--param NAME=VALUE ...]

One seed makes one odometry and one filter run: a single draw. ``--seeds K`` maps each log with
seeds SEED .. SEED + K - 1 (each its own odometry and its own filter noise) and the table gives
the median, 90th percentile and worst of the ATE over them, the medians of the rest; the figure
is the first seed's. The ATE floor is judged on the worst seed.

The same figures as ``tnapf-sim mapping --input tests/data/carmen/radish/LOG-corrected.log.gz
--perturb-odometry 0.05,2 --seed 0`` (same seeds). Update times are wall-clock on whatever else
the machine runs, so the table also gives each log's median as a ratio to a baseline measured
in the same run: the synthetic 40 x 40 m room of scripts/bench_recorded_mapping.py, 30 particles.
The floors: ATE at most 0.15 m on each log, at most 100 ms median per update.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from tnapf_sim.cli.mapping_args import add_param_argument
from tnapf_sim.logs.recordings import read_recording
from tnapf_sim.slam import GmappingConfig, MapExtent
from tnapf_sim.slam.recorded import OdometryNoise, map_recording, perturb_odometry
from tnapf_sim.viz.radish_figure import radish_figure

ROOT = Path(__file__).resolve().parents[1]
LOGS = {"intel": "Intel Research Lab", "aces": "ACES (UT Austin)", "csail": "MIT CSAIL"}
NOISE = OdometryNoise(0.05, 0.05, 2.0)
ATE_FLOOR_M = 0.15
UPDATE_FLOOR_MS = 100.0


def baseline_ms(particles: int) -> float:
    """Median update on the synthetic 40 m room (scripts/bench_recorded_mapping.py), this run."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from bench_recorded_mapping import recording

    rec = recording(40.0)
    result = map_recording(
        rec, GmappingConfig(particles=particles), MapExtent(-1.0, -1.0, 41.0, 41.0), seed=0
    )
    return result.report["update_ms_median"]


def run_log(name: str, seed: int, config: GmappingConfig, out: Path, figure: bool = True) -> dict:
    path = ROOT / "tests" / "data" / "carmen" / "radish" / f"{name}-corrected.log.gz"
    recorded = read_recording(path, "/scan", None, "odom", None)
    recording = recorded.stretches[0].recording
    children = np.random.SeedSequence(seed).spawn(4)  # as tnapf-sim mapping: filter 2, odometry 3
    bench = perturb_odometry(recording, NOISE, children[3])
    t0 = time.perf_counter()
    result = map_recording(bench, config, None, children[2])
    wall = time.perf_counter() - t0
    r = result.report
    if figure:
        picture = ROOT / "docs" / "figures" / "radish" / f"{name}-corrected.png"
        caption = (
            f"{r['scans']} scans, {r['updates']} updates, {config.particles} particles, seed {seed}; ATE "
            f"{100 * r['ate_m']:.1f} cm, aligned {100 * r['ate_aligned_m']:.1f} cm (odometry "
            f"{100 * r['odometry_ate_m']:.0f} cm), RPE per m "
            f"{100 * r['rpe_translation_rmse_m']:.1f} cm / {r['rpe_rotation_rmse_deg']:.2f} deg"
        )
        png = radish_figure(
            result.grid, result.estimate, result.odometry, bench.reference,
            picture if picture.exists() else None, f"{LOGS[name]}: {path.name}", caption,
        )  # fmt: skip
        (out / f"radish_{name}.png").write_bytes(png)
        np.savez_compressed(
            out / f"radish_{name}.npz", cells=result.grid.cells, origin=np.array(result.grid.origin),
            resolution=result.grid.resolution, estimate=result.estimate, odometry=result.odometry,
            reference=bench.reference,
        )  # fmt: skip
    keys = ("scans", "updates", "resamples", "ate_m", "ate_aligned_m", "odometry_ate_m",
            "rpe_translation_rmse_m", "rpe_rotation_rmse_deg", "odometry_rpe_translation_rmse_m",
            "odometry_rpe_rotation_rmse_deg", "update_ms_median", "update_ms_p90", "extent",
            "stretches")  # fmt: skip
    row = {k: r[k] for k in keys if k in r}
    row.update(log=name, seed=seed, wall_s=wall, stretches=len(recorded.stretches))
    return row


def summary(rows: list[dict]) -> dict:
    """One log's seeds in one row: the ATE's median, 90th percentile (linear, numpy's default)
    and worst; the median of every other figure; the seeds' count."""
    ate = np.array([r["ate_m"] for r in rows])
    out = {"log": rows[0]["log"], "seeds": len(rows), "scans": rows[0]["scans"]}
    out.update(ate_median_m=float(np.median(ate)), ate_p90_m=float(np.percentile(ate, 90)),
               ate_worst_m=float(ate.max()))  # fmt: skip
    aligned = np.array([r["ate_aligned_m"] for r in rows])
    out.update(ate_aligned_median_m=float(np.median(aligned)), ate_aligned_worst_m=float(aligned.max()))
    for key in ("updates", "odometry_ate_m", "rpe_translation_rmse_m", "rpe_rotation_rmse_deg",
                "odometry_rpe_rotation_rmse_deg", "update_ms_median"):  # fmt: skip
        out[key] = float(np.median([r[key] for r in rows]))
    return out


def table(rows: list[dict], base: float | None) -> str:
    """The Markdown table of :func:`summary` rows, with the floors judged (ATE on the worst seed,
    start-anchored and aligned)."""
    head = (
        "| log | seeds | scans | updates | ATE median / p90 / worst (m) | aligned ATE median / worst (m) "
        "| odometry ATE (m) | RPE/m trans (m) | RPE/m rot (deg) | odometry RPE/m rot (deg) "
        "| median update (ms) | / baseline | ATE <= 0.15 m (anchored / aligned) | update <= 100 ms |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n"
    )
    lines = []
    for r in rows:
        ratio = f"{r['update_ms_median'] / base:.2f}" if base else "-"
        lines.append(
            f"| {r['log']} | {r['seeds']} | {r['scans']} | {r['updates']:.0f} "
            f"| {r['ate_median_m']:.3f} / {r['ate_p90_m']:.3f} / {r['ate_worst_m']:.3f} "
            f"| {r['ate_aligned_median_m']:.3f} / {r['ate_aligned_worst_m']:.3f} "
            f"| {r['odometry_ate_m']:.2f} | {r['rpe_translation_rmse_m']:.3f} "
            f"| {r['rpe_rotation_rmse_deg']:.2f} "
            f"| {r['odometry_rpe_rotation_rmse_deg']:.2f} | {r['update_ms_median']:.0f} | {ratio} "
            f"| {'met' if r['ate_worst_m'] <= ATE_FLOOR_M else 'NOT met'} / "
            f"{'met' if r['ate_aligned_worst_m'] <= ATE_FLOOR_M else 'NOT met'} "
            f"| {'met' if r['update_ms_median'] <= UPDATE_FLOOR_MS else 'NOT met'} |"
        )
    return head + "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=Path("out/radish"))
    ap.add_argument("--seed", type=int, default=0, help="the first seed (default: %(default)s)")
    ap.add_argument("--seeds", type=int, default=1, help="seeds per log (default: %(default)s)")
    ap.add_argument("--particles", type=int, default=30)
    ap.add_argument("--logs", default="intel,aces,csail")
    ap.add_argument("--no-baseline", action="store_true", help="skip the 40 m room baseline")
    add_param_argument(
        ap, "a gmapping parameter for every log, e.g. --param sigma=0.05 (repeatable), as tnapf-sim mapping's"
    )
    args = ap.parse_args(argv)
    params = dict(args.param)
    try:
        config = GmappingConfig(particles=args.particles).with_overrides(params)
    except ValueError as exc:
        ap.error(f"--param: {exc}")
    names = args.logs.split(",")
    unknown = [n for n in names if n not in LOGS]
    if unknown:
        ap.error(f"--logs: unknown {', '.join(unknown)}; expected some of {', '.join(LOGS)}")
    if args.seeds < 1:
        ap.error(f"--seeds: expected a positive count, got {args.seeds}")
    args.out.mkdir(parents=True, exist_ok=True)
    base = None if args.no_baseline else baseline_ms(args.particles)
    runs, rows = [], []
    for name in names:
        mine = []
        for k in range(args.seeds):
            mine.append(run_log(name, args.seed + k, config, args.out, k == 0))
            print(f"{name}: {json.dumps(mine[-1])}", flush=True)
        runs += mine
        rows.append(summary(mine))
    text = table(rows, base)
    note = (
        f"\nbaseline (40 m synthetic room, {args.particles} particles): median update {base:.0f} ms\n"
        if base
        else ""
    )
    if params:
        note += "settings changed: " + ", ".join(f"{k}={v}" for k, v in params.items()) + "\n"
    (args.out / "radish.md").write_text(text + note)
    (args.out / "radish.json").write_text(
        json.dumps({"baseline_ms": base, "params": params, "rows": rows, "runs": runs}, indent=2) + "\n"
    )
    print(text + note)
    return 0


if __name__ == "__main__":
    sys.exit(main())
