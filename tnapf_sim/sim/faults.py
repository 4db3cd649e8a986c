"""Faults a run can be given (``faults:`` in a run configuration, a sweep spec or ``--faults``).

Sensor, wheel and odometry faults last the whole run, mapping included: the sensor is faulty all
along. Events happen during each navigation drive, at ``at_s`` seconds of simulated time from the
drive's start (after mapping). Units: metres, seconds, degrees where the key says ``_deg``.

```yaml
faults:
  lidar: {dropout: 0.2, noise_scale: 2.0, spurious_rate: 0.01, bias_m: 0.0, yaw_offset_deg: 0.0,
          latency_s: 0.0}
  wheels: {slip_patches: [{center: [2.0, 0.8], radius: 0.4, traction: 0.5}], encoder_noise_scale: 1.0}
  odometry: {scale_error: 0.0, yaw_drift_deg_per_m: 0.0}
  events:
    - {at_s: 4.0, add_box: {center: [1.1, 3.0], size: [0.4, 0.4], name: box}}
    - {at_s: 4.0, add_box: {on_path: 0.5, size: [0.4, 0.4]}}    # halfway along the planned path
    - {at_s: 9.0, remove: box}                                    # an added box leaves
    - {at_s: 6.0, close: door_west}                               # a door of the world
    - {at_s: 8.0, kidnap: {x: 4.3, y: 1.0, yaw: 0.0}}             # the robot is carried away
```

Everything here is plain data, checked when built (a bad value names its key path); what needs
the world (door names, poses that must be free) is checked by :func:`check_faults_world`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

from tnapf_sim.config_tree import ConfigError, build, require_fraction, require_non_negative, require_positive

EVENT_ACTIONS = ("add_box", "remove", "close", "open", "kidnap")


@dataclass(frozen=True)
class LidarFaults:
    """Attributes:
    dropout: probability that a beam returns nothing, on top of the sensor's own dropout.
    noise_scale: factor on the range noise's standard deviation (1: the datasheet's).
    spurious_rate: probability that a beam reports a false return, uniformly distributed
        between range_min and the true range (dust, a passing leg).
    bias_m: added to every return (m); a miscalibrated range offset.
    yaw_offset_deg: the sensor is mounted turned by this: beams are cast turned, reported at
        their nominal angles.
    latency_s: a scan reaches the robot this long after it was taken, paired with the odometry
        of its arrival (rounded to whole physics steps).
    """

    dropout: float = 0.0
    noise_scale: float = 1.0
    spurious_rate: float = 0.0
    bias_m: float = 0.0
    yaw_offset_deg: float = 0.0
    latency_s: float = 0.0

    def __post_init__(self) -> None:
        require_fraction("lidar", self, "dropout", "spurious_rate")
        if self.dropout >= 1.0:
            raise ValueError(f"lidar.dropout must be below 1, got {self.dropout}")
        require_non_negative("lidar", self, "noise_scale", "latency_s")
        if not math.isfinite(self.bias_m) or abs(self.bias_m) > 1.0:
            raise ValueError(f"lidar.bias_m must be within [-1, 1] m, got {self.bias_m}")
        if not math.isfinite(self.yaw_offset_deg) or abs(self.yaw_offset_deg) > 180.0:
            raise ValueError(f"lidar.yaw_offset_deg must be within [-180, 180], got {self.yaw_offset_deg}")
        if self.latency_s > 2.0:
            raise ValueError(f"lidar.latency_s must be at most 2 s, got {self.latency_s}")

    @property
    def active(self) -> bool:
        return self != LidarFaults()


@dataclass(frozen=True)
class SlipPatch:
    """A slippery disc of floor: under a wheel inside it the tyre's friction is ``traction``
    times its own (0: ice, 1: no change). ``on_path`` in (0, 1) instead of ``center`` puts the
    patch that far along each drive's planned path."""

    center: tuple[float, float] | None = None
    radius: float = 0.4
    traction: float = 0.5
    on_path: float | None = None

    def __post_init__(self) -> None:
        _check_place("slip_patch", self.center, self.on_path)
        _as_point(self, "center")
        require_positive("slip_patch", self, "radius")
        require_fraction("slip_patch", self, "traction")


