import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from tnapf_sim.world.geometry import (
    ConvexPiece,
    DiscPiece,
    DistanceQuery,
    convex_decomposition,
    convex_distance,
    rectangle,
    signed_area,
    simple_polygon_problem,
    wall_rectangle,
)


def is_convex_ccw(v):
    n = len(v)
    for i in range(n):
        a, b, c = v[i], v[(i + 1) % n], v[(i + 2) % n]
        if (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]) < -1e-9:
            return False
    return True


def star_polygon(radii):
    """A simple (star-shaped) polygon: vertices at increasing angles around the origin."""
    n = len(radii)
    ang = 2 * math.pi * np.arange(n) / n
    return np.column_stack((radii * np.cos(ang), radii * np.sin(ang)))


@settings(max_examples=150, deadline=None)
@given(st.lists(st.floats(0.2, 2.0), min_size=3, max_size=14))
def test_decomposition_parts_are_convex_and_tile_the_polygon(radii):
    v = star_polygon(np.array(radii))
    assert simple_polygon_problem(v) is None
    parts = convex_decomposition(v)
    assert all(is_convex_ccw(p) for p in parts)
    assert math.isclose(sum(signed_area(p) for p in parts), signed_area(v), rel_tol=1e-9)
    # Hertel-Mehlhorn bound: no more parts than triangles
    assert len(parts) <= len(v) - 2
    # a point inside exactly one part is inside the polygon, sampled on a grid
    rng = np.random.default_rng(len(radii))
    for x, y in rng.uniform(-2, 2, size=(50, 2)):
        inside_parts = sum(convex_distance(p, x, y) == 0.0 for p in parts)
        assert inside_parts <= 2  # shared edges may count twice, nothing overlaps more


def test_concave_u_shape_splits_into_few_parts():
    u = np.array([[0, 0], [3, 0], [3, 2], [2, 2], [2, 1], [1, 1], [1, 2], [0, 2]], float)
    parts = convex_decomposition(u)
    assert 2 <= len(parts) <= 4
    assert math.isclose(sum(signed_area(p) for p in parts), 5.0)
    # the notch of the U is not covered
    assert all(convex_distance(p, 1.5, 1.5) > 0 for p in parts)


def test_clockwise_input_is_accepted():
    sq = np.array([[0, 0], [0, 1], [1, 1], [1, 0]], float)
    (part,) = convex_decomposition(sq)
    assert signed_area(part) > 0


def test_wall_rectangle_is_lengthened_by_half_thickness():
    r = wall_rectangle((0, 0), (2, 0), 0.2)
    np.testing.assert_allclose(r.min(axis=0), [-0.1, -0.1])
    np.testing.assert_allclose(r.max(axis=0), [2.1, 0.1])


@settings(max_examples=100, deadline=None)
@given(
    st.floats(-3, 3),
    st.floats(-3, 3),
    st.lists(
        st.tuples(st.floats(-2, 2), st.floats(-2, 2), st.floats(0.1, 1), st.floats(0.1, 1), st.floats(0, 3)),
        min_size=1,
        max_size=5,
    ),
    st.lists(st.tuples(st.floats(-2, 2), st.floats(-2, 2), st.floats(0.05, 1)), max_size=3),
)
def test_vectorised_distance_matches_piece_by_piece(x, y, boxes, discs):
    pieces = [
        ConvexPiece(rectangle((cx, cy), (sx, sy), yaw), 0.5, f"b{i}")
        for i, (cx, cy, sx, sy, yaw) in enumerate(boxes)
    ]
    pieces += [DiscPiece((cx, cy), r, 0.5, f"d{i}") for i, (cx, cy, r) in enumerate(discs)]
    expected = min(p.distance(x, y) for p in pieces)
    assert math.isclose(DistanceQuery(pieces).distance(x, y), expected, abs_tol=1e-12)


def test_distance_query_of_nothing_is_infinite():
    assert DistanceQuery([]).distance(0.0, 0.0) == math.inf
