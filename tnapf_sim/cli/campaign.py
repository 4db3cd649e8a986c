"""``tnapf-sim campaign``: each fault swept over its severities, per world and planner."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from tnapf_sim.cli.common import guarded, json_safe, parser, say
from tnapf_sim.cli.sweep import add_cluster_options, execute, open_study, report_failures
from tnapf_sim.errors import TnapfError, plural

if TYPE_CHECKING:
    from tnapf_sim.experiments.spec import SweepSpec

DESCRIPTION = """\
A fault campaign: every fault axis of the spec (default: the shipped robustness campaign)
swept over its severities on each of its worlds, every planner driving each run, on an embedded
Dask cluster (or --scheduler). Writes the study's results as `tnapf-sim sweep` does
(DIR/results.parquet, summary.json; a rerun resumes) and DIR/campaign.json (success rate,
collisions, final error and recoveries against severity, and the severity at which each planner's
success rate falls below 90 %) and DIR/campaign.png (one panel per fault). See docs/faults.md.

Exit status: 0 when every job ran (whatever the robots did), 1 when a job failed, 2 for bad input,
130 when interrupted."""


def build_parser(prog: str = "tnapf-sim campaign") -> argparse.ArgumentParser:
    ap = parser(prog, DESCRIPTION)
    ap.add_argument(
        "spec",
        nargs="?",
        default=None,
        help=f"a shipped campaign's name ({', '.join(_shipped())}) or a campaign spec's path "
        "(default: robustness)",
    )
    ap.add_argument("--out", type=Path, default=Path("out/campaign"), help="the campaign's folder")
    ap.add_argument("--seeds", type=int, default=None, help="seeds per severity (overrides the spec's count)")
    ap.add_argument(
        "--worlds", default=None, help="comma-separated worlds to keep of the spec's (default: all of them)"
    )
    ap.add_argument("--only", default=None, help="comma-separated fault axes to keep (default: all)")
    add_cluster_options(ap)
    return ap


def _shipped() -> list[str]:
    from tnapf_sim.resources import available_campaigns

    try:
        return available_campaigns()
    except FileNotFoundError:  # a broken install: --help still works, and the run says why
        return ["robustness"]


def main(argv: list[str] | None = None, prog: str = "tnapf-sim campaign") -> int:
    args = build_parser(prog).parse_args(argv)
    return guarded("campaign", lambda: _main(args))


def _names(text: str | None) -> list[str] | None:
    return None if text is None else [n.strip() for n in text.split(",") if n.strip()]


def load_campaign(
    path: str | Path | None,
    seeds: int | None,
    worlds: list[str] | None,
    only: list[str] | None,
    note: Callable[[str], None] | None = None,
) -> SweepSpec:
    """The campaign's SweepSpec, with the command line's narrowing applied to its data.

    Args:
        path: a shipped campaign's name (``corridor_floors``) or a spec's path; None: robustness.
        seeds: seeds per severity, instead of the spec's count.
        worlds: the spec's worlds to keep; an axis left with none of its worlds is left out.
        only: the fault axes to keep.
        note: called with one line per axis the narrowing leaves out (the worlds it runs on).

    Raises:
        TnapfError: one line: an unknown name, a bad narrowing, or nothing left to run.
    """
    from tnapf_sim.experiments.spec import parse_spec
    from tnapf_sim.resources import resolve_campaign
    from tnapf_sim.yaml_reader import Node, load_yaml

    path = resolve_campaign("robustness" if path is None else path)
    root = load_yaml(path)
    data = root.value
    if not isinstance(data, dict) or data.get("experiment") != "campaign":
        raise TnapfError(f"{path}: not a campaign spec (expected 'experiment: campaign')")
    data = dict(data)
    if seeds is not None:
        if seeds < 1:
            raise TnapfError(f"--seeds must be at least 1, got {seeds}")
        data["seeds"] = {**(data.get("seeds") or {}), "count": seeds}
    axes = data.get("faults") if isinstance(data.get("faults"), dict) else {}
    if only is not None:
        missing = [n for n in only if n not in axes]
        if missing or not only:
            raise TnapfError(
                f"--only: {', '.join(missing) or 'none given'}; the spec's axes are {', '.join(axes)}"
            )
        axes = {n: axes[n] for n in only}
    if worlds is not None:
        axes = _narrow_worlds(data, axes, worlds, note)
    if only is not None or worlds is not None:
        data["faults"] = axes
    return parse_spec(Node(data, str(path), ""))


def _narrow_worlds(data: dict, axes: dict, worlds: list[str], note: Callable[[str], None] | None) -> dict:
    """``axes`` on ``worlds`` alone (``data["worlds"]`` narrowed too). An axis that runs on none
    of them is left out, and said so: dropping it silently reads as a campaign that has none."""
    known = data.get("worlds") or ["corridor"]
    missing = [w for w in worlds if w not in known]
    if missing or not worlds:
        raise TnapfError(
            f"--worlds picks among the spec's worlds ({', '.join(known)}), and "
            + (f"{', '.join(missing)} is not one of them: add it to the spec's worlds: list to run it"
               if missing else "none was given")
        )  # fmt: skip
    data["worlds"] = worlds
    kept, dropped = {}, {}
    for name, axis in axes.items():
        if isinstance(axis, dict) and isinstance(axis.get("worlds"), list):
            on = [w for w in axis["worlds"] if w in worlds]
            if not on:
                dropped[name] = axis["worlds"]
                continue
            axis = {**axis, "worlds": on}
        kept[name] = axis
    asked = ", ".join(worlds)
    runs_on = {name: f"{', '.join(map(str, on))} only" for name, on in dropped.items()}
    if dropped and not kept:
        why = "; ".join(f"the {name} axis runs on {where}" for name, where in runs_on.items())
        raise TnapfError(f"--worlds {asked}: nothing left to run ({why})")
    for name, where in runs_on.items():
        if note is not None:
            note(f"left out the {name} axis: it runs on {where}, not on --worlds {asked}")
    return kept


def _main(args) -> int:
    try:
        notes: list[str] = []
        worlds, only = _names(args.worlds), _names(args.only)
        spec, store = open_study(
            args, lambda: load_campaign(args.spec, args.seeds, worlds, only, note=notes.append)
        )
    except (TnapfError, ValueError) as exc:
        print(f"campaign: error: {exc}", file=sys.stderr)
        return 2
    for text in notes:  # after the checks: a refused campaign is its error line alone
        say("campaign", text)
    finished = execute(spec, store, args, "campaign")
    if isinstance(finished, int):
        return finished
    summary, outcome = finished
    from tnapf_sim.atomic import write_files
    from tnapf_sim.experiments.campaign import campaign_results, format_campaign
    from tnapf_sim.sweep.jobs import job_rows
    from tnapf_sim.viz.figures import fault_campaign

    records = outcome.records
    rows = [row for job in spec.jobs if job.key in records for row in job_rows(job, records[job.key])]
    results = campaign_results(spec.axes, rows)
    results["jobs"] = summary["jobs"]
    write_files({
        args.out / "campaign.json": json.dumps(json_safe(results), indent=2, allow_nan=False) + "\n",
        args.out / "campaign.png": fault_campaign(results),
    })  # fmt: skip
    print(format_campaign(results))
    jobs = summary["jobs"]
    say(
        "campaign",
        f"{plural(jobs['total'], 'job')}: {jobs['done']} done, {jobs['failed']} failed, "
        f"{jobs['skipped']} skipped; "
        f"wrote {args.out}/campaign.json, campaign.png, results.parquet, summary.json",
    )
    report_failures("campaign", records)
    return 1 if jobs["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())
