"""The bumper: collision episodes from the physics engine's contact points."""

from __future__ import annotations

from dataclasses import dataclass

import pybullet as p

from tnapf_sim.types import Pose2D


@dataclass(frozen=True)
class CollisionEpisode:
    """One stretch of time during which the robot touched the world.

    Attributes:
        start_time, end_time: simulated seconds of the first and last contact.
        pose: ground-truth robot pose at the first contact.
        point: world (x, y) of the first contact on the obstacle.
        obstacle: label of the solid hit, as in the world file (``walls[0] segment 2``).
        max_penetration: deepest overlap seen during the episode (m, >= 0).
    """

    start_time: float
    end_time: float
    pose: Pose2D
    point: tuple[float, float]
    obstacle: str
    max_penetration: float


class CollisionMonitor:
    """Tracks contacts between the robot and the world's solids (the floor does not count).

    A contact is a point with ``contactDistance <= 0``: PyBullet also lists points a few
    millimetres apart with no force, which are near misses, not touches. Contacts closer together
    in time than ``gap`` seconds belong to the same episode.
    """

    def __init__(self, cid: int, robot_body: int, obstacles: dict[int, str], gap: float) -> None:
        self.cid = cid
        self.robot_body = robot_body
        self.obstacles = obstacles
        self.gap = gap
        self.episodes: list[CollisionEpisode] = []
        self._open: dict | None = None

    @property
    def in_episode(self) -> bool:
        """Whether an episode is open (it closes only after ``gap`` seconds without contact)."""
        return self._open is not None

    def check(self, time: float, pose_fn) -> bool:
        """Look at the contacts of the last physics step; returns whether the robot touches now."""
        touching = None
        deepest = 0.0
        for c in p.getContactPoints(bodyA=self.robot_body, physicsClientId=self.cid):
            if c[2] in self.obstacles and c[8] <= 0.0:
                if touching is None or c[8] < deepest:
                    touching, deepest = c, c[8]
        if touching is None:
            if self._open is not None and time - self._open["end_time"] > self.gap:
                self._close()
            return False
        if self._open is None:
            self._open = {
                "start_time": time,
                "end_time": time,
                "pose": pose_fn(),
                "point": (touching[6][0], touching[6][1]),
                "obstacle": self.obstacles[touching[2]],
                "max_penetration": -deepest,
            }
        else:
            self._open["end_time"] = time
            self._open["max_penetration"] = max(self._open["max_penetration"], -deepest)
        return True

    def _close(self) -> None:
        if self._open is not None:
            self.episodes.append(CollisionEpisode(**self._open))
            self._open = None

    def all_episodes(self) -> tuple[CollisionEpisode, ...]:
        """Finished episodes plus the one still going on, if any."""
        extra = (CollisionEpisode(**self._open),) if self._open is not None else ()
        return tuple(self.episodes) + extra
