"""What the compiled kernels cost to get: the first plan() call of each planner in a fresh process
with an empty numba cache (compiling), then in a second process (loading the cache numba wrote).

The cache lives beside the modules (``__pycache__``), so an installed wheel writes and reuses its
own the same way; ``NUMBA_CACHE_DIR`` points both processes at a temporary one here, so the
user's cache is left alone.

    python scripts/bench_compile.py
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile

CHILD = """
import json, time
import numpy as np
t0 = time.perf_counter()
from tnapf_sim.planning import available_planners, plan
imported = time.perf_counter() - t0
out = {"import": imported}
for name in available_planners():
    t0 = time.perf_counter()
    plan(np.zeros((6, 6), bool), (0, 0), (5, 5), planner=name)
    out[name] = time.perf_counter() - t0
print(json.dumps(out))
"""


def main() -> None:
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        runs = []
        for _ in range(2):
            done = subprocess.run([sys.executable, "-c", CHILD], capture_output=True, text=True, env=env)
            if done.returncode:
                raise SystemExit(done.stderr)
            runs.append(json.loads(done.stdout))
        files = sum(len(f) for _, _, f in os.walk(cache))
    first, second = runs
    print(f"{'first call':<18}{'fresh cache (s)':>16}{'cache reused (s)':>18}{'ratio':>8}")
    for name in first:
        ratio = first[name] / max(second[name], 1e-9)
        print(f"{name:<18}{first[name]:>16.3f}{second[name]:>18.3f}{ratio:>8.0f}")
    total = (sum(first.values()), sum(second.values()))
    print(f"{'total':<18}{total[0]:>16.2f}{total[1]:>18.2f}   ({files} cache files written)")


if __name__ == "__main__":
    main()
