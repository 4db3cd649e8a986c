import hashlib
import subprocess
import sys

from tnapf_sim.nav.scripted import drive_route
from tnapf_sim.sim import SimConfig, Simulation
from tnapf_sim.world import load_world, resolve_world

SCRIPT = """
import hashlib, sys
import numpy as np
from tnapf_sim.nav.scripted import drive_route
from tnapf_sim.sim import SimConfig, Simulation
from tnapf_sim.world import load_world, resolve_world

world = load_world(resolve_world("corridor"))
h = hashlib.sha256()
with Simulation(world, SimConfig(), seed=int(sys.argv[1])) as sim:
    log = drive_route(sim, world.mapping_route[:3], max_time=12.0)
    for step in log.steps:
        h.update(np.array([step.time, *step.true_pose.as_array(), *step.odom_pose.as_array()]).tobytes())
        for rec in step.scans:
            h.update(rec.scan.ranges.tobytes())
print(h.hexdigest(), len(log.steps))
"""


def run(seed: int) -> str:
    out = subprocess.run(
        [sys.executable, "-c", SCRIPT, str(seed)], capture_output=True, text=True, check=True
    )
    return out.stdout.strip()


def test_same_seed_is_bit_identical_across_fresh_processes():
    first, second, other = run(5), run(5), run(6)
    assert first == second
    # 12 s of driving at 20 Hz ended by the time bound, then at most 1 s to brake to a stop
    assert 240 < int(first.split()[1]) <= 260
    assert first != other


def test_same_seed_is_bit_identical_within_one_process():
    world = load_world(resolve_world("office"))

    def digest(seed):
        h = hashlib.sha256()
        with Simulation(world, SimConfig(), seed=seed) as sim:
            for step in drive_route(sim, world.mapping_route[:3], max_time=5.0).steps:
                h.update(step.true_pose.as_array().tobytes())
                for rec in step.scans:
                    h.update(rec.scan.ranges.tobytes())
        return h.hexdigest()

    assert digest(1) == digest(1)
