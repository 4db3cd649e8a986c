"""Compile the kernels the main job calls into numba's cache ahead of its first run.

``tnapf-sim run --world corridor`` calls 16 compiled entry kernels (planning and its scratch
buffers, the particle filter, the scan matcher, the obstacle layer, the world's distance).
Compiled on first use they take 60-95 s of one core; loaded from numba's cache, well under a
second. A wheel built from this project (``pip install .``) compiles them at build time, two
processes at once (``hatch_build.py`` runs ``python -m tnapf_sim.precompile``), and ships the
cache files beside the modules, where numba looks for them. The cache of every package here is
keyed on the content of its kernel sources (``kernel_cache``), not on file times, so a cache
written in the build tree is fresh in the installed tree as long as the numba version and the
processor are the same; if they differ, numba compiles on first use as it would without it.

The signatures are the ones the main job's calls have (argument types, array layouts), written as
numba prints them. ``tests/test_precompile.py`` runs the main job and fails, printing the list to
put here, if it called any entry kernel or signature not listed (or no longer calls one listed).

Pure numba and numpy (and what the kernel modules import): no simulator, so the build needs
neither PyBullet nor a display.
"""

from __future__ import annotations

import argparse
import importlib
import subprocess
import sys
import time
from pathlib import Path

#: ``(module, kernel, signature)`` for every entry kernel the main job calls from Python, in
#: compile order within a group. Helpers the kernels call are compiled (and cached) with them.
MAIN_JOB_KERNELS: tuple[tuple[str, str, str], ...] = (
    (
        "tnapf_sim.planning._tnapf_kernel",
        "tnapf_kernel",
        "(Array(uint8, 2, 'C', False, aligned=True), int64, int64, int64, int64, int64, int64,"
        " int64, int64, bool, bool, bool, bool, bool, bool, int64,"
        " Array(uint8, 1, 'C', False, aligned=True))",
    ),
    ("tnapf_sim.planning._workspace", "_allocate", "(int64,)"),
    ("tnapf_sim.planning._astar_kernel", "work_bytes", "(int64, int64, int64)"),
    ("tnapf_sim.planning._tnapf_kernel", "work_bytes", "(int64, int64, bool)"),
    (
        "tnapf_sim.planning._kernels_common",
        "cell_path_shape",
        "(Array(int64, 2, 'C', False, aligned=True), int64, int64, int64, int64)",
    ),
    (
        "tnapf_sim.planning._astar_kernel",
        "astar_kernel",
        "(Array(uint8, 2, 'C', False, aligned=True), int64, int64, int64, int64, int64, int64,"
        " int64, float64, int64, Array(uint8, 1, 'C', False, aligned=True))",
    ),
    (
        "tnapf_sim.planning._global_planner_kernel",
        "astar_potentials",
        "(Array(uint8, 1, 'C', False, aligned=True), int64, int64, float64, float64, float64,"
        " float64, int64, int64, int64, bool, bool, Array(float32, 1, 'C', False, aligned=True),"
        " Array(bool, 1, 'C', False, aligned=True))",
    ),
    (
        "tnapf_sim.planning._global_planner_kernel",
        "clear_endpoint",
        "(Array(uint8, 1, 'C', False, aligned=True), Array(float32, 1, 'C', False, aligned=True),"
        " int64, int64, int64, int64, int64, int64, bool, int64)",
    ),
    (
        "tnapf_sim.planning._global_planner_kernel",
        "gradient_path",
        "(Array(float32, 1, 'C', False, aligned=True), int64, int64, float64, float64, float64,"
        " float64, int64, float64)",
    ),
    (
        "tnapf_sim.slam._match",
        "match_particles",
        "(Array(int32, 3, 'C', False, aligned=True), Array(float32, 2, 'C', False, aligned=True),"
        " Array(int32, 3, 'C', False, aligned=True), Array(float32, 2, 'C', False, aligned=True),"
        " int64, int64, float64, float64, float64, Array(float64, 2, 'C', False, aligned=True),"
        " Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True),"
        " Array(bool, 1, 'C', False, aligned=True), int64, float64, float64, float32, float64,"
        " float64, int64, float64)",
    ),
    (
        "tnapf_sim.slam._kernels",
        "integrate_particles_tiled",
        "(Array(int64, 1, 'C', False, aligned=True), Array(int32, 3, 'C', False, aligned=True),"
        " Array(float32, 2, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True),"
        " Array(int32, 2, 'C', False, aligned=True), Array(int32, 2, 'C', False, aligned=True),"
        " Array(int64, 1, 'C', False, aligned=True), Array(int32, 3, 'C', False, aligned=True),"
        " Array(float32, 2, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True),"
        " Array(int32, 2, 'C', False, aligned=True), Array(int32, 2, 'C', False, aligned=True),"
        " Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True),"
        " int64, int64, float64, float64, float64, Array(float64, 2, 'C', False, aligned=True),"
        " Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True),"
        " Array(int64, 1, 'C', False, aligned=True), float32, float32, float32, float32)",
    ),
    (
        "tnapf_sim.slam._kernels",
        "integrate_scan",
        "(Array(float32, 2, 'C', False, aligned=True), Array(float32, 3, 'C', False, aligned=True),"
        " float64, float64, float64, float64, float64, float64,"
        " Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True),"
        " Array(int64, 1, 'C', False, aligned=True), float32, float32, float32, float32)",
    ),
    (
        "tnapf_sim.localization.map_matcher",
        "_match",
        "(Array(float64, 2, 'C', False, aligned=True), float64, float64, float64, float64,"
        " float64, float64, Array(float64, 1, 'C', False, aligned=True),"
        " Array(float64, 1, 'C', False, aligned=True), float64, float64, float64, float64, int64)",
    ),
    (
        "tnapf_sim.localization.map_matcher",
        "_distances",
        "(Array(float64, 2, 'C', False, aligned=True), float64, float64, float64,"
        " Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True))",
    ),
    (
        "tnapf_sim.grid.obstacle_layer",
        "_trace",
        "(Array(bool, 2, 'C', False, aligned=True), float64, float64, float64, float64, float64,"
        " Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True),"
        " Array(bool, 1, 'C', False, aligned=True), Array(bool, 1, 'C', False, aligned=True),"
        " Array(bool, 1, 'C', False, aligned=True))",
    ),
    (
        "tnapf_sim.world.geometry",
        "_nearest_distance",
        "(float64, float64, Array(float64, 2, 'C', False, aligned=True),"
        " Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True),"
        " Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True),"
        " Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True))",
    ),
)

