"""Every command line README.md writes runs as written (narrowed where the docs say how), in
order, as a new user copies them: exit status as documented, no traceback, no error line."""

from __future__ import annotations

import pytest

from tests.docs.doc_commands import doc_commands, plans, run_session

pytestmark = pytest.mark.slow


def test_the_readmes_commands_run_as_written(tmp_path, capsys, monkeypatch, shared):
    # the README names no cluster by address; the docs' lines that do are run against a local one
    planned = plans(doc_commands(), scheduler="tcp://127.0.0.1:1")["README.md"]
    assert not any("tcp://" in word for p in planned for word in p.argv)
    assert len(planned) >= 20
    problems = run_session(planned, tmp_path, capsys, monkeypatch, shared)
    assert not problems, "\n".join(problems)
