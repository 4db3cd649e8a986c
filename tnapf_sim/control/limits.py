"""Velocity and acceleration limits of a differential-drive base, as its driver applies them."""

from __future__ import annotations

import math
from dataclasses import dataclass

from tnapf_sim.config_tree import require_positive
from tnapf_sim.types import Twist2D


@dataclass(frozen=True)
class VelocityLimits:
    """Limits on (v, omega) commands. Defaults are the Kobuki driver's (see docs/simulation.md).

    Attributes:
        max_linear: top forward/backward speed (m/s).
        max_angular: top turn rate (rad/s).
        linear_accel / linear_decel: how fast |v| may grow / shrink (m/s^2).
        angular_accel / angular_decel: how fast |omega| may grow / shrink (rad/s^2).
        max_wheel_speed: top rim speed of either wheel (m/s); a turn while driving at full speed
            is slowed so that the outer wheel stays within it, keeping the commanded curvature.
    """

    max_linear: float = 0.7
    max_angular: float = math.pi
    linear_accel: float = 0.3
    linear_decel: float = 0.36
    angular_accel: float = 3.5
    angular_decel: float = 4.2
    max_wheel_speed: float = 0.7

    def __post_init__(self) -> None:
        require_positive(
            "limits",
            self,
            "max_linear",
            "max_angular",
            "linear_accel",
            "linear_decel",
            "angular_accel",
            "angular_decel",
            "max_wheel_speed",
        )


def _ramp(target: float, current: float, accel: float, decel: float, dt: float) -> float:
    """Move ``current`` towards ``target`` no faster than the accel (speeding up) or decel limit."""
    if target == current:
        return target
    speeding_up = abs(target) > abs(current) and (
        current == 0 or math.copysign(1, target) == math.copysign(1, current)
    )
    rate = accel if speeding_up else decel
    step = rate * dt
    if abs(target - current) <= step:
        return target
    return current + math.copysign(step, target - current)


def limit_twist(
    command: Twist2D, previous: Twist2D, dt: float, limits: VelocityLimits, wheel_separation: float
) -> Twist2D:
    """The command the base will actually execute over the next ``dt`` seconds.

    Order as in a base driver: clamp to the top speeds, keep the outer wheel under its top speed
    (scaling v and omega together, so the path's curvature is kept), then ramp from the previous
    command within the acceleration limits.
    """
    if not (math.isfinite(command.v) and math.isfinite(command.omega)):
        raise ValueError(f"velocity command must be finite, got v={command.v}, omega={command.omega}")
    v = max(-limits.max_linear, min(limits.max_linear, command.v))
    w = max(-limits.max_angular, min(limits.max_angular, command.omega))
    rim = abs(v) + abs(w) * wheel_separation / 2.0
    if rim > limits.max_wheel_speed:
        scale = limits.max_wheel_speed / rim
        v, w = v * scale, w * scale
    v = _ramp(v, previous.v, limits.linear_accel, limits.linear_decel, dt)
    w = _ramp(w, previous.omega, limits.angular_accel, limits.angular_decel, dt)
    return Twist2D(v, w)


def wheel_speeds(twist: Twist2D, wheel_radius: float, wheel_separation: float) -> tuple[float, float]:
    """Left and right wheel angular speeds (rad/s) for a twist."""
    half = wheel_separation / 2.0
    return (twist.v - twist.omega * half) / wheel_radius, (twist.v + twist.omega * half) / wheel_radius
