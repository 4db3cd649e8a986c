"""Scripted driving: a list of twists, or a route of waypoints driven by the operator."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from tnapf_sim.control.operator import OperatorConfig, WaypointOperator
from tnapf_sim.sim import SimStep, Simulation
from tnapf_sim.types import Twist2D

#: Less travel than this (m) over a drive's ``stall_time`` is a stall.
STALL_DISTANCE = 0.05


@dataclass(frozen=True)
class DriveLog:
    """What a scripted drive did: every control step, and whether it finished its route."""

    steps: tuple[SimStep, ...]
    finished: bool


def play_twists(sim: Simulation, segments: Sequence[tuple[Twist2D, float]]) -> DriveLog:
    """Command each twist for its duration (s, rounded to whole control periods)."""
    steps: list[SimStep] = []
    for twist, duration in segments:
        for _ in range(round(duration * sim.config.control_hz)):
            steps.append(sim.step(twist))
    return DriveLog(tuple(steps), True)


def drive_route(
    sim: Simulation,
    waypoints: Sequence[tuple[float, float]],
    config: OperatorConfig | None = None,
    max_time: float = 600.0,
    on_step: Callable[[SimStep], None] | None = None,
    stall_time: float = 30.0,
) -> DriveLog:
    """Drive through ``waypoints`` watching the true pose, as an operator watching the robot would.

    Stops when the last waypoint is reached, after ``max_time`` simulated seconds, or when the
    robot has moved less than :data:`STALL_DISTANCE` in the last ``stall_time`` seconds (it is
    pressed against something: a route through a solid), whichever is first, so a route that
    cannot be driven ends instead of hanging.
    """
    operator = WaypointOperator(waypoints, config)
    steps: list[SimStep] = []
    limit = round(max_time * sim.config.control_hz)
    window = max(1, round(stall_time * sim.config.control_hz))
    pose = sim.true_pose()
    anchor, since = pose, 0
    for k in range(limit):
        command = operator.compute_command(pose)
        if operator.done:
            break
        step = sim.step(command)
        steps.append(step)
        if on_step is not None:
            on_step(step)
        pose = step.true_pose
        if pose.distance_to(anchor) >= STALL_DISTANCE:
            anchor, since = pose, k
        elif k - since >= window:
            break  # stalled: an operator would stop and look
    # let the base come to rest so the last pose is a standing one
    for _ in range(sim.config.control_hz):
        if abs(sim.robot.executed.v) < 1e-9 and abs(sim.robot.executed.omega) < 1e-9:
            break
        steps.append(sim.step(Twist2D()))
    return DriveLog(tuple(steps), operator.done)
