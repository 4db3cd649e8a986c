from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
#: The Moving AI files the tests use, shipped with them (see tests/data/movingai/README.md).
MOVINGAI = ROOT / "tests" / "data" / "movingai"


@pytest.fixture(scope="session")
def movingai_dir() -> Path:
    if not MOVINGAI.is_dir():
        pytest.fail(f"Moving AI benchmark data expected at {MOVINGAI}")
    return MOVINGAI


def _kernel_cache_is_cold() -> bool:
    """Whether some compiled module has no numba cache index yet (a fresh clone or install).
    Helpers compiled only inlined into others (``inline="always"``) have no cache of their own."""
    package = ROOT / "tnapf_sim"
    for source in package.rglob("*.py"):
        text = source.read_text()
        cached = text.count("@njit(cache=True") - text.count('@njit(cache=True, inline="always")')
        if cached and not any((source.parent / "__pycache__").glob(f"{source.stem}.*.nbi")):
            return True
    return False


def pytest_configure(config):
    """On a cold numba cache, compile the kernels once here, before any test process starts.

    Without this, both xdist workers and every command a test launches compile the same kernels
    at the same time before the first of them has written the cache (minutes, on 2 cores). The
    workers (they have ``workerinput``) find the cache written.
    """
    if hasattr(config, "workerinput") or not _kernel_cache_is_cold():
        return
    import numpy as np

    from tnapf_sim.nav.mapping_run import run_mapping
    from tnapf_sim.nav.navigation import NavConfig
    from tnapf_sim.nav.pipeline import run_navigation
    from tnapf_sim.planning import available_planners, plan
    from tnapf_sim.world import load_world, rasterize, resolve_world

    blocked = np.zeros((8, 8), bool)
    blocked[2:6, 4] = True
    for name in available_planners():
        plan(blocked, (0, 0), (7, 7), planner=name)
    world = load_world(resolve_world("corridor"))
    run_mapping(world, seed=0, max_time=20.0)  # the filter's and the matcher's kernels
    run_navigation(
        world, seed=0, grid=rasterize(world, 0.05), map_source="truth", config=NavConfig(planning_repeats=1)
    )
