"""Assemble a Markdown report from the outputs of ``tnapf_sim.run`` and ``tnapf_sim.table1``.

    python scripts/make_report.py DIR [--table1 DIR] [--video PATH] [--out report.md]

DIR holds ``metrics.json`` and the figures of ``python -m tnapf_sim.run --out DIR``; ``--table1``
a directory written by ``python -m tnapf_sim.table1 --out``. Figures are linked by relative path,
so the report renders where it is written. The report is written whole or not at all.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from tnapf_sim.atomic import write_files
from tnapf_sim.errors import TnapfError
from tnapf_sim.experiments.table3 import format_run


def _load(path: Path) -> dict:
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise TnapfError(f"{path}: not found (run the experiment with --out first)") from None
    except json.JSONDecodeError as exc:
        raise TnapfError(f"{path}: not valid JSON: {exc.msg} at line {exc.lineno}") from None


def build(run_dir: Path, table1_dir: Path | None, video: Path | None, out: Path) -> str:
    metrics = _load(run_dir / "metrics.json")
    rel = lambda p: os.path.relpath(p, out.parent)  # noqa: E731
    lines = [f"# tnapf_sim report: {metrics['world']}, seed {metrics['seed']}", ""]
    lines += ["## Table 3 (navigation in simulation)", "", "```", format_run(metrics), "```", ""]
    if "summary" in metrics:
        s = metrics["summary"]
        lines.append(f"Statistics over {len(s['seeds'])} seeds are in `metrics.json` (`summary`).")
        lines.append("")
    figures = (
        ("paths.png", "Figure 16 analogue: planned paths and driven tracks"),
        ("mapping.png", "The built map beside the ground truth, with trajectories"),
    )
    for name, caption in figures:
        if (run_dir / name).exists():
            lines += [f"![{caption}]({rel(run_dir / name)})", "", f"*{caption}.*", ""]
    if video is not None:
        if not video.exists():
            raise TnapfError(f"{video}: video not found")
        lines += [f"Video of the drives: [{video.name}]({rel(video)})", ""]
    if table1_dir is not None:
        t1 = _load(table1_dir / "table1.json")
        lines += ["## Table 1 (20 x 20 grids)", ""]
        lines.append(
            "| ratio | maps | TNAPF vs A*: time % | length % | nodes % (paper count) | nodes % (cells) "
            "| paper: time % | length % | nodes % |"
        )
        lines.append("|---|---|---|---|---|---|---|---|---|")
        for r in t1["ratios"]:
            o = r["optimization_pct"]
            p = r.get("paper", {}).get("optimization_pct", {})
            cell = lambda d: f"{d['mean']:.1f} +- {d['ci']:.1f}" if d else "-"  # noqa: E731
            paper = [f"{p[k]:.1f}" if k in p else "-" for k in ("time_pct", "length_pct", "nodes_pct")]
            lines.append(
                f"| {r['ratio']:g} | {r['maps']} | {cell(o['time_pct'])} | {cell(o['length_pct'])} | "
                f"{cell(o.get('nodes_paper_pct'))} | {cell(o['nodes_pct'])} | " + " | ".join(paper) + " |"
            )
        lines.append("")
        changed = t1.get("config", {}).get("tnapf_options") or {}
        if changed:
            pairs = ", ".join(f"{k}={v}" for k, v in changed.items())
            lines += [f"TNAPF options changed from the paper's: {pairs}.", ""]
        for fig in sorted(table1_dir.glob("figure1*.png")):
            lines += [f"![{fig.stem}]({rel(fig)})", ""]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir", type=Path)
    ap.add_argument("--table1", type=Path, default=None)
    ap.add_argument("--video", type=Path, default=None)
    ap.add_argument("--out", type=Path, default=None, help="default: DIR/report.md")
    args = ap.parse_args(argv)
    out = args.out or args.run_dir / "report.md"
    try:
        write_files({out: build(args.run_dir, args.table1, args.video, out)})
    except TnapfError as exc:
        print(f"make_report: error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
