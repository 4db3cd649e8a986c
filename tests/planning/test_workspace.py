"""The scratch buffers A*, JPS and TNAPF keep between calls (tnapf_sim/planning/_workspace.py): what a
buffer held before never shows in a result, no result shares memory with one, and a thread never
sees another's."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from tnapf_sim.planning import _workspace as workspace
from tnapf_sim.planning import plan
from tnapf_sim.planning._astar_kernel import astar_kernel
from tnapf_sim.planning._astar_kernel import work_bytes as astar_bytes
from tnapf_sim.planning._jps_kernel import jps_kernel
from tnapf_sim.planning._jps_kernel import work_bytes as jps_bytes
from tnapf_sim.planning._kernel_codes import WHOLE_REGIONS
from tnapf_sim.planning._tnapf_kernel import tnapf_kernel
from tnapf_sim.planning._tnapf_kernel import work_bytes as tnapf_bytes


def _map(seed, size=48, density=0.25):
    rng = np.random.default_rng(seed)
    blocked = rng.random((size, size)) < density
    blocked[0, 0] = blocked[-1, -1] = False
    return blocked


def _same(a, b):
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        if isinstance(x, np.ndarray):
            assert x.dtype == y.dtype and np.array_equal(x, y)
        else:
            assert x == y


@pytest.mark.parametrize("size", [20, 48, 150])  # 20: one heap; 48 and 150: F bands and their pool
def test_astar_is_the_same_whatever_its_buffer_held(size):
    blocked = _map(size, size).astype(np.uint8)
    for heur, diag in ((1, np.sqrt(2.0)), (2, np.sqrt(2.0)), (4, 1.0)):
        args = (blocked, 0, 0, size - 1, size - 1, heur, 0, 10**9, diag, 0)
        nbytes = astar_bytes(size, size, 0)
        clean = astar_kernel(*args, np.zeros(nbytes, np.uint8))
        dirty = astar_kernel(*args, np.full(nbytes, 0xA5, np.uint8))
        garbage = astar_kernel(*args, np.random.default_rng(size).integers(0, 256, nbytes, dtype=np.uint8))
        _same(clean, dirty)
        _same(clean, garbage)
    with pytest.raises(ValueError, match="work buffer"):
        astar_kernel(*args, np.zeros(nbytes - 1, np.uint8))


def test_jps_is_the_same_whatever_its_buffer_held():
    for seed, policy in ((0, 0), (1, 1), (2, 2)):
        blocked = _map(200 + seed, size=60, density=0.2).astype(np.uint8)
        args = (blocked, 0, 0, 59, 59, policy, 10**9)
        nbytes = jps_bytes(60, 60)
        clean = jps_kernel(*args, np.zeros(nbytes, np.uint8))
        garbage = jps_kernel(*args, np.random.default_rng(seed).integers(0, 256, nbytes, dtype=np.uint8))
        _same(clean, garbage)
    with pytest.raises(ValueError, match="work buffer"):
        jps_kernel(*args, np.zeros(nbytes - 1, np.uint8))


@pytest.mark.parametrize("chain", [True, False])
def test_tnapf_is_the_same_whatever_its_buffer_held(chain):
    for seed in range(4):
        blocked = _map(100 + seed).astype(np.uint8)
        n = blocked.size
        args = (
            blocked,
            0,
            0,
            47,
            47,
            1,
            0,
            WHOLE_REGIONS,
            1,
            True,
            True,
            chain,
            True,
            True,
            True,
            n * (36 * n + 1),
        )
        nbytes = tnapf_bytes(48, 48, chain)
        clean = tnapf_kernel(*args, np.zeros(nbytes, np.uint8))
        garbage = tnapf_kernel(*args, np.random.default_rng(seed).integers(0, 256, nbytes, dtype=np.uint8))
        # small numbers in every 4-byte word, as a stamp the last call left would be
        stamps = np.random.default_rng(seed).integers(0, 64, nbytes // 4, dtype=np.int32).view(np.uint8)
        _same(clean, tnapf_kernel(*args, stamps))
        _same(clean, garbage)
    with pytest.raises(ValueError, match="work buffer"):
        tnapf_kernel(*args, np.zeros(nbytes - 1, np.uint8))


@pytest.mark.parametrize("planner", ["astar", "tnapf", "jps"])
def test_a_result_keeps_its_arrays_when_the_next_plan_reuses_the_buffer(planner):
    first_map, second_map = _map(1), _map(2)
    first = plan(first_map, (0, 0), (47, 47), planner=planner)
    kept = {k: v.copy() for k, v in vars(first).items() if isinstance(v, np.ndarray)}
    kept.update({f"details.{k}": v.copy() for k, v in first.details.items() if isinstance(v, np.ndarray)})
    second = plan(second_map, (0, 0), (47, 47), planner=planner)
    assert second.nodes_searched != first.nodes_searched  # the buffer was really used again
    for key, value in kept.items():
        now = first.details[key[8:]] if key.startswith("details.") else getattr(first, key)
        assert np.array_equal(now, value), key
    again = plan(first_map, (0, 0), (47, 47), planner=planner)
    assert again.nodes_searched == first.nodes_searched and again.nodes_expanded == first.nodes_expanded
    assert np.array_equal(again.path, first.path) and np.array_equal(again.search_counts, first.search_counts)


def test_threads_plan_with_buffers_of_their_own():
    # The kernels hold the GIL, so the threads' searches take turns; what this checks is that each
    # thread was given buffers of its own and that taking turns on them changes no result.
    maps = [_map(10 + i, size=64) for i in range(4)]
    alone = [plan(m, (0, 0), (63, 63), planner=p) for m in maps for p in ("astar", "tnapf")]
    together = [None] * len(alone)
    buffers = {}

    def run(i):
        for k in range(2):
            j = 2 * i + k
            together[j] = plan(maps[i], (0, 0), (63, 63), planner=("astar", "tnapf")[k])
        buffers[i] = dict(workspace._local.buffers)

    threads = [threading.Thread(target=run, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(alone, together, strict=True):
        assert a.nodes_expanded == b.nodes_expanded and np.array_equal(a.path, b.path)
    held = [id(buf) for per_thread in buffers.values() for buf in per_thread.values()]
    assert len(held) == 8 and len(set(held)) == 8  # two kernels in each of four threads


def test_a_buffer_is_kept_while_it_fits_and_given_back_when_far_too_big():
    workspace.release()
    big = workspace.buffer("test", 4 << 20)
    assert big.size == 4 << 20 and workspace.buffer("test", 3 << 20) is big  # fits, within 4x
    assert workspace.buffer("test", 1 << 20) is big  # exactly 4x: kept
    small = workspace.buffer("test", (1 << 20) - 1)
    assert small is not big and small.size == (1 << 20) - 1
    tiny = workspace.buffer("test", 100)
    assert tiny.size == 1 << 16  # never smaller than 64 KiB
    assert workspace.buffer("test", 1 << 16) is tiny
    grown = workspace.buffer("test", (1 << 16) + 1)  # too small: a new one
    assert grown is not tiny and grown.size == (1 << 16) + 1
    workspace.release()
    assert workspace._local.buffers == {}