#: The entry kernels of Nav2's DWB and MPPI (``navigation.controller_plugin: dwb | mppi``), as a
#: drive calls them: the controllers a run configuration selects beside the default pure pursuit.
CONTROLLER_KERNELS: tuple[tuple[str, str, str], ...] = (
    (
        "tnapf_sim.control._dwb_kernel",
        "simulate",
        "(Array(float64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True),"
        " float64, float64, float64, float64, float64, float64, float64, float64, float64, "
        "float64, Array(float64, 3, 'C', False, aligned=True))",
    ),
    (
        "tnapf_sim.control._mppi_kernel",
        "rollout",
        "(Array(float32, 1, 'C', False, aligned=True), Array(float32, 1, 'C', False, "
        "aligned=True), Array(float32, 3, 'C', False, aligned=True), float64, float64, float64, "
        "float64, float64, float64, float64, float64, float64, Array(float32, 2, 'C', False, "
        "aligned=True), Array(float32, 2, 'C', False, aligned=True), Array(float32, 2, 'C', "
        "False, aligned=True), Array(float32, 2, 'C', False, aligned=True), Array(float32, 2, "
        "'C', False, aligned=True), Array(float32, 1, 'C', False, aligned=True))",
    ),
    (
        "tnapf_sim.control._mppi_kernel",
        "furthest_reached",
        "(Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, "
        "aligned=True), Array(float32, 2, 'C', False, aligned=True), Array(float32, 2, 'C', "
        "False, aligned=True), Array(float32, 1, 'C', False, aligned=True))",
    ),
    (
        "tnapf_sim.control._mppi_kernel",
        "critics",
        "(Array(float32, 2, 'C', False, aligned=True), Array(float32, 2, 'C', False, "
        "aligned=True), Array(float32, 2, 'C', False, aligned=True), Array(float32, 2, 'C', "
        "False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float32, 1, 'C', "
        "False, aligned=True), Array(int64, 1, 'C', False, aligned=True), float32, float32, "
        "float32, Array(uint8, 2, 'A', False, aligned=True), float32, float32, float32, int64, "
        "int64, float32, float32, bool, Array(float32, 1, 'C', False, aligned=True), "
        "Array(float32, 2, 'C', False, aligned=True), Array(float32, 1, 'C', False, "
        "aligned=True), Array(bool, 1, 'C', False, aligned=True), int64, int64, Array(float32, 1,"
        " 'C', False, aligned=True), Array(float32, 1, 'C', False, aligned=True), Array(float32, "
        "1, 'C', False, aligned=True))",
    ),
    (
        "tnapf_sim.control._mppi_kernel",
        "update",
        "(Array(float32, 1, 'C', False, aligned=True), Array(float32, 1, 'C', False, "
        "aligned=True), Array(float32, 1, 'C', False, aligned=True), Array(float32, 3, 'C', "
        "False, aligned=True), float64, float64, float64, Array(float32, 1, 'C', False, "
        "aligned=True), Array(float32, 1, 'C', False, aligned=True))",
    ),
    (
        "tnapf_sim.control._mppi_kernel",
        "smooth",
        "(Array(float32, 1, 'C', False, aligned=True), Array(float32, 1, 'C', False, "
        "aligned=True), Array(float32, 1, 'C', False, aligned=True), int64)",
    ),
    (
        "tnapf_sim.control._mppi_kernel",
        "limit",
        "(Array(float32, 1, 'C', False, aligned=True), Array(float32, 1, 'C', False, "
        "aligned=True), float64, float64, float64, float64, float64, float64, float64, float64, "
        "float64, float64)",
    ),
)