@dataclass(frozen=True)
class WheelFaults:
    """Attributes:
    slip_patches: slippery floor patches (see :class:`SlipPatch`); friction in PyBullet, not an
        odometry fudge, so the wheels really slip and the encoders count turns that did not move
        the robot.
    encoder_noise_scale: factor on the encoders' random-walk noise (1: the configured one).
    """

    slip_patches: tuple = ()
    encoder_noise_scale: float = 1.0

    def __post_init__(self) -> None:
        patches = tuple(
            p if isinstance(p, SlipPatch) else build(SlipPatch, p, f"faults.wheels.slip_patches[{i}]")
            for i, p in enumerate(self.slip_patches)
        )
        object.__setattr__(self, "slip_patches", patches)
        require_non_negative("wheels", self, "encoder_noise_scale")


@dataclass(frozen=True)
class OdometryFaults:
    """Attributes:
    scale_error: both wheels' travel reads this fraction too long (a wrong wheel radius).
    yaw_drift_deg_per_m: heading error per metre driven straight, from the two wheels' travel
        reading differently (a worn tyre).
    """

    scale_error: float = 0.0
    yaw_drift_deg_per_m: float = 0.0

    def __post_init__(self) -> None:
        if not math.isfinite(self.scale_error) or abs(self.scale_error) > 0.3:
            raise ValueError(f"odometry.scale_error must be within [-0.3, 0.3], got {self.scale_error}")
        if not math.isfinite(self.yaw_drift_deg_per_m) or abs(self.yaw_drift_deg_per_m) > 90.0:
            raise ValueError(
                f"odometry.yaw_drift_deg_per_m must be within [-90, 90], got {self.yaw_drift_deg_per_m}"
            )


@dataclass(frozen=True)
class BoxEvent:
    """A box that appears: at ``center`` or ``on_path`` (a fraction of the planned path's length),
    ``size`` (m), ``yaw`` (rad), ``height`` (m); ``name`` lets a later event remove it."""

    center: tuple[float, float] | None = None
    size: tuple[float, float] = (0.4, 0.4)
    yaw: float = 0.0
    height: float = 0.5
    name: str = ""
    on_path: float | None = None

    def __post_init__(self) -> None:
        _check_place("add_box", self.center, self.on_path)
        _as_point(self, "center")
        if len(self.size) != 2 or not all(isinstance(v, (int, float)) and v > 0 for v in self.size):
            raise ValueError(f"add_box.size must be two positive lengths, got {self.size}")
        require_positive("add_box", self, "height")


@dataclass(frozen=True)
class KidnapEvent:
    """Where the robot is carried to (m, rad); its wheels do not turn on the way."""

    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0


@dataclass(frozen=True)
class FaultEvent:
    """One thing that happens at ``at_s`` (s from the drive's start): exactly one action."""

    at_s: float = 0.0
    add_box: Any = None
    remove: str = ""
    close: str = ""
    open: str = ""
    kidnap: Any = None

    def __post_init__(self) -> None:
        require_non_negative("event", self, "at_s")
        if isinstance(self.add_box, dict):
            object.__setattr__(self, "add_box", build(BoxEvent, self.add_box, "add_box"))
        if isinstance(self.kidnap, dict):
            object.__setattr__(self, "kidnap", build(KidnapEvent, self.kidnap, "kidnap"))
        for name, kind in (("add_box", BoxEvent), ("kidnap", KidnapEvent)):
            value = getattr(self, name)
            if value is not None and not isinstance(value, kind):
                raise ValueError(f"{name} must be a mapping of its settings, got {value!r}")
        given = [a for a in EVENT_ACTIONS if getattr(self, a) not in (None, "")]
        if len(given) != 1:
            raise ValueError(
                f"a fault event needs exactly one of {', '.join(EVENT_ACTIONS)}, got "
                + (", ".join(given) if given else "none")
            )

    @property
    def action(self) -> str:
        return next(a for a in EVENT_ACTIONS if getattr(self, a) not in (None, ""))


@dataclass(frozen=True)
class FaultsConfig:
    """Every fault of a run; the defaults are no fault at all."""

    lidar: LidarFaults = field(default_factory=LidarFaults)
    wheels: WheelFaults = field(default_factory=WheelFaults)
    odometry: OdometryFaults = field(default_factory=OdometryFaults)
    events: tuple = ()

    def __post_init__(self) -> None:
        events = []
        for i, e in enumerate(self.events):
            if isinstance(e, FaultEvent):
                events.append(e)
                continue
            try:
                events.append(build(FaultEvent, e, f"faults.events[{i}]"))
            except ConfigError as exc:
                text = str(exc)  # an error inside add_box or kidnap comes without the event's path
                text = text if text.startswith("faults.") else f"faults.events[{i}].{text}"
                raise ConfigError(text) from None
        object.__setattr__(self, "events", tuple(events))

    @property
    def any(self) -> bool:
        return self != FaultsConfig()

    def without_events(self) -> FaultsConfig:
        return replace(self, events=())


