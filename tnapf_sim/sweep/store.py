"""Where a study's results live, so that nothing is lost and a rerun picks up where it stopped.

``DIR/spec.yaml`` is the spec as run; ``DIR/jobs/<key>.json`` holds one job's record, written
atomically the moment the job ends; ``DIR/results.parquet`` (one row per run and planner) and
``DIR/summary.json`` are rebuilt whole from the records at the end, and also when a study is
interrupted, so they always describe every job finished so far.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml

from tnapf_sim.atomic import write_files
from tnapf_sim.errors import TnapfError
from tnapf_sim.sweep.jobs import Job, canonical_json, job_rows, summarize_rows

PRODUCES = ("spec.yaml", "results.parquet", "summary.json", "jobs")


class ResultStore:
    """The files of one study in ``out`` (see the module docstring)."""

    def __init__(self, out: Path, experiment: str, spec_data: dict[str, Any]) -> None:
        self.out = Path(out)
        self.experiment = experiment
        self.spec_data = spec_data
        self.jobs_dir = self.out / "jobs"
        #: what :meth:`open` created (spec.yaml, then the folders made for it, deepest first)
        self._created: list[Path] = []
        self._recorded = False

    def open(self) -> None:
        """Record the spec, or check that a study already in the folder is of the same spec.

        Raises:
            TnapfError: the folder holds a study of another spec.
        """
        spec_file = self.out / "spec.yaml"
        if spec_file.exists():
            try:
                earlier = yaml.safe_load(spec_file.read_text())
            except (OSError, yaml.YAMLError) as exc:
                raise TnapfError(f"{spec_file}: cannot read the earlier study's spec: {exc}") from None
            if canonical_json(earlier) != canonical_json(self.spec_data):
                raise TnapfError(
                    f"{self.out} holds a study of another spec ({spec_file}); choose another folder "
                    "to start a new study, or rerun that spec to complete it"
                )
        else:
            folders = []
            folder = self.out
            while not folder.exists():
                folders.append(folder)
                folder = folder.parent
            write_files({spec_file: yaml.safe_dump(self.spec_data, sort_keys=False)})
            self._created = [spec_file, *folders]

    def abandon(self) -> bool:
        """Remove what :meth:`open` created, unless a job has been recorded since.

        For an invocation that fails before any job ran (a cluster that cannot be reached): the
        folder is left as it was found, so a new study leaves nothing, and a resumed one keeps its
        earlier results exactly as they were (they are not even rewritten).

        Returns:
            True when nothing of this invocation is left; False when jobs were recorded, and the
            results should be written with :meth:`finish` as usual.
        """
        if self._recorded:
            return False
        for path in self._created:
            try:
                path.rmdir() if path.is_dir() else path.unlink()
            except OSError:
                break  # a folder something else has written into since: it stays, and its parents
        self._created = []
        return True

    def record_path(self, key: str) -> Path:
        return self.jobs_dir / f"{key}.json"

    def finished(self, key: str) -> dict[str, Any] | None:
        """The record of a job that completed in an earlier invocation, or None (failed jobs are
        run again: a failure may have been the machine's, not the job's)."""
        path = self.record_path(key)
        if not path.exists():
            return None
        try:
            record = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError):
            return None  # not written whole (cannot happen with atomic writes); run it again
        return record if record.get("status") == "done" else None

    def put(self, record: dict[str, Any]) -> None:
        self._recorded = True
        write_files({self.record_path(record["key"]): json.dumps(record, allow_nan=True) + "\n"})

    def finish(self, jobs: Sequence[Job], records: dict[str, dict[str, Any]], counts: dict[str, int]) -> dict:
        """Write results.parquet and summary.json from the records of ``jobs`` there are."""
        rows = []
        for job in jobs:
            record = records.get(job.key)
            if record is not None:
                rows.extend(
                    {**row, "job_seconds": record.get("job_seconds")} for row in job_rows(job, record)
                )
        summary = {
            "experiment": self.experiment,
            "jobs": {"total": len(jobs), **counts},
            "groups": summarize_rows(self.experiment, rows),
        }
        write_files({
            self.out / "results.parquet": parquet_bytes(rows),
            self.out / "summary.json": json.dumps(summary, indent=2, allow_nan=True) + "\n",
        })  # fmt: skip
        return summary


def parquet_bytes(rows: Sequence[dict[str, Any]]) -> bytes:
    """The rows as one Parquet table (columns in order of first appearance; missing cells null)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    columns: dict[str, None] = {}
    for row in rows:
        columns.update(dict.fromkeys(row))
    table = pa.table({name: [row.get(name) for row in rows] for name in columns}) if rows else pa.table({})
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink)
    return sink.getvalue().to_pybytes()
