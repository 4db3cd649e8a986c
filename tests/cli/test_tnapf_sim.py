"""The tnapf-sim command and the manners every subcommand shares: help, outputs, Ctrl-C.

Through ``tnapf_sim.cli.main`` in this process (``tnapf_sim_cli``, see tests/conftest.py), but
where the process itself is the subject: the console script, ``python -m tnapf_sim.cli``, Ctrl-C."""

import os
import signal
import subprocess
import sys
import time
from importlib.metadata import entry_points

import pytest

from tnapf_sim.cli import SUBCOMMANDS
from tnapf_sim.nav.map_store import MAP_CACHE_ENV
from tnapf_sim.planning import available_planners
from tnapf_sim.world.spec import available_worlds


@pytest.fixture
def tnapf_sim(tnapf_sim_cli):
    return tnapf_sim_cli


def test_the_console_script_is_installed_and_points_at_the_dispatcher():
    (script,) = [e for e in entry_points(group="console_scripts") if e.name == "tnapf-sim"]
    assert script.value == "tnapf_sim.cli:main"


def test_python_m_tnapf_sim_cli_is_the_dispatcher_with_its_exit_statuses():
    env = {**os.environ, "COLUMNS": "200"}
    done = subprocess.run(
        [sys.executable, "-m", "tnapf_sim.cli", "--help"],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
    )
    assert done.returncode == 0 and all(f"  {name}" in done.stdout for name in SUBCOMMANDS)
    wrong = subprocess.run(
        [sys.executable, "-m", "tnapf_sim.cli", "tabel1"], capture_output=True, text=True, timeout=120
    )
    assert wrong.returncode == 2 and wrong.stderr.strip().endswith("did you mean 'table1'?")


def test_usage_lists_every_command_and_an_unknown_one_suggests_the_nearest(tnapf_sim):
    done = tnapf_sim("--help")
    assert done.returncode == 0
    for name in SUBCOMMANDS:
        assert f"  {name}" in done.stdout
    assert tnapf_sim().returncode == 2
    wrong = tnapf_sim("tabel1")
    assert wrong.returncode == 2 and "did you mean 'table1'?" in wrong.stderr
    assert len(wrong.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("name", [n for n in SUBCOMMANDS if n not in ("planners", "worlds")])
def test_every_subcommands_help_shows_defaults_and_no_markup(tnapf_sim, name):
    done = tnapf_sim(name, "--help")
    assert done.returncode == 0, done.stderr
    text = done.stdout
    assert text.startswith(f"usage: tnapf-sim {name}")
    assert "``" not in text and ":func:" not in text  # no reST markup
    if name in ("run", "table1", "mapping"):
        assert "--out OUT" in text and "(default: out/" in text and "--overwrite" in text
        assert "(default: 0)" in text  # the seed
    if name in ("run", "mapping"):
        assert all(world in text for world in available_worlds())
    if name == "run":
        assert all(planner in text for planner in available_planners())
    if name == "table1":
        assert "(default: 0.15,0.25,0.35)" in text and "(default: clustered)" in text


def test_planners_and_worlds_list_what_can_be_named(tnapf_sim):
    planners = tnapf_sim("planners").stdout
    for name in available_planners():
        assert f"{name}: " in planners
    assert "region_radius = None" in planners and "expander = 'astar'" in planners
    worlds = tnapf_sim("worlds").stdout
    assert [line.split(":")[0] for line in worlds.splitlines()] == available_worlds()


@pytest.mark.parametrize("command", ["run", "table1", "mapping"])
def test_an_unwritable_out_is_refused_before_any_work(tnapf_sim, command, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    for out, message in ((blocker, "exists and is not a folder"), (blocker / "sub", "is not a folder")):
        t0 = time.monotonic()
        done = tnapf_sim(command, "--out", str(out))
        assert done.returncode == 2 and message in done.stderr, done.stderr
        assert len(done.stderr.strip().splitlines()) == 1
        assert time.monotonic() - t0 < 30  # refused at once, not after the work


def test_a_second_run_does_not_replace_the_first_without_overwrite(tnapf_sim, tmp_path):
    out = tmp_path / "t1"
    assert (
        tnapf_sim("table1", "--maps", "2", "--repeats", "1", "--workers", "1", "--out", str(out)).returncode
        == 0
    )
    first = (out / "table1.json").read_bytes()
    again = tnapf_sim("table1", "--maps", "3", "--repeats", "1", "--workers", "1", "--out", str(out))
    assert again.returncode == 2 and "--overwrite" in again.stderr
    assert len(again.stderr.strip().splitlines()) == 1
    assert (out / "table1.json").read_bytes() == first
    forced = tnapf_sim(
        "table1", "--maps", "3", "--repeats", "1", "--workers", "1", "--out", str(out), "--overwrite"
    )
    assert forced.returncode == 0 and (out / "table1.json").read_bytes() != first


@pytest.mark.slow
def test_ctrl_c_ends_with_one_line_and_status_130_and_leaves_no_output(tmp_path):
    out = tmp_path / "run"
    # the session's map folder would hand this run its map at once: it must be mapping
    env = {k: v for k, v in os.environ.items() if k != MAP_CACHE_ENV}
    proc = subprocess.Popen(
        [sys.executable, "-m", "tnapf_sim.cli", "run", "--out", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    # wait until it is mapping, then interrupt as a terminal's Ctrl-C does. The corridor's mapping
    # took under a second in a fast hour, so the run may have gone on to plan or drive by then:
    # whatever it was doing, the progress lines it printed stand and one line ends them.
    deadline = time.monotonic() + 60
    line = ""
    while time.monotonic() < deadline and "mapping" not in line:
        line = proc.stderr.readline()
    time.sleep(0.2)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130
    lines = err.strip().splitlines()
    assert lines[-1] == "run: interrupted; no output file is left half-written"
    assert all(x.startswith("run: ") and "interrupted" not in x for x in lines[:-1]), lines  # progress
    assert not out.exists()
