"""The wheel build's precompile hook (hatch_build.py), with the compiling process replaced by one
that writes a cache file: it compiles in a scratch copy with numba's default cache location,
ships what that wrote at the same place in the wheel, cleans up, and falls back to a wheel
without the cache when compiling fails. (tests/test_precompile.py checks that such a cache loads
in another tree; tests/test_packaging.py builds a real wheel without it.)"""

import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from tests.conftest import ROOT

sys.path.insert(0, str(ROOT))
import hatch_build  # noqa: E402  (hatchling comes with the test extra)
from tnapf_sim import precompile  # noqa: E402


class _App:
    def __init__(self):
        self.said = []

    def display_info(self, text):
        self.said.append(("info", text))

    def display_warning(self, text):
        self.said.append(("warning", text))


def _hook(tmp_path):
    app = _App()
    hook = hatch_build.PrecompileHook(str(ROOT), {}, None, None, str(tmp_path), "wheel", app)
    return hook, app


def _fake_compile(returncode, seen, entries=None):
    """A compiling process that writes an index for each of ``entries`` (default: every kernel
    tnapf_sim.precompile lists) and one compiled file for A*'s kernel."""
    listed = sorted({(m, k) for m, k, _ in precompile.ENTRIES}) if entries is None else entries

    def run(command, cwd, env, **kwargs):
        seen.update(command=command, cwd=Path(cwd), env=env)
        for module, kernel in listed:
            parts = module.split(".")
            cache = Path(cwd).joinpath(*parts[:-1], "__pycache__")
            cache.mkdir(parents=True, exist_ok=True)
            (cache / f"{parts[-1]}.{kernel}-1.py311.nbi").write_bytes(b"index")
        cache = Path(cwd) / "tnapf_sim" / "planning" / "__pycache__"
        cache.mkdir(parents=True, exist_ok=True)
        (cache / "_astar_kernel.astar_kernel-62.py311.1.nbc").write_bytes(b"code")
        return subprocess.CompletedProcess(command, returncode, "", "precompile: failed here\n")

    return run


def test_a_standard_wheel_ships_the_cache_the_compile_wrote(tmp_path, monkeypatch):
    seen = {}
    monkeypatch.setattr(hatch_build.subprocess, "run", _fake_compile(0, seen))
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "elsewhere"))
    monkeypatch.setenv("NUMBA_OPT", "0")
    hook, app = _hook(tmp_path)
    build_data = {"force_include": {}}
    hook.initialize("standard", build_data)
    scratch = seen["cwd"]
    assert seen["command"][1:] == ["-m", "tnapf_sim.precompile", "--jobs", "2"]
    assert not [k for k in seen["env"] if k.startswith("NUMBA_")]  # numba's defaults, no builder's setting
    assert seen["env"]["PYTHONPATH"].split(":")[0] == str(scratch)
    assert (scratch / "tnapf_sim" / "planning" / "_astar_kernel.py").is_file()  # the copy compiles
    written = sorted(scratch.rglob("__pycache__/*.nb[ic]"))
    assert len(written) == len({(m, k) for m, k, _ in precompile.ENTRIES}) + 1
    assert build_data["force_include"] == {str(p): str(p.relative_to(scratch)) for p in written}
    assert "tnapf_sim/planning/__pycache__/_astar_kernel.astar_kernel-62.py311.1.nbc" in (
        build_data["force_include"].values()
    )
    assert [kind for kind, _ in app.said] == ["info"]
    hook.finalize("standard", build_data, str(tmp_path / "x.whl"))
    assert not scratch.exists()


