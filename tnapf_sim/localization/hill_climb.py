"""The move set shared by the compiled scan matchers (gmapping-lite's and the map localiser's)."""

from __future__ import annotations

from numba import njit


@njit(cache=True, inline="always")
def pose_move(x: float, y: float, a: float, m: int, lstep: float, astep: float):
    """Candidate ``m`` (0-5) of a hill-climb step: +x, -x, +y, -y, +yaw, -yaw."""
    if m == 0:
        return x + lstep, y, a
    if m == 1:
        return x - lstep, y, a
    if m == 2:
        return x, y + lstep, a
    if m == 3:
        return x, y - lstep, a
    if m == 4:
        return x, y, a + astep
    return x, y, a - astep
