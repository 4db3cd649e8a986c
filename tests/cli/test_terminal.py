"""Every command as a user runs it in a terminal: under a pseudo-terminal, where progress bars
switch on, as well as with pipes (the other tests). CI's own environment variable is removed, so
the terminal code paths run in CI too."""

import fcntl
import os
import pty
import select
import shutil
import struct
import subprocess
import sys
import termios
import time

import pytest

from tests.conftest import MOVINGAI


def run_in_pty(args, timeout=180.0, ctrl_c_after=None):
    """Run ``python -m ARGS`` with stdin, stdout and stderr on a pseudo-terminal; (status, output).

    With ``ctrl_c_after`` (bytes), type Ctrl-C once the output shows them: the pty is then the
    child's controlling terminal, so the SIGINT reaches its whole process group, workers included,
    as in a real terminal.
    """
    master, slave = pty.openpty()
    # a terminal has a size (a bare pty is 0 x 0, and progress bars then draw nothing)
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 30, 100, 0, 0))
    env = {k: v for k, v in os.environ.items() if k != "CI"}

    def controlling_terminal():
        os.setsid()
        fcntl.ioctl(0, termios.TIOCSCTTY, 0)

    proc = subprocess.Popen(
        [sys.executable, "-m", *args], stdin=slave, stdout=slave, stderr=slave, env=env, close_fds=True,
        preexec_fn=controlling_terminal if ctrl_c_after is not None else None,
    )  # fmt: skip
    os.close(slave)
    chunks = []
    typed = False
    deadline = time.monotonic() + timeout
    try:
        while time.monotonic() < deadline:
            ready, _, _ = select.select([master], [], [], 0.5)
            if ready:
                try:
                    data = os.read(master, 65536)
                except OSError:  # EIO: the child closed its end
                    break
                if not data:
                    break
                chunks.append(data)
                if ctrl_c_after is not None and not typed and ctrl_c_after in b"".join(chunks):
                    os.write(master, b"\x03")
                    typed = True
            elif proc.poll() is not None:
                break
        else:
            proc.kill()
            pytest.fail(f"{' '.join(args)} did not finish in {timeout} s under a terminal")
        status = proc.wait(timeout=30)
    finally:
        os.close(master)
    return status, b"".join(chunks).decode(errors="replace")


@pytest.mark.slow
def test_mapping_in_a_terminal(tmp_path):
    status, out = run_in_pty(["tnapf_sim.mapping", "--world", "corridor", "--out", str(tmp_path / "m")])
    assert status == 0, out
    assert "Traceback" not in out and "sim s" in out  # the progress bar ran
    assert (tmp_path / "m" / "map.yaml").exists()


@pytest.mark.slow
def test_table1_in_a_terminal(tmp_path):
    status, out = run_in_pty(
        ["tnapf_sim.table1", "--maps", "3", "--repeats", "1", "--workers", "1", "--out", str(tmp_path / "t")]
    )
    assert status == 0, out
    assert "Traceback" not in out and "map" in out
    assert (tmp_path / "t" / "table1.json").exists()


def test_movingai_in_a_terminal():
    status, out = run_in_pty(
        ["tnapf_sim.movingai", str(MOVINGAI / "arena.map"), str(MOVINGAI / "arena.map.scen")]
    )
    assert status == 0, out
    assert "Traceback" not in out


def test_run_in_a_terminal(tmp_path, corridor_run_dir):
    # one planner on the session run's map: planning and the drive draw their bars (mapping draws
    # its own in the mapping test above); the golden run drives all three
    args = [
        "tnapf_sim.run", "--world", "corridor", "--planners", "tnapf", "--map",
        str(corridor_run_dir / "run" / "map.yaml"), "--out", str(tmp_path / "r"),
    ]  # fmt: skip
    status, out = run_in_pty(args)
    assert status == 0, out
    assert "Traceback" not in out and "Table 3" in out
    assert (tmp_path / "r" / "metrics.json").exists()


def test_a_bad_option_in_a_terminal_is_one_line(tmp_path):
    status, out = run_in_pty(["tnapf_sim.run", "--inflation", "-1", "--out", str(tmp_path / "r")])
    assert status == 2 and "Traceback" not in out
    assert len([line for line in out.splitlines() if line.strip()]) == 1


def test_the_dispatcher_and_its_listings_in_a_terminal(tmp_path):
    for args in (["tnapf_sim.cli", "--help"], ["tnapf_sim.cli", "planners"], ["tnapf_sim.cli", "worlds"]):
        status, out = run_in_pty(args, timeout=60)
        assert status == 0 and "Traceback" not in out, out


def test_report_in_a_terminal(tmp_path, corridor_run_dir):
    # on the corridor run the suite shares (a run in a terminal is the test above)
    run_dir = tmp_path / "r"
    shutil.copytree(corridor_run_dir / "run", run_dir)
    status, out = run_in_pty(["tnapf_sim.cli", "report", str(run_dir)], timeout=60)
    assert status == 0 and "Traceback" not in out, out
    assert "## Table 3" in (run_dir / "report.md").read_text()


@pytest.mark.slow
def test_sweep_in_a_terminal_shows_jobs_rate_and_time_left_and_ctrl_c_is_clean(tmp_path):
    spec = tmp_path / "spec.yaml"
    # 8 jobs of 20 Table 1 maps of 150 x 150, about a second each: long enough for the Ctrl-C to
    # land after the first and well before the last
    spec.write_text("experiment: table1\nmaps: 160\nchunk: 20\nsize: 150\nratios: [0.25]\nrepeats: 3\n")
    out = tmp_path / "out"
    args = ["tnapf_sim.cli", "sweep", str(spec), "--out", str(out), "--workers", "2"]
    status, text = run_in_pty(args, ctrl_c_after=b"1/8")
    assert status == 130, text
    assert "s/job" in text and "<" in text  # tqdm's rate and time left
    # the workers got the Ctrl-C too, and none of them printed a traceback
    assert "Traceback" not in text and "KeyboardInterrupt" not in text
    assert "finished job(s) are kept" in text
    # the rerun on one worker (one process to start, not two): what the first kept is skipped
    # however many workers run the rest
    status, text = run_in_pty([*args[:-1], "1"])
    assert status == 0 and "Traceback" not in text, text
    assert "skipped (done by an earlier invocation)" in text


def test_a_terminal_without_a_width_gets_the_plain_progress_lines(monkeypatch):
    # `script -qc CMD /dev/null` makes a pseudo-terminal 0 columns wide: a bar drew nothing there
    from tnapf_sim.cli import common

    class Tty:
        def isatty(self):
            return True

        def fileno(self):
            return 2

    monkeypatch.delenv("CI", raising=False)
    monkeypatch.setattr(common.sys, "stderr", Tty())
    for columns, bar in ((0, False), (100, True)):
        monkeypatch.setattr(common.os, "get_terminal_size", lambda fd, c=columns: os.terminal_size((c, 30)))
        assert common.interactive() is bar
