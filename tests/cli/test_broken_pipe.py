"""Output piped into a reader that stops early (``tnapf-sim ... | head -1``): the command ends
quietly with a shell's SIGPIPE status, not a BrokenPipeError traceback."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from tnapf_sim.cli.common import BROKEN_PIPE


def _with_the_reader_gone(args, tmp_path, buffered):
    """Run ``python -m tnapf_sim.cli ARGS`` with standard output a pipe closed before the command
    writes to it (the interpreter takes longer to start than this takes). Buffered, as Python
    writes to a pipe by default, short output only leaves at the end; unbuffered, each print."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}
    if not buffered:
        env["PYTHONUNBUFFERED"] = "1"
    proc = subprocess.Popen(
        [sys.executable, "-m", "tnapf_sim.cli", *args],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=tmp_path, env=env,
    )  # fmt: skip
    proc.stdout.close()
    err = proc.stderr.read().decode()
    return proc.wait(timeout=120), err


@pytest.mark.parametrize("buffered", [True, False])
@pytest.mark.parametrize(
    "args",
    [
        ["planners"],  # a listing, outside the guarded commands
        ["--version"],  # the dispatcher's own
        ["table1", "--maps", "2", "--ratios", "0.2", "--out", "t1"],  # a guarded command
    ],
)
def test_a_reader_that_went_away_ends_the_command_quietly(args, buffered, tmp_path):
    status, err = _with_the_reader_gone(args, tmp_path, buffered)
    assert status == BROKEN_PIPE == 141, err
    assert "Traceback" not in err and "BrokenPipeError" not in err, err
