"""The counters every part of the compiled TNAPF search writes into (one int64 array)."""

#: Names of the counters array returned by ``tnapf_kernel``, in index order.
COUNTERS = (
    "potential_field_steps",
    "three_neighbor_searches",
    "three_neighbor_expansions",
    "rotations",
    "full_expansion_fallbacks",
    "regions_processed",
    "rectangles_filled",
    "rectangles_rejected_cover",
    "rectangles_rejected_cut",
    "attraction_blocked",
    "loops_removed",
    "iterations",
    "nodes_paper",
    "chain_backoffs",
)
(
    _APF,
    _TN_SEARCHES,
    _TN_EXPANSIONS,
    _ROT,
    _FALLBACK,
    _REG,
    _FILLED,
    _REJ_COVER,
    _REJ_CUT,
    _APF_BLOCKED,
    _LOOPS,
    _ITER,
    _PAPER,
    _BACKOFF,
) = range(14)
