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


def _fake_compile(returncode, seen):
    def run(command, cwd, env, **kwargs):
        seen.update(command=command, cwd=Path(cwd), env=env)
        cache = Path(cwd) / "tnapf_sim" / "planning" / "__pycache__"
        cache.mkdir(parents=True, exist_ok=True)
        (cache / "_astar_kernel.astar_kernel-62.py311.nbi").write_bytes(b"index")
        (cache / "_astar_kernel.astar_kernel-62.py311.1.nbc").write_bytes(b"code")
        return subprocess.CompletedProcess(command, returncode, "", "precompile: failed here\n")

    return run


def test_a_standard_wheel_ships_the_cache_the_compile_wrote(tmp_path, monkeypatch):
    seen = {}
    monkeypatch.setattr(hatch_build.subprocess, "run", _fake_compile(0, seen))
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "elsewhere"))
    hook, app = _hook(tmp_path)
    build_data = {"force_include": {}}
    hook.initialize("standard", build_data)
    scratch = seen["cwd"]
    assert seen["command"][1:] == ["-m", "tnapf_sim.precompile", "--jobs", "2"]
    assert "NUMBA_CACHE_DIR" not in seen["env"]  # numba's default: beside the modules
    assert seen["env"]["PYTHONPATH"].split(":")[0] == str(scratch)
    assert (scratch / "tnapf_sim" / "planning" / "_astar_kernel.py").is_file()  # the copy compiles
    assert build_data["force_include"] == {
        str(scratch / "tnapf_sim/planning/__pycache__/_astar_kernel.astar_kernel-62.py311.1.nbc"): (
            "tnapf_sim/planning/__pycache__/_astar_kernel.astar_kernel-62.py311.1.nbc"
        ),
        str(scratch / "tnapf_sim/planning/__pycache__/_astar_kernel.astar_kernel-62.py311.nbi"): (
            "tnapf_sim/planning/__pycache__/_astar_kernel.astar_kernel-62.py311.nbi"
        ),
    }
    assert [kind for kind, _ in app.said] == ["info"]
    hook.finalize("standard", build_data, str(tmp_path / "x.whl"))
    assert not scratch.exists()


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
