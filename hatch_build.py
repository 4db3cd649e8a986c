"""Wheel build step: compile the main job's numba kernels and ship numba's cache in the wheel.

A fresh install's first ``tnapf-sim run`` would otherwise spend 60-95 s of one core compiling
(``tnapf_sim/precompile.py`` says which kernels, and why a cache built here is valid in the
installed tree). The package is copied to a scratch folder, ``python -m tnapf_sim.precompile``
compiles there in two processes with numba's default cache location (``__pycache__`` beside each
module), and the cache files are added to the wheel at the same places.

Only the standard wheel (``pip install .``) does this; an editable install (``pip install -e``)
compiles on first use in the checkout, where the test suite compiles everything it needs anyway
(tests/conftest.py). ``TNAPF_SIM_PRECOMPILE=0`` skips it. If compiling fails the wheel is built
without the cache, with a warning: numba then compiles on first use, as it always could.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from hatchling.builders.hooks.plugin.interface import BuildHookInterface

#: What compiling needs besides the standard library: numba itself and what the kernel modules
#: import (the versions the runtime dependencies ask for; pyproject.toml).
COMPILE_REQUIRES = ["numpy>=1.26", "numba>=0.59", "scipy>=1.11", "pyyaml>=6.0"]


def _wanted() -> bool:
    return os.environ.get("TNAPF_SIM_PRECOMPILE", "1") != "0"


def _entry_kernels(tree: Path) -> list[tuple[str, str]]:
    """``(module, kernel)`` of every entry the precompile lists, read from the scratch copy."""
    sys.path.insert(0, str(tree.parent))
    try:
        import importlib

        listed = importlib.import_module("tnapf_sim.precompile").ENTRIES
    except Exception:  # noqa: BLE001 - a build hook must not fail the build over a check
        return []
    finally:
        sys.path.remove(str(tree.parent))
    return sorted({(module, kernel) for module, kernel, _ in listed})


def _has_index(tree: Path, module: str, kernel: str) -> bool:
    parts = module.split(".")
    cache = tree.parent.joinpath(*parts[:-1], "__pycache__")
    return any(cache.glob(f"{parts[-1]}.{kernel}-*.nbi"))


class PrecompileHook(BuildHookInterface):
    PLUGIN_NAME = "custom"

    def dependencies(self) -> list[str]:
        # An editable build compiles nothing (initialize), so its build environment is spared
        # numba and scipy; the PEP 517 hook asked for reaches here without the build's version,
        # but pip's hook runner (pyproject_hooks) names it on its helper process's command line.
        if not _wanted() or "get_requires_for_build_editable" in sys.argv:
            return []
        return COMPILE_REQUIRES

    def initialize(self, version: str, build_data: dict) -> None:
        self._scratch = None
        if version != "standard" or not _wanted():
            return
        root = Path(self.root)
        self._scratch = Path(tempfile.mkdtemp(prefix="tnapf_sim_precompile_"))
        tree = self._scratch / "tnapf_sim"
        shipped = self._package_files()
        if shipped is None:
            shutil.copytree(root / "tnapf_sim", tree, ignore=shutil.ignore_patterns("__pycache__"))
        for source, inside in shipped or ():
            (self._scratch / inside).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, self._scratch / inside)
        # numba's defaults: its cache beside the modules, and no setting of the builder's shell
        # (NUMBA_OPT, NUMBA_BOUNDSCHECK, ...) compiled into kernels that every later run loads
        env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
        env["PYTHONPATH"] = os.pathsep.join(p for p in (str(self._scratch), env.get("PYTHONPATH")) if p)
        self.app.display_info("tnapf_sim: compiling the main job's numba kernels for the wheel (a minute)")
        try:
            done = subprocess.run(
                [sys.executable, "-m", "tnapf_sim.precompile", "--jobs", "2"],
                cwd=self._scratch, env=env, capture_output=True, text=True, timeout=3600,
            )  # fmt: skip
        except (OSError, subprocess.TimeoutExpired) as exc:
            self._skip(str(exc))
            return
        if done.returncode != 0:
            tail = (done.stderr or done.stdout).strip().splitlines()[-1:] or ["no output"]
            self._skip(tail[0])
            return
        for path in sorted(tree.rglob("__pycache__/*.nb[ic]")):
            build_data["force_include"][str(path)] = str(path.relative_to(self._scratch))
        missing = [f"{m}.{k}" for m, k in _entry_kernels(tree) if not _has_index(tree, m, k)]
        if missing:
            listed = ", ".join(missing)
            self.app.display_warning(f"tnapf_sim: no cache written for {listed}; those compile on first use")

    def _package_files(self) -> list[tuple[str, str]] | None:
        """``(source, path in the wheel)`` of the package's files, as hatchling selects them for
        the wheel (git-ignored files left out), so that the compiled tree hashes to the content
        stamp the installed tree will have; None where hatchling's walk cannot be had."""
        try:
            selected = self.build_config.builder.recurse_selected_project_files()
            files = [(f.path, f.distribution_path) for f in selected]
        except Exception:  # noqa: BLE001 - then the whole folder is copied instead
            return None
        return [(path, inside) for path, inside in files if inside.startswith("tnapf_sim/")] or None

    def _skip(self, why: str) -> None:
        self.app.display_warning(f"tnapf_sim: kernels not precompiled ({why}); they compile on first use")

    def finalize(self, version: str, build_data: dict, artifact_path: str) -> None:
        scratch = getattr(self, "_scratch", None)
        if scratch is not None:
            shutil.rmtree(scratch, ignore_errors=True)