#: Everything this module compiles.
ENTRIES = MAIN_JOB_KERNELS + CONTROLLER_KERNELS

#: TNAPF's kernel (with its regions and searches) takes about as long to compile as the rest of
#: the main job's together (38 s and 41 s of one core), the controllers' a few seconds.
_ALONE = ("tnapf_sim.planning._tnapf_kernel", "tnapf_kernel")


def parse_signature(text: str) -> tuple:
    """The numba argument types of a signature as numba prints it (``str(sig)``)."""
    from numba.core import types

    names = {name: getattr(types, name) for name in dir(types) if not name.startswith("_")}
    names["bool"] = types.boolean  # numba prints boolean as "bool"
    parsed = eval(text, {"__builtins__": {}}, names)  # noqa: S307 - our own constant strings
    return parsed if isinstance(parsed, tuple) else (parsed,)


def groups(jobs: int) -> list[list[tuple[str, str, str]]]:
    """The entries for one process, or split in two of about equal compile time: TNAPF's kernel
    with the controllers', and the rest of the main job's. (More processes would not help: the
    first group is one kernel's compile.)"""
    if jobs <= 1:
        return [list(ENTRIES)]
    first = [e for e in MAIN_JOB_KERNELS if e[:2] == _ALONE] + list(CONTROLLER_KERNELS)
    return [first, [e for e in MAIN_JOB_KERNELS if e[:2] != _ALONE]]


def compile_entries(entries) -> list[str]:
    """Compile (or load from the cache) each entry; returns ``module.kernel`` of each."""
    done = []
    for module, name, signature in entries:
        kernel = getattr(importlib.import_module(module), name)
        kernel.compile(parse_signature(signature))
        done.append(f"{module}.{name}")
    return done


def compile_if_cold(prog: str) -> None:
    """On a cold numba cache (an editable install, a new ``NUMBA_CACHE_DIR``, an edit of a kernel
    file; a wheel ships the cache): one line saying why the wait, then :data:`ENTRIES` compiled in
    two processes at once, 43-52 s on this project's 2-core machine instead of the 60-95 s
    of compiling them one by one as the job calls them. Kernels not among them (another planner,
    AMCL) still compile on first use; if compiling here fails, the job compiles what it calls."""
    from tnapf_sim.kernel_cache import uncompiled_directories

    cold = uncompiled_directories()
    if cold:
        names = ", ".join(p.name for p in cold)
        says = f"compiling the {names} kernels for numba's cache first (once; later runs load them)"
        print(f"{prog}: {says}", file=sys.stderr, flush=True)
        main(["--jobs", "2"])


#: Far more than compiling the main job's kernels takes on a slow machine (about 80 s on one core).
TIMEOUT_S = 1800


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m tnapf_sim.precompile",
        description="Compile the kernels the main job (tnapf-sim run) calls into numba's cache.",
    )
    parser.add_argument("--jobs", type=int, default=2, help="processes compiling at once, 1 or 2 (default 2)")
    parser.add_argument("--group", type=int, default=None, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.jobs < 1:
        parser.error(f"--jobs: expected at least 1, got {args.jobs}")
    split = groups(args.jobs)
    if args.group is not None:
        if not 0 <= args.group < len(split):
            parser.error(f"--group: expected 0 to {len(split) - 1}, got {args.group}")
        compile_entries(split[args.group])
        return 0
    start = time.perf_counter()
    if len(split) == 1:
        compile_entries(split[0])
    else:
        command = [sys.executable, "-m", "tnapf_sim.precompile", "--jobs", str(args.jobs), "--group"]
        # from the folder holding this copy of the package, so that "-m" finds this copy and not
        # one in the caller's working directory (a checkout beside an installed wheel)
        here = Path(__file__).resolve().parents[1]
        # their stdout holds nothing but colorama's reset codes at exit (numba imports it) in a
        # terminal; errors go to stderr, which stays the caller's
        runs = [
            subprocess.Popen([*command, str(i)], cwd=here, stdout=subprocess.DEVNULL)
            for i in range(len(split))
        ]
        try:
            codes = [run.wait(timeout=TIMEOUT_S) for run in runs]
        except subprocess.TimeoutExpired:
            for run in runs:
                run.kill()
                run.wait()
            print(f"precompile: compiling took over {TIMEOUT_S} s; stopped", file=sys.stderr)
            return 1
        if any(codes):
            print(f"precompile: a compiling process failed (exit codes {codes})", file=sys.stderr)
            return 1
    took = time.perf_counter() - start
    print(f"precompile: {len(ENTRIES)} kernels compiled or loaded in {took:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
