"""Random obstacle maps with an exact obstacle ratio and a guaranteed start-goal path."""

from __future__ import annotations

import numpy as np

from tnapf_sim.grid.moves import is_reachable

GENERATORS = ("clustered", "uniform")


def _uniform(shape: tuple[int, int], count: int, allowed: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    flat = np.flatnonzero(allowed.ravel())
    chosen = rng.choice(flat, size=count, replace=False)
    blocked = np.zeros(shape[0] * shape[1], dtype=bool)
    blocked[chosen] = True
    return blocked.reshape(shape)


def _clustered(count: int, allowed: np.ndarray, rng: np.random.Generator, blob_size: float) -> np.ndarray:
    # Blobs grow by attaching a random free cell 4-adjacent to an existing obstacle; a new blob is
    # seeded with probability 1/blob_size, so blob sizes are roughly geometric with that mean and
    # shapes are irregular and often concave (like the paper's Figure 10 maps).
    from tnapf_sim.grid._random_maps_kernel import grow_clusters

    return grow_clusters(allowed, int(count), 1.0 / blob_size, rng)


def random_map(
    shape: tuple[int, int],
    ratio: float,
    rng: np.random.Generator,
    start: tuple[int, int],
    goal: tuple[int, int],
    generator: str = "clustered",
    blob_size: float = 8.0,
    corner_cutting: str = "forbid",
    max_attempts: int = 1000,
) -> tuple[np.ndarray, int]:
    """Draw a blocked mask with exactly ``round(ratio * cells)`` obstacles and a start-goal path.

    Maps without a path are redrawn (rejection sampling, so the accepted maps are the generator's
    distribution conditioned on solvability).

    Returns:
        The boolean mask and the number of draws it took.
    """
    if generator not in GENERATORS:
        raise ValueError(f"generator must be one of {GENERATORS}, got {generator!r}")
    h, w = shape
    if h < 2 or w < 2:
        raise ValueError(f"map must be at least 2 x 2, got {shape}")
    count = int(round(ratio * h * w))
    allowed = np.ones(shape, dtype=bool)
    allowed[start] = allowed[goal] = False
    if not 0.0 <= ratio < 1.0 or count > allowed.sum():
        raise ValueError(f"obstacle ratio {ratio} leaves no room for start and goal on a {h} x {w} map")
    if blob_size < 1:
        raise ValueError(f"blob_size must be >= 1, got {blob_size}")
    for attempt in range(1, max_attempts + 1):
        if generator == "uniform":
            blocked = _uniform(shape, count, allowed, rng)
        else:
            blocked = _clustered(count, allowed, rng, blob_size)
        if is_reachable(blocked, start, goal, corner_cutting):
            return blocked, attempt
    raise RuntimeError(
        f"no solvable {generator} {h} x {w} map at obstacle ratio {ratio:g} in {max_attempts} draws "
        "(start and goal were cut off in every one): the ratio is too high for this map size"
    )
