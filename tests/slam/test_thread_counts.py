"""The particle filter's parallel loops give the same map and trajectory on one compiled thread
as on two. The test run's own processes use one (tests/conftest.py), so the comparison runs in
fresh processes with the thread count set before numba starts."""

import os
import subprocess
import sys

import pytest

from tests.conftest import ROOT

MAPPING = """
import hashlib, numba, numpy as np
from tnapf_sim.nav.mapping_run import run_mapping
from tnapf_sim.world import load_world, resolve_world
run = run_mapping(load_world(resolve_world("corridor")), seed=3, max_time=12.0)
h = hashlib.sha256(np.ascontiguousarray(run.grid.cells).tobytes())
h.update(np.ascontiguousarray(run.estimate).tobytes())
print(numba.get_num_threads(), run.quality["updates"], h.hexdigest())
"""


@pytest.mark.slow
def test_one_and_two_compiled_threads_build_the_same_map():
    outs = {}
    for threads in ("1", "2"):
        env = {**os.environ, "NUMBA_NUM_THREADS": threads}
        done = subprocess.run(
            [sys.executable, "-c", MAPPING], cwd=ROOT, env=env, capture_output=True, text=True, timeout=600
        )
        assert done.returncode == 0, done.stderr[-2000:]
        outs[threads] = done.stdout.split()
    assert outs["1"][0] == "1" and outs["2"][0] == "2"  # each ran on the threads asked for
    assert int(outs["1"][1]) >= 5  # the filter updated, so its parallel loops ran
    assert outs["1"][1:] == outs["2"][1:]
