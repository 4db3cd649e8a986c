"""``tnapf-sim report`` (also ``python -m tnapf_sim.report``): a Markdown report from run outputs."""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

from tnapf_sim.atomic import write_files
from tnapf_sim.cli.common import check_out_file, guarded, parser
from tnapf_sim.errors import TnapfError
from tnapf_sim.experiments.table3 import format_run
from tnapf_sim.stats import mean_pm

DESCRIPTION = """\
Assemble a Markdown report from the outputs of 'tnapf-sim run --out RUN_DIR' (metrics.json and its
figures) and, optionally, 'tnapf-sim table1 --out DIR'. Figures are linked by relative path, so
the report renders where it is written; it is written whole or not at all.

Exit status: 0 on success, 2 for bad input, 130 when interrupted."""


def _load(path: Path, keys: tuple[str, ...], made_by: str) -> dict:
    """A JSON object with ``keys`` at its top, or one line saying what is wrong with the file."""
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise TnapfError(f"{path}: not found (run the experiment with --out first)") from None
    except IsADirectoryError:
        raise TnapfError(f"{path}: is a folder, not {made_by}'s JSON file") from None
    except UnicodeDecodeError:
        raise TnapfError(f"{path}: not a text file") from None
    except json.JSONDecodeError as exc:
        raise TnapfError(f"{path}: not valid JSON: {exc.msg} at line {exc.lineno}") from None
    missing = [k for k in keys if k not in data] if isinstance(data, dict) else list(keys)
    if missing:
        raise TnapfError(f"{path}: not written by {made_by} (no {missing[0]!r} key)")
    return data


#: What a report needs of a run's metrics.json and of table1.json.
RUN_KEYS = ("world", "seed", "planners")
TABLE1_KEYS = ("ratios",)


def _table1_lines(t1: dict) -> list[str]:
    """Table 1's rows, ours beside the paper's."""
    lines: list[str] = []
    lines += ["## Table 1 (20 x 20 grids)", ""]
    lines.append(
        "| ratio | maps | TNAPF vs A*: time % | length % | nodes % (paper count) | nodes % (cells) "
        "| paper: time % | length % | nodes % |"
    )
    lines.append("|---|---|---|---|---|---|---|---|---|")
    for r in t1["ratios"]:
        o = r["optimization_pct"]
        p = r.get("paper", {}).get("optimization_pct", {})
        cell = lambda d: mean_pm(d, ".1f")  # noqa: E731
        paper = [f"{p[k]:.1f}" if k in p else "-" for k in ("time_pct", "length_pct", "nodes_pct")]
        lines.append(
            f"| {r['ratio']:g} | {r['maps']} | {cell(o['time_pct'])} | {cell(o['length_pct'])} | "
            f"{cell(o.get('nodes_paper_pct'))} | {cell(o['nodes_pct'])} | " + " | ".join(paper) + " |"
        )
    lines.append("")
    return lines


def build(run_dir: Path, table1_dir: Path | None, video: Path | None, out: Path) -> str:
    metrics = _load(run_dir / "metrics.json", RUN_KEYS, "tnapf-sim run")
    rel = lambda p: os.path.relpath(p, out.parent)  # noqa: E731
    lines = [f"# tnapf_sim report: {metrics['world']}, seed {metrics['seed']}", ""]
    try:
        table = format_run(metrics)
    except (AttributeError, KeyError, TypeError, ValueError) as exc:  # a part missing or of another shape
        raise TnapfError(f"{run_dir / 'metrics.json'}: not a complete run's metrics ({exc!r})") from None
    lines += ["## Table 3 (navigation in simulation)", "", "```", table, "```", ""]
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
        t1 = _load(table1_dir / "table1.json", TABLE1_KEYS, "tnapf-sim table1")
        try:
            lines += _table1_lines(t1)
        except (KeyError, TypeError, ValueError) as exc:
            raise TnapfError(f"{table1_dir / 'table1.json'}: not a complete Table 1 ({exc!r})") from None
        changed = t1.get("config", {}).get("tnapf_options") or {}
        if changed:
            pairs = ", ".join(f"{k}={v}" for k, v in changed.items())
            lines += [f"TNAPF options changed from the paper's: {pairs}.", ""]
        for fig in sorted(table1_dir.glob("figure1*.png")):
            lines += [f"![{fig.stem}]({rel(fig)})", ""]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None, prog: str = "python -m tnapf_sim.report") -> int:
    ap = parser(prog, DESCRIPTION)
    ap.add_argument("run_dir", type=Path, help="the --out folder of a run")
    ap.add_argument("--table1", type=Path, default=None, help="the --out folder of a table1 run")
    ap.add_argument("--video", type=Path, default=None, help="a video of the run to link")
    ap.add_argument("--out", type=Path, default=None, help="the report's file (default: RUN_DIR/report.md)")
    ap.add_argument("--overwrite", action="store_true", help="replace an existing report")
    args = ap.parse_args(argv)
    return guarded("report", lambda: _main(args))


def _main(args) -> int:
    out = args.out or args.run_dir / "report.md"
    try:
        check_out_file(out, "--out", args.overwrite, (".md",))
        write_files({out: build(args.run_dir, args.table1, args.video, out)})
    except TnapfError as exc:
        print(f"report: error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
