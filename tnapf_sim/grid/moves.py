"""The 8-neighbour move set, the corner-cutting policy and reachability on a blocked mask.

Directions are numbered counter-clockwise from +col (east), treating columns as x and rows as y
(REP-103 with row 0 at the bottom). Direction ``k`` is at angle ``k * 45`` degrees.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

#: (d_row, d_col) for direction k = 0..7, counter-clockwise from east.
DIRECTIONS = np.array([(0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1)], dtype=np.int64)

#: Corner-cutting policies by name, with the codes the compiled kernels use.
CORNER_CUTTING = {
    "forbid": 0,  # diagonal only if both orthogonal cells beside it are free (Moving AI, robots)
    "allow_one": 1,  # diagonal if at least one of them is free (no squeezing between two blocks)
    "allow": 2,  # any diagonal between two free cells
}


def is_reachable(
    blocked: np.ndarray, start: tuple[int, int], goal: tuple[int, int], corner_cutting: str = "forbid"
) -> bool:
    """Whether ``goal`` can be reached from ``start`` with 8-neighbour moves under the policy.

    Under "forbid" and "allow_one" every legal diagonal can be replaced by two orthogonal moves
    through a free cell, so reachability is plain 4-connectivity; under "allow" it is 8-connectivity.
    """
    if corner_cutting not in CORNER_CUTTING:
        raise ValueError(f"corner_cutting must be one of {sorted(CORNER_CUTTING)}, got {corner_cutting!r}")
    blocked = np.asarray(blocked, dtype=bool)
    if blocked[start] or blocked[goal]:
        return False
    structure = np.ones((3, 3), bool) if corner_cutting == "allow" else None
    labels, _ = ndimage.label(~blocked, structure=structure)
    return bool(labels[start] == labels[goal])
