"""Every code the compiled kernels and their Python wrappers agree on, in one place.

numba reads module-level integers as compile-time constants, so naming a code costs nothing in
the kernels. A wrapper translates an option's name into a code with the tables below
(:data:`CORNER_CODES`, :data:`HEURISTICS`) and a kernel's result back with the status codes and
:data:`COUNTERS`.
"""

from __future__ import annotations

from tnapf_sim.grid.moves import CORNER_CUTTING

# Corner-cutting policies (grid.moves.CORNER_CUTTING names them; the names below are the kernels').
#: A diagonal move only if both orthogonal cells beside it are free (Moving AI, robots).
CORNER_FORBID = 0
#: A diagonal move if at least one of them is free (no squeezing between two blocked cells).
CORNER_ALLOW_ONE = 1
#: Any diagonal move between two free cells.
CORNER_ALLOW = 2
#: Policy name -> kernel code.
CORNER_CODES = {"forbid": CORNER_FORBID, "allow_one": CORNER_ALLOW_ONE, "allow": CORNER_ALLOW}
if CORNER_CODES != CORNER_CUTTING:  # pragma: no cover - a guard for an edit of grid/moves.py
    raise ImportError(f"grid.moves.CORNER_CUTTING {CORNER_CUTTING} disagrees with the kernels' codes")

# Heuristics (H of F = G + H).
HEURISTIC_ZERO = 0
HEURISTIC_MANHATTAN = 1
HEURISTIC_OCTILE = 2
HEURISTIC_EUCLIDEAN = 3
HEURISTIC_CHEBYSHEV = 4
#: Heuristic name -> kernel code.
HEURISTICS = {
    "zero": HEURISTIC_ZERO,
    "manhattan": HEURISTIC_MANHATTAN,
    "octile": HEURISTIC_OCTILE,
    "euclidean": HEURISTIC_EUCLIDEAN,
    "chebyshev": HEURISTIC_CHEBYSHEV,
}

# How a search kernel ended (the first value every search kernel returns).
FOUND = 0
NO_PATH = 1
BOUND_HIT = 2

#: A cell index that is none: no jump point on a jump (JPS), no blocked cell on a line, a ring
#: whose free cells do not connect (TNAPF).
NO_CELL = -1
# How one of TNAPF's local searches ended when it reached no cell (else it returns the cell).
#: Nowhere left to search.
SEARCH_DEAD_END = -1
#: The iteration bound was reached.
SEARCH_BOUND_HIT = -2
#: TNAPF's region radius code for whole 8-connected obstacle regions (the option's None).
WHOLE_REGIONS = -1

# TNAPF's counters: indices into the int64 array the kernel returns, named as in COUNTERS.
CTR_POTENTIAL_FIELD_STEPS = 0
CTR_THREE_NEIGHBOR_SEARCHES = 1
CTR_THREE_NEIGHBOR_EXPANSIONS = 2
CTR_ROTATIONS = 3
CTR_FULL_EXPANSION_FALLBACKS = 4
CTR_REGIONS_PROCESSED = 5
CTR_RECTANGLES_FILLED = 6
CTR_RECTANGLES_REJECTED_COVER = 7
CTR_RECTANGLES_REJECTED_CUT = 8
CTR_ATTRACTION_BLOCKED = 9
CTR_LOOPS_REMOVED = 10
CTR_ITERATIONS = 11
CTR_NODES_PAPER = 12
CTR_CHAIN_BACKOFFS = 13
CTR_RING_SEARCHES = 14
CTR_REACHABILITY_SEARCHES = 15
CTR_REACHABILITY_CELLS = 16
CTR_WITNESS_PROOFS = 17
#: Names of the counters array returned by ``tnapf_kernel``, in index order (each ``CTR_<NAME>``).
COUNTERS = tuple(
    name[len("CTR_") :].lower()
    for name, _ in sorted(
        ((k, v) for k, v in globals().items() if k.startswith("CTR_")), key=lambda item: item[1]
    )
)
if [globals()[f"CTR_{n.upper()}"] for n in COUNTERS] != list(range(len(COUNTERS))):  # pragma: no cover
    raise ImportError("the CTR_ counter indices must run 0, 1, 2, ... without gaps")
#: The size of the counters array (a compile-time constant of the kernel).
N_COUNTERS = len(COUNTERS)
