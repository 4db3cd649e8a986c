"""Controllers and the velocity limits every command passes through."""

from tnapf_sim.control.limits import VelocityLimits, limit_twist, wheel_speeds

__all__ = ["VelocityLimits", "limit_twist", "wheel_speeds"]