def _as_point(obj, name: str) -> None:
    value = getattr(obj, name)
    if value is not None:
        object.__setattr__(obj, name, tuple(float(v) for v in value))


def _check_place(where: str, center, on_path) -> None:
    if (center is None) == (on_path is None):
        raise ValueError(f"{where}: give exactly one of center [x, y] or on_path (a fraction of the path)")
    if center is not None and (
        len(center) != 2 or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in center)
    ):
        raise ValueError(f"{where}.center must be a point [x, y], got {center}")
    if on_path is not None and not (isinstance(on_path, (int, float)) and 0.0 < on_path < 1.0):
        raise ValueError(f"{where}.on_path must be a fraction in (0, 1), got {on_path}")


def check_faults_world(faults: FaultsConfig, world, robot_radius: float) -> None:
    """Refuse faults the world cannot hold: slip patches and boxes placed outside it, unknown
    doors, boxes removed before they exist, kidnap poses outside the world or where the robot
    does not fit (one line naming the fault)."""
    b = world.bounds
    bounds = f"{world.name}'s bounds x {b.xmin:g}..{b.xmax:g}, y {b.ymin:g}..{b.ymax:g}"
    for i, patch in enumerate(faults.wheels.slip_patches):
        if patch.center is not None and not b.contains(*patch.center):
            raise ConfigError(
                f"faults.wheels.slip_patches[{i}].center {list(patch.center)} is outside {bounds}"
            )
    added: set[str] = set()
    order = sorted(range(len(faults.events)), key=lambda i: faults.events[i].at_s)
    doors = [d.name for d in world.doors]
    for i in order:
        e = faults.events[i]
        where = f"faults.events[{i}]"
        if e.action in ("close", "open"):
            name = getattr(e, e.action)
            if name not in doors:
                known = ", ".join(doors) if doors else "it has none"
                raise ConfigError(f"{where}.{e.action}: {world.name} has no door {name!r} (doors: {known})")
        elif e.action == "add_box":
            if e.add_box.center is not None and not b.contains(*e.add_box.center):
                raise ConfigError(f"{where}.add_box.center {list(e.add_box.center)} is outside {bounds}")
            if e.add_box.name:
                added.add(e.add_box.name)
        elif e.action == "remove" and e.remove not in added:
            raise ConfigError(f"{where}.remove: no box named {e.remove!r} was added before {e.at_s:g} s")
        elif e.action == "kidnap":
            k = e.kidnap
            if not b.contains(k.x, k.y):
                raise ConfigError(f"{where}.kidnap: ({k.x:g}, {k.y:g}) is outside {bounds}")
            if world.clearance(k.x, k.y) < robot_radius:
                raise ConfigError(
                    f"{where}.kidnap: the robot (radius {robot_radius:g} m) does not fit "
                    f"at ({k.x:g}, {k.y:g})"
                )


def point_on_path(waypoints, fraction: float) -> tuple[float, float]:
    """The point ``fraction`` of the way along a polyline, by length."""
    import numpy as np

    pts = np.asarray(waypoints, dtype=float).reshape(-1, 2)
    seg = np.hypot(*np.diff(pts, axis=0).T)
    total = float(seg.sum())
    if len(pts) < 2 or total == 0.0:
        return float(pts[0, 0]), float(pts[0, 1])
    target = fraction * total
    k = int(np.searchsorted(np.cumsum(seg), target))
    k = min(k, len(seg) - 1)
    before = float(np.sum(seg[:k]))
    t = (target - before) / seg[k] if seg[k] > 0 else 0.0
    x, y = pts[k] + t * (pts[k + 1] - pts[k])
    return float(x), float(y)


def place_on_path(faults: FaultsConfig, waypoints) -> FaultsConfig:
    """``faults`` with every box and slip patch given ``on_path`` put at its point of the path."""
    patches = tuple(
        sp if sp.on_path is None else replace(sp, center=point_on_path(waypoints, sp.on_path), on_path=None)
        for sp in faults.wheels.slip_patches
    )
    events = []
    for e in faults.events:
        if e.action == "add_box" and e.add_box.on_path is not None:
            box = replace(e.add_box, center=point_on_path(waypoints, e.add_box.on_path), on_path=None)
            e = replace(e, add_box=box)
        events.append(e)
    return replace(faults, wheels=replace(faults.wheels, slip_patches=patches), events=tuple(events))
