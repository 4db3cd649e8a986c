"""The kernels a wheel precompiles (tnapf_sim/precompile.py) are the ones the main job calls, and a
cache compiled in one tree loads, without compiling, in a copy elsewhere with new file times (as
a wheel's cache does in site-packages)."""

import inspect
import json
import os
import shutil
import subprocess
import sys
import textwrap

import pytest

from tests.conftest import ROOT
from tnapf_sim import precompile
from tnapf_sim.nav.map_store import MAP_CACHE_ENV

# Runs the main job with every call from Python that needed a kernel's dispatch (a compile or a
# cache load: in-kernel calls never pass here) recorded, and prints those kernels' signatures.
_RECORD_MAIN_JOB = textwrap.dedent(
    """
    import json, sys
    from numba.core import dispatcher
    called = []
    original = dispatcher.Dispatcher._compile_for_args
    def recording(self, *args, **kws):
        called.append(self)
        return original(self, *args, **kws)
    dispatcher.Dispatcher._compile_for_args = recording
    from tnapf_sim.cli import main
    code = main(["run", "--world", "corridor", "--out", *sys.argv[1:]])
    seen = sorted({(d.py_func.__module__, d.py_func.__name__, str(s)) for d in called for s in d.signatures})
    print(json.dumps({"code": code, "kernels": seen}))
    """
)


def _kernels_called(argv, env=None) -> tuple[int, set[tuple[str, str, str]]]:
    """The exit code of ``tnapf-sim run --world corridor --out ARGV...``, run in a subprocess with
    ``_RECORD_MAIN_JOB``, and ``(module, kernel, signature)`` of every entry kernel it called."""
    done = subprocess.run(
        [sys.executable, "-c", _RECORD_MAIN_JOB, *argv],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=900,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]
    report = json.loads(done.stdout.strip().splitlines()[-1])
    return report["code"], {tuple(k) for k in report["kernels"]}


def test_every_entry_names_a_cached_kernel_and_parses_to_its_arity():
    import numba.core.registry

    assert len(precompile.ENTRIES) == len(set(precompile.ENTRIES))
    for module, name, signature in precompile.ENTRIES:
        kernel = getattr(__import__(module, fromlist=[name]), name)
        assert isinstance(kernel, numba.core.registry.CPUDispatcher), (module, name)
        assert type(kernel._cache).__name__ != "NullCache", f"{module}.{name} is not cached"
        args = precompile.parse_signature(signature)
        assert len(args) == len(inspect.signature(kernel.py_func).parameters), (module, name)
        assert str(tuple(args)) == signature, (module, name)  # as numba prints it: "(int64,)" for one


def test_the_main_job_calls_exactly_the_precompiled_main_job_kernels(tmp_path):
    # as a user's first run: mapping too, not a map the suite's cache already holds
    env = {k: v for k, v in os.environ.items() if k != MAP_CACHE_ENV}
    code, called = _kernels_called([str(tmp_path / "out")], env)
    assert code == 0
    listed = set(precompile.MAIN_JOB_KERNELS)
    assert called == listed, (
        "tnapf_sim/precompile.py's MAIN_JOB_KERNELS is out of date; the main job called:\n"
        + "\n".join(map(repr, sorted(called)))
    )


@pytest.mark.parametrize("controller, module", [("dwb", "_dwb_kernel"), ("mppi", "_mppi_kernel")])
def test_a_drive_with_nav2s_controllers_calls_exactly_their_precompiled_kernels(tmp_path, controller, module):
    config = tmp_path / "run.yaml"
    config.write_text(f"navigation:\n  controller_plugin: {controller}\n")
    argv = [str(tmp_path / "out"), "--planners", "tnapf", "--config", str(config)]
    # the run's own exit code says whether the drive arrived, which is not this test's subject
    _, called = _kernels_called(argv)
    called = {k for k in called if k[0].startswith("tnapf_sim.control.")}
    listed = {e for e in precompile.CONTROLLER_KERNELS if e[0] == f"tnapf_sim.control.{module}"}
    assert called == listed and listed, (
        "tnapf_sim/precompile.py's CONTROLLER_KERNELS is out of date; the drive called:\n"
        + "\n".join(map(repr, sorted(called)))
    )


_CHECK = textwrap.dedent(
    """
    import importlib, json
    from tnapf_sim import precompile
    precompile.compile_entries(precompile.ENTRIES)
    stats = {}
    for module, name, _ in precompile.ENTRIES:
        s = getattr(importlib.import_module(module), name).stats
        stats[f"{module}.{name}"] = [sum(s.cache_hits.values()), sum(s.cache_misses.values()), s.cache_path]
    print(json.dumps(stats))
    """
)


