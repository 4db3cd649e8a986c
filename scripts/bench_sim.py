"""Real-time factor of the simulation (physics + lidar + control) and the cost of each part.

    python scripts/bench_sim.py [--world corridor] [--seconds 60] [--repeats 3]

Drives the world's mapping route with the operator for the given simulated time, with every sensor
at its defaults (240 Hz physics, 20 Hz control, 5.5 Hz lidar, noise on). Each part is timed by
wrapping its entry point, so the parts add up to the run; the figures printed are the real-time
factor (simulated seconds per wall second, median of the repeats) and each part's share. The
baseline, physics alone, replays the same wheel commands with bare ``stepSimulation`` calls in the
same process, so the ratio says what the sensors and the bookkeeping cost on top of it.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections import defaultdict

import pybullet as p

from tnapf_sim.control.operator import WaypointOperator
from tnapf_sim.sim import SimConfig, Simulation
from tnapf_sim.sim import contacts as contacts_mod
from tnapf_sim.sim import lidar as lidar_mod
from tnapf_sim.sim import robot as robot_mod
from tnapf_sim.sim import simulation as simulation_mod
from tnapf_sim.world import load_world, resolve_world

PARTS = {
    "physics (stepSimulation)": (simulation_mod.p, "stepSimulation"),
    "lidar (rays + noise)": (lidar_mod.Lidar, "scan"),
    "bumper (contacts)": (contacts_mod.CollisionMonitor, "check"),
    "clearance (world geometry)": (simulation_mod.Simulation, "_clearance"),
    "encoders + odometry": (robot_mod.Robot, "read_encoders"),
    "wheel motors (ramp)": (robot_mod.Robot, "actuate"),
    "operator (commands)": (WaypointOperator, "compute_command"),
}


class Timers:
    """Wraps each part's entry point with a timer while active (nested parts are not subtracted)."""

    def __init__(self) -> None:
        self.totals: dict[str, float] = defaultdict(float)
        self._saved: list[tuple[object, str, object]] = []

    def __enter__(self) -> Timers:
        for label, (owner, name) in PARTS.items():
            original = getattr(owner, name)
            self._saved.append((owner, name, original))
            setattr(owner, name, self._wrap(label, original))
        return self

    def _wrap(self, label: str, fn):
        totals = self.totals
        clock = time.perf_counter

        def timed(*args, **kwargs):
            t0 = clock()
            try:
                return fn(*args, **kwargs)
            finally:
                totals[label] += clock() - t0

        return timed

    def __exit__(self, *exc: object) -> None:
        for owner, name, original in reversed(self._saved):
            setattr(owner, name, original)


def run_once(world, seconds: float, seed: int, timed: bool):
    """Drive the route for ``seconds``; returns (wall s, sim s, part totals, wheel command log)."""
    cfg = SimConfig()
    with Simulation(world, cfg, seed=seed) as sim:
        operator = WaypointOperator(world.mapping_route or [(world.goal.x, world.goal.y)])
        commands = []
        timers = Timers()
        steps = round(seconds * cfg.control_hz)
        pose = sim.true_pose()
        ctx = timers if timed else None
        if ctx:
            ctx.__enter__()
        try:
            t0 = time.perf_counter()
            for _ in range(steps):
                command = operator.compute_command(pose)
                step = sim.step(command)
                commands.append(step.command)
                pose = step.true_pose
            wall = time.perf_counter() - t0
        finally:
            if ctx:
                ctx.__exit__(None, None, None)
        return wall, sim.time, dict(timers.totals), commands


def physics_only(world, commands, seed: int) -> float:
    """Wall time of bare physics for the same wheel commands (the baseline)."""
    cfg = SimConfig()
    with Simulation(world, cfg, seed=seed) as sim:
        robot = sim.robot
        dt = 1.0 / cfg.physics_hz
        t0 = time.perf_counter()
        for command in commands:
            robot.command(command)
            robot.actuate(dt)
            for _ in range(cfg.control_steps):
                p.stepSimulation(physicsClientId=sim.cid)
        return time.perf_counter() - t0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--world", default="corridor")
    ap.add_argument("--seconds", type=float, default=60.0, help="simulated seconds per run")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    world = load_world(resolve_world(args.world))
    cfg = SimConfig()
    print(
        f"world {world.name}: {args.seconds:g} s simulated, physics {cfg.physics_hz} Hz, control "
        f"{cfg.control_hz} Hz, lidar {cfg.lidar_hz:.4g} Hz x {cfg.lidar.beams} beams"
    )
    run_once(world, 2.0, args.seed, timed=False)  # warm-up: imports, first client
    rtf, base_rtf = [], []
    for _ in range(args.repeats):
        wall, simulated, _, commands = run_once(world, args.seconds, args.seed, timed=False)
        rtf.append(simulated / wall)
        base_rtf.append(simulated / physics_only(world, commands, args.seed))
    wall_t, simulated_t, totals, _ = run_once(world, args.seconds, args.seed, timed=True)
    full = statistics.median(rtf)
    base = statistics.median(base_rtf)
    print(f"real-time factor, full simulation: {full:6.1f}x   (runs: {', '.join(f'{r:.1f}' for r in rtf)})")
    print(f"real-time factor, physics only   : {base:6.1f}x   (baseline, same commands)")
    print(f"full / physics-only time ratio   : {base / full:6.2f}")
    print(f"cost per simulated second (timed run, {wall_t / simulated_t * 1e3:.1f} ms in all):")
    accounted = 0.0
    for label in PARTS:
        ms = totals.get(label, 0.0) / simulated_t * 1e3
        accounted += ms
        print(f"  {label:28s} {ms:7.2f} ms  {100 * ms / (wall_t / simulated_t * 1e3):5.1f} %")
    rest = wall_t / simulated_t * 1e3 - accounted
    print(
        f"  {'loop and bookkeeping':28s} {rest:7.2f} ms  {100 * rest / (wall_t / simulated_t * 1e3):5.1f} %"
    )
    print(f"floor: at least 40x real time -> {'met' if full >= 40 else 'NOT met'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
