import numpy as np
import pytest

from tnapf_sim.grid import OCCUPIED, is_reachable
from tnapf_sim.planning import plan
from tnapf_sim.types import Pose2D
from tnapf_sim.world import load_world, rasterize, resolve_world
from tnapf_sim.world.spec import Bounds, Box, Cylinder, Wall, WorldSpec, available_worlds

SHIPPED_WORLDS = available_worlds()

KOBUKI_RADIUS = 0.176


def world(**kw):
    return WorldSpec("t", Bounds(0, 0, 2, 1), Pose2D(0.05, 0.05), Pose2D(1.95, 0.95), **kw)


def test_box_on_cell_edges_fills_exactly_its_cells():
    g = rasterize(world(obstacles=(Box((1.0, 0.5), (0.4, 0.2)),)), resolution=0.1)
    assert g.shape == (10, 20) and g.origin == (0.0, 0.0, 0.0)
    rows, cols = np.nonzero(g.occupied)
    assert (rows.min(), rows.max(), cols.min(), cols.max()) == (4, 5, 8, 11)
    assert g.occupied.sum() == 8


def test_thin_wall_is_never_missed():
    # 2 cm thick, far thinner than a cell and between cell centres
    g = rasterize(world(walls=(Wall(((0.33, 0.0), (0.33, 1.0)), thickness=0.02),)), resolution=0.1)
    assert g.occupied[:, 3].all() and g.occupied.sum() == 10


def test_disc_uses_exact_square_overlap():
    # r = 0.1 centred on a cell corner only touches the next ring of cells: not occupied
    g = rasterize(world(obstacles=(Cylinder((1.0, 0.5), 0.1),)), resolution=0.1)
    assert g.occupied[4:6, 9:11].all() and g.occupied.sum() == 4
    # r = 0.12 reaches 2 cm into the edge neighbours but not the diagonal ones (0.141 away)
    g = rasterize(world(obstacles=(Cylinder((1.0, 0.5), 0.12),)), resolution=0.1)
    assert g.occupied[3:7, 9:11].all() and g.occupied[4:6, 8:12].all()
    assert not g.occupied[3, 8] and not g.occupied[6, 11]
    assert g.occupied.sum() == 12


def test_rotated_box_matches_point_sampling():
    w = world(obstacles=(Box((1.0, 0.5), (0.8, 0.3), yaw=0.6),))
    g = rasterize(w, resolution=0.05)
    # a cell whose centre lies inside the box must be occupied; one whose whole square is
    # farther than half a diagonal from the box must be free
    for r in range(g.height):
        for c in range(g.width):
            x, y = g.cell_to_world(r, c)
            d = w.clearance(x, y)
            if d == 0.0:
                assert g.cells[r, c] == OCCUPIED
            elif d > 0.05 * np.sqrt(2) / 2 + 1e-9:
                assert g.cells[r, c] != OCCUPIED


@pytest.mark.parametrize("name", SHIPPED_WORLDS)
def test_shipped_world_is_navigable_for_the_inflated_robot(name):
    w = load_world(resolve_world(name))
    truth = rasterize(w, resolution=0.05)
    inflated = truth.inflate(KOBUKI_RADIUS)
    start = inflated.world_to_cell(w.start.x, w.start.y)
    goal = inflated.world_to_cell(w.goal.x, w.goal.y)
    assert not inflated.blocked()[start] and not inflated.blocked()[goal]
    assert is_reachable(inflated.blocked(), start, goal)
    # the mapping route can be driven: consecutive waypoints are connected for the robot
    cells = [inflated.world_to_cell(x, y) for x, y in w.mapping_route]
    for a, b in zip(cells, cells[1:], strict=False):
        assert is_reachable(inflated.blocked(), a, b)


def test_corridor_shortest_path_is_as_long_as_the_papers():
    """The paper's A* path in its corridor was 686 cm; ours is built to need 6.5-7 m."""
    w = load_world(resolve_world("corridor"))
    inflated = rasterize(w, resolution=0.05).inflate(KOBUKI_RADIUS)
    start = inflated.world_to_cell(w.start.x, w.start.y)
    goal = inflated.world_to_cell(w.goal.x, w.goal.y)
    result = plan(inflated, start, goal, planner="dijkstra")
    assert result.success
    # octile length overestimates the any-angle shortest path by a few per cent
    assert 6.5 <= result.length_m <= 7.2


@pytest.mark.parametrize("name", SHIPPED_WORLDS)
def test_mapping_route_legs_keep_clear_of_obstacles(name):
    """Each leg is a straight line an operator drives; 0.3 m from the robot centre to any solid."""
    w = load_world(resolve_world(name))
    points = [(w.start.x, w.start.y), *w.mapping_route]
    for (ax, ay), (bx, by) in zip(points, points[1:], strict=False):
        for t in np.linspace(0.0, 1.0, 101):
            assert w.clearance(ax + t * (bx - ax), ay + t * (by - ay)) >= 0.3 - 1e-9, (ax, ay, bx, by, t)
