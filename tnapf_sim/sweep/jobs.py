"""Jobs and the kinds of job the sweep engine runs, without knowing what any kind computes.

A :class:`Job` is plain data (a kind's name and JSON parameters), so it can be sent to any worker
and its key follows from its content alone. What a kind computes, the table rows its result
gives and how its rows are summarised is a :class:`JobKind`, registered by name: the
experiments register theirs (navigation runs, Table 1 chunks) when they are imported, and a kind
from another installed package is found through the ``tnapf_sim.job_kinds`` entry-point group
(each entry point loads to a ``JobKind`` object). The engine asks the registry; nothing here
imports an experiment.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

from tnapf_sim.plugins import Registry
from tnapf_sim.stats import mean_pm

#: Bumped when a job's results change meaning, so a resumed study does not mix old results in.
#: 2: the scan matcher measures from the map's surface points, and the map's record says whether
#: the mapping drive finished its route.
RESULTS_VERSION = 2
#: The entry-point group other packages register job kinds under.
ENTRY_POINT_GROUP = "tnapf_sim.job_kinds"
#: Columns a row may hold that depend on the machine's speed or on where it ran.
WALL_CLOCK_COLUMNS = frozenset({
    "planning_time_s", "search_time_s", "job_seconds", "worker", "control_time_mean_ms",
    "control_time_p90_ms",
})  # fmt: skip


def canonical_json(data: Any) -> str:
    return json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=True)


@dataclass(frozen=True)
class Job:
    """One unit of work: the name of its :class:`JobKind` and the JSON ``params`` it depends on."""

    kind: str
    params: dict[str, Any]

    @property
    def key(self) -> str:
        """A name derived from the job's content: the same job has the same key on any machine."""
        material = canonical_json({"kind": self.kind, "params": self.params, "version": RESULTS_VERSION})
        return f"{self.kind}-{hashlib.sha256(material.encode()).hexdigest()[:20]}"


@runtime_checkable
class JobKind(Protocol):
    """What one kind of job is. An instance must be picklable (a module-level object), since it
    travels to the workers with its jobs.

    Attributes:
        name: the kind's registry name (``Job.kind``).
        coordinates: the row columns a summary groups by.
        summarised: the numeric row columns summarised per group (mean and 95 % interval).
        success: the row column that says a run succeeded.
        figures: the summary table's columns: (column, heading, scale).
    """

    name: str
    coordinates: tuple[str, ...]
    summarised: tuple[str, ...]
    success: str
    figures: tuple[tuple[str, str, float], ...]

    def run(self, params: dict[str, Any]) -> dict[str, Any]:
        """The job's result: JSON data (it is recorded, and may come from another machine)."""
        ...

    def rows(self, params: dict[str, Any], result: dict[str, Any]) -> list[dict[str, Any]]:
        """The results-table rows of a finished job."""
        ...

    def failed_rows(self, params: dict[str, Any]) -> list[dict[str, Any]]:
        """The rows of a job that failed: what it would have run, with no figures (possibly none)."""
        ...


KINDS: Registry[JobKind] = Registry("job kind", ENTRY_POINT_GROUP, check=lambda k: isinstance(k, JobKind))


def register_kind(kind: JobKind) -> JobKind:
    """Register ``kind`` under its name (again: the newer object wins, as a module reload does)."""
    return KINDS.register(kind.name, kind)


def job_kind(name: str) -> JobKind:
    """The kind registered as ``name`` (built-in, or from an installed package's entry point).

    Raises:
        PluginError: no such kind (with the closest name).
    """
    return KINDS.get(name)


def run_job(job: Job, kind: JobKind | None = None) -> dict[str, Any]:
    """The result of one job, by its kind (``kind``, or the registry's)."""
    return (kind or job_kind(job.kind)).run(job.params)


def job_rows(job: Job, record: dict[str, Any]) -> list[dict[str, Any]]:
    """The results-table rows of a finished or failed job record (see ``sweep.runner``): a failed
    job gives the rows its kind says it would have given, with its error text and no figures."""
    kind = job_kind(job.kind)
    base = {"job": job.key, "kind": job.kind, "job_status": record["status"], "error": record.get("error")}
    if record["status"] == "done":
        rows = kind.rows(job.params, record["result"])
    else:
        rows = kind.failed_rows(job.params)
    return [{**base, **row} for row in rows]


def _number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def summarize_rows(kind_name: str, rows: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per group of the kind's coordinates: how many rows, how many jobs failed, the success rate
    and each summarised figure's mean with its 95 % interval over the rows that have it."""
    from tnapf_sim.stats import mean_ci

    kind = job_kind(kind_name)
    groups: dict[tuple, list[dict[str, Any]]] = {}
    for row in rows:
        where = tuple(row.get(c) for c in kind.coordinates)
        if all(c is None for c in where):
            continue  # a failed job that cannot say what it would have run has nothing to group
        groups.setdefault(where, []).append(row)
    out = []
    for group_key, members in groups.items():
        entry: dict[str, Any] = dict(zip(kind.coordinates, group_key, strict=True))
        entry.update(
            count=len(members),
            failed_jobs=sum(r["job_status"] != "done" for r in members),
            success_rate=sum(bool(r.get(kind.success)) for r in members) / len(members),
        )
        for column in kind.summarised:
            entry[column] = mean_ci([r[column] for r in members if _number(r.get(column))])
        out.append(entry)
    return out


def format_summary_table(kind_name: str, groups: Sequence[dict[str, Any]]) -> str:
    """The per-group summary as a text table (mean +- 95 % interval)."""
    kind = job_kind(kind_name)

    def ci(d: dict, scale: float) -> str:
        return mean_pm(d, ".4g", ".2g", scale=scale)

    table = [[*kind.coordinates, "runs", "failed", "success", *(heading for _, heading, _ in kind.figures)]]
    for entry in groups:
        table.append([
            *(str(entry[c]) for c in kind.coordinates), str(entry["count"]), str(entry["failed_jobs"]),
            f"{100 * entry['success_rate']:.0f} %", *(ci(entry[f], scale) for f, _, scale in kind.figures),
        ])  # fmt: skip
    widths = [max(len(row[i]) for row in table) for i in range(len(table[0]))]
    return "\n".join(
        "  ".join(cell.ljust(w) for cell, w in zip(row, widths, strict=True)).rstrip() for row in table
    )