def test_a_kernel_left_uncached_is_said(tmp_path, monkeypatch):
    seen = {}
    only = [("tnapf_sim.planning._astar_kernel", "astar_kernel")]
    monkeypatch.setattr(hatch_build.subprocess, "run", _fake_compile(0, seen, only))
    hook, app = _hook(tmp_path)
    build_data = {"force_include": {}}
    hook.initialize("standard", build_data)
    assert len(build_data["force_include"]) == 2  # what was written still ships
    kind, text = app.said[-1]
    assert kind == "warning" and "tnapf_sim.planning._tnapf_kernel.tnapf_kernel" in text
    assert "astar_kernel," not in text and "no cache written for" in text
    hook.finalize("standard", build_data, str(tmp_path / "x.whl"))


def test_a_failed_compile_builds_the_wheel_without_the_cache_and_says_so(tmp_path, monkeypatch):
    seen = {}
    monkeypatch.setattr(hatch_build.subprocess, "run", _fake_compile(1, seen))
    hook, app = _hook(tmp_path)
    build_data = {"force_include": {}}
    hook.initialize("standard", build_data)
    assert build_data["force_include"] == {}
    assert app.said[-1] == (
        "warning",
        "tnapf_sim: kernels not precompiled (precompile: failed here); they compile on first use",
    )
    hook.finalize("standard", build_data, str(tmp_path / "x.whl"))
    assert not seen["cwd"].exists()


@pytest.mark.parametrize("case", ["editable", "opted out"])
def test_an_editable_build_or_an_opt_out_compiles_nothing(tmp_path, monkeypatch, case):
    def never(*args, **kwargs):
        raise AssertionError("compiled")

    monkeypatch.setattr(hatch_build.subprocess, "run", never)
    hook, _ = _hook(tmp_path)
    if case == "editable":
        version = "editable"
        monkeypatch.setattr(hatch_build.sys, "argv", ["_in_process.py", "get_requires_for_build_editable"])
    else:
        version = "standard"
        monkeypatch.setenv("TNAPF_SIM_PRECOMPILE", "0")
    assert hook.dependencies() == []
    build_data = {"force_include": {}}
    hook.initialize(version, build_data)
    assert build_data["force_include"] == {}


def test_a_standard_build_asks_for_what_compiling_imports(tmp_path, monkeypatch):
    monkeypatch.setattr(hatch_build.sys, "argv", ["_in_process.py", "get_requires_for_build_wheel"])
    monkeypatch.delenv("TNAPF_SIM_PRECOMPILE", raising=False)
    hook, _ = _hook(tmp_path)
    asked = hook.dependencies()
    assert {req.split(">=")[0] for req in asked} == {"numpy", "numba", "scipy", "pyyaml"}
    runtime = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    assert set(asked) <= set(runtime)  # the same versions the installed package asks for


def test_the_scratch_copy_is_the_package_as_the_wheel_ships_it(tmp_path, monkeypatch):
    """hatchling's own walk picks the files, so the copy's content stamps are the installed
    tree's (a git-ignored file in the checkout stays out of both)."""
    from hatchling.builders.wheel import WheelBuilder

    builder = WheelBuilder(str(ROOT))
    seen: dict = {}
    copied: dict = {}

    def run(command, cwd, env, **kwargs):
        seen["cwd"] = Path(cwd)
        files = {str(p.relative_to(cwd)) for p in Path(cwd).rglob("*") if p.is_file()}
        copied["files"] = files
        return subprocess.CompletedProcess(command, 1, "", "stop here\n")

    monkeypatch.setattr(hatch_build.subprocess, "run", run)
    config, metadata = builder.config, builder.metadata
    hook = hatch_build.PrecompileHook(str(ROOT), {}, config, metadata, str(tmp_path), "wheel", _App())
    hook.initialize("standard", {"force_include": {}})
    shipped = {inside for _, inside in hook._package_files()}
    assert copied["files"] == shipped
    assert "tnapf_sim/planning/_astar_kernel.py" in shipped and "tnapf_sim/precompile.py" in shipped
    assert not [p for p in shipped if "__pycache__" in p or not p.startswith("tnapf_sim/")]
    hook.finalize("standard", {}, str(tmp_path / "x.whl"))
    assert not seen["cwd"].exists()