def _compile_in(tree):
    """Runs precompile with ``tree`` first on the path and numba's default cache location (beside
    the modules, as in an installed wheel); returns each entry's cache hits, misses and path."""
    env = {"PATH": "", "PYTHONPATH": str(tree), "HOME": str(tree)}
    done = subprocess.run(
        [sys.executable, "-c", _CHECK], cwd=tree, env=env, capture_output=True, text=True, timeout=1800
    )
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_a_cache_compiled_in_one_tree_loads_in_a_copy_without_compiling(tmp_path):
    build, installed = tmp_path / "build", tmp_path / "installed"
    # the checkout's own cache comes along, so this compiles only what the suite has not
    shutil.copytree(ROOT / "tnapf_sim", build / "tnapf_sim", ignore=shutil.ignore_patterns("*.pyc"))
    _compile_in(build)
    shutil.copytree(build / "tnapf_sim", installed / "tnapf_sim")
    for source in (installed / "tnapf_sim").rglob("*.py"):
        source.touch()  # new modification times, as an install gives: the content keys the cache
    stats = _compile_in(installed)
    assert len(stats) == len({(m, n) for m, n, _ in precompile.ENTRIES})
    for kernel, (hits, misses, where) in stats.items():
        assert where.startswith(str(installed / "tnapf_sim")), (kernel, where)
        assert misses == 0 and hits >= 1, (kernel, hits, misses)


@pytest.mark.parametrize("argv", [["--jobs", "0"], ["--group", "5"]])
def test_bad_arguments_end_with_one_line_and_exit_2(argv):
    done = subprocess.run(
        [sys.executable, "-m", "tnapf_sim.precompile", *argv], cwd=ROOT, capture_output=True, text=True
    )
    assert done.returncode == 2
    assert done.stderr.strip().splitlines()[-1].startswith("python -m tnapf_sim.precompile: error: --")


def test_a_cold_cache_is_said_in_one_line_and_compiled_in_two_processes(monkeypatch, capsys):
    from pathlib import Path

    import tnapf_sim.kernel_cache

    calls = []
    monkeypatch.setattr(precompile, "main", lambda argv: calls.append(argv) or 0)
    monkeypatch.setattr(tnapf_sim.kernel_cache, "uncompiled_directories", lambda: [])
    precompile.compile_if_cold("run")
    assert calls == [] and capsys.readouterr().err == ""  # warm: nothing said, nothing compiled
    cold = [Path("/x/planning"), Path("/x/slam")]
    monkeypatch.setattr(tnapf_sim.kernel_cache, "uncompiled_directories", lambda: cold)
    precompile.compile_if_cold("run")
    assert calls == [["--jobs", "2"]]
    assert capsys.readouterr().err == (
        "run: compiling the planning, slam kernels for numba's cache first (once; later runs load them)\n"
    )


@pytest.mark.parametrize("jobs", [1, 2, 3])
def test_the_groups_cover_every_entry_once(jobs):
    split = precompile.groups(jobs)
    assert len(split) == min(jobs, 2)
    flat = [entry for group in split for entry in group]
    assert sorted(flat) == sorted(precompile.ENTRIES)
    if jobs > 1:  # TNAPF's kernel, the slowest to compile, apart from the main job's others
        assert ("tnapf_sim.planning._tnapf_kernel", "tnapf_kernel") in [e[:2] for e in split[0]]
        assert all(e in precompile.MAIN_JOB_KERNELS for e in split[1])


def test_the_kernels_compile_with_only_what_the_wheel_build_installs():
    """The wheel's build environment has numba, numpy, scipy and PyYAML only (hatch_build.py):
    an import of anything else on the way to an entry kernel would leave every wheel without its
    cache. Every other third-party import is refused here."""
    sys.path.insert(0, str(ROOT))
    import hatch_build

    allowed = {req.split(">=")[0] for req in hatch_build.COMPILE_REQUIRES} | {"llvmlite", "tnapf_sim"}
    allowed = {"yaml" if name == "pyyaml" else name for name in allowed}
    code = textwrap.dedent(
        f"""
        import importlib, importlib.abc, sys
        ALLOWED = {sorted(allowed)!r}
        class Block(importlib.abc.MetaPathFinder):
            def find_spec(self, name, path=None, target=None):
                top = name.split(".")[0]
                if top not in ALLOWED and top not in sys.stdlib_module_names and not top.startswith("_"):
                    raise ImportError(f"{{name}} is not in the wheel's build environment")
                return None
        sys.meta_path.insert(0, Block())
        from tnapf_sim import precompile
        for module, name, signature in precompile.ENTRIES:
            getattr(importlib.import_module(module), name)
            precompile.parse_signature(signature)
        print("ok")
        """
    )
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0 and done.stdout.strip().endswith("ok"), done.stderr[-2000:]
