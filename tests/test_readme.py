"""The README cannot drift from the code: every code block in it runs here."""

import doctest
import re
import subprocess

import pytest

from tests.conftest import ROOT

README = (ROOT / "README.md").read_text()
BLOCKS = re.findall(r"```(\w+)\n(.*?)```", README, flags=re.S)


def blocks(kind):
    return [text for lang, text in BLOCKS if lang == kind]


def test_the_readme_has_the_blocks_this_test_runs():
    assert len(blocks("pycon")) >= 1 and len(blocks("python")) >= 1 and len(blocks("bash")) == 2


@pytest.mark.parametrize("text", blocks("pycon"))
def test_every_pycon_block_gives_the_output_it_shows(text):
    test = doctest.DocTestParser().get_doctest(text, {}, "README.md", "README.md", 0)
    runner = doctest.DocTestRunner(optionflags=doctest.NORMALIZE_WHITESPACE)
    runner.run(test)
    assert runner.summarize(verbose=False).failed == 0


@pytest.mark.parametrize("text", blocks("python"))
def test_every_python_block_runs(text):
    exec(compile(text, "README.md", "exec"), {})


def test_the_quick_start_test_command_is_what_ci_runs():
    install, tests = (block.strip() for block in blocks("bash"))
    ci = [
        line
        for line in (ROOT / ".ci" / "run").read_text().splitlines()
        if line and not line.startswith(("#", "set ", "cd "))
    ]
    assert ci == [tests]
    assert install.startswith("python -m venv .venv && . .venv/bin/activate && python -m pip install . && ")
    assert install.endswith("tnapf-sim run --world corridor")


def test_the_main_jobs_command_is_installed():
    done = subprocess.run(["tnapf-sim", "--help"], capture_output=True, text=True)
    assert done.returncode == 0 and "run" in done.stdout
