"""The behaviours of the recovery sequence, as Nav2's behavior server has them: clear the costmap,
spin, wait, back up; chosen by name from :data:`BEHAVIORS`, which also finds behaviours of other
installed packages (entry-point group ``tnapf_sim.behaviors``; see docs/plugins.md).

A behaviour is made fresh for each use by its factory, ``factory(config, params)`` with the
drive's :class:`~tnapf_sim.nav.config.BehaviorsConfig` and its own ``params`` entry. The
navigator calls :meth:`Behavior.start` once, then :meth:`Behavior.step` every control step until
it says it is done or its bound of steps runs out; then it replans. Every behaviour is bounded.
"""

from __future__ import annotations

import math
from typing import Any, Protocol, runtime_checkable

from tnapf_sim.control.collision_monitor import must_stop
from tnapf_sim.nav.config import BehaviorsConfig
from tnapf_sim.plugins import Registry
from tnapf_sim.types import Pose2D, Twist2D, wrap_angle

#: Clearing the costmap is done once a fresh scan has marked what is there; scans come at 5.5 Hz,
#: so this bound (s) is only met by a lidar that stopped.
CLEAR_COSTMAP_TIMEOUT_S = 5.0
#: A spin is given up after this many times the time it should take, plus SPIN_SLACK_S (a turn
#: that does not turn: the wheels slip, or the estimate does not follow).
SPIN_TIME_FACTOR = 2.0
SPIN_SLACK_S = 1.0


class BehaviorContext(Protocol):
    """What a behaviour may see of the drive (the navigator provides it)."""

    control_hz: int
    scans_seen: int  # scans taken so far in the drive
    last_scan: Any  # the newest scan, speckle-filtered (``types.Scan``)
    monitor: Any  # the collision monitor's configuration, with the robot's radius

    def clear_costmap(self) -> None:
        """Forget what the obstacle layer marked (Nav2's ClearEntireCostmap)."""


@runtime_checkable
class Behavior(Protocol):
    """One use of a behaviour."""

    def start(self, ctx: BehaviorContext, estimate: Pose2D) -> int:
        """Begin; returns the most control steps it may take (at least 1)."""
        ...

    def step(self, ctx: BehaviorContext, estimate: Pose2D) -> tuple[Twist2D, bool]:
        """The command for this control step, and whether the behaviour is done."""
        ...


BehaviorFactory = Any  # (BehaviorsConfig, dict) -> Behavior
BEHAVIORS: Registry[BehaviorFactory] = Registry("behavior", "tnapf_sim.behaviors", check=callable)


class ClearCostmap:
    """Forget the obstacle layer's marks, and stand until a fresh scan has marked what is there."""

    def __init__(self, config: BehaviorsConfig, params: dict | None = None) -> None:
        self.mark = 0

    def start(self, ctx: BehaviorContext, estimate: Pose2D) -> int:
        ctx.clear_costmap()
        self.mark = ctx.scans_seen
        return round(CLEAR_COSTMAP_TIMEOUT_S * ctx.control_hz)

    def step(self, ctx: BehaviorContext, estimate: Pose2D) -> tuple[Twist2D, bool]:
        return Twist2D(), ctx.scans_seen > self.mark


class Spin:
    """Turn ``spin_dist`` on the spot, measured on the localiser's estimate."""

    def __init__(self, config: BehaviorsConfig, params: dict | None = None) -> None:
        self.config = config.spin
        self.turned = 0.0
        self.last_yaw = 0.0

    def start(self, ctx: BehaviorContext, estimate: Pose2D) -> int:
        self.turned, self.last_yaw = 0.0, estimate.yaw
        cfg, hz = self.config, ctx.control_hz
        return int(math.ceil(SPIN_TIME_FACTOR * cfg.spin_dist / cfg.rotational_vel * hz)) + round(
            SPIN_SLACK_S * hz
        )

    def step(self, ctx: BehaviorContext, estimate: Pose2D) -> tuple[Twist2D, bool]:
        self.turned += abs(wrap_angle(estimate.yaw - self.last_yaw))
        self.last_yaw = estimate.yaw
        return Twist2D(0.0, self.config.rotational_vel), self.turned >= self.config.spin_dist


class Wait:
    """Stand for ``wait_duration``."""

    def __init__(self, config: BehaviorsConfig, params: dict | None = None) -> None:
        self.config = config.wait

    def start(self, ctx: BehaviorContext, estimate: Pose2D) -> int:
        return max(1, round(self.config.wait_duration * ctx.control_hz))

    def step(self, ctx: BehaviorContext, estimate: Pose2D) -> tuple[Twist2D, bool]:
        return Twist2D(), False


class BackUp:
    """Reverse ``backup_dist``, looking behind with the collision monitor as Nav2's BackUp checks
    its footprint: a return in the way behind ends it early."""

    def __init__(self, config: BehaviorsConfig, params: dict | None = None) -> None:
        self.config = config.back_up

    def start(self, ctx: BehaviorContext, estimate: Pose2D) -> int:
        return max(1, round(self.config.backup_dist / self.config.backup_speed * ctx.control_hz))

    def step(self, ctx: BehaviorContext, estimate: Pose2D) -> tuple[Twist2D, bool]:
        command = Twist2D(-self.config.backup_speed, 0.0)
        return command, must_stop(ctx.last_scan, command, ctx.monitor)


BEHAVIORS.register("clear_costmap", ClearCostmap)
BEHAVIORS.register("spin", Spin)
BEHAVIORS.register("wait", Wait)
BEHAVIORS.register("back_up", BackUp, aliases=("backup",))


def make_behavior(name: str, config: BehaviorsConfig) -> Behavior:
    """A fresh behaviour of the registered ``name``, with its parameters from ``config``."""
    behavior = BEHAVIORS.get(name)(config, dict(config.params.get(name, {})))
    if not isinstance(behavior, Behavior):
        from tnapf_sim.errors import PluginError

        raise PluginError(f"behavior {name!r} made {behavior!r}, which has no start() and step()")
    return behavior
