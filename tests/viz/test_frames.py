"""The video's frames (issue 25): the top-down panel's key, the true pose visible with the
estimate on it, TNAPF's virtual obstacles shown whole, the chase camera on the robot's side of
the walls."""

import math

import numpy as np
import pybullet as p
import pytest

from tnapf_sim.defaults import KOBUKI_RADIUS
from tnapf_sim.grid.costmap import make_cost_grid
from tnapf_sim.grid.occupancy import FREE, OCCUPIED, OccupancyGrid
from tnapf_sim.sim.camera import PROBE_START, PROBE_Z, chase_eye
from tnapf_sim.sim.simulation import Simulation
from tnapf_sim.types import Pose2D
from tnapf_sim.viz.frames import (
    ESTIMATE_RGB,
    PATH_RGB,
    TRACK_RGB,
    TRUE_RGB,
    VIRTUAL_RGB,
    TopDownPanel,
)
from tnapf_sim.viz.recorder import OVERLAYS
from tnapf_sim.world import load_world, resolve_world


@pytest.fixture(scope="module")
def room():
    """A 4 x 4 m room with 0.2 m walls, its costmap and a virtual-obstacle mask on it."""
    cells = np.full((80, 80), FREE, np.uint8)
    cells[:4], cells[-4:], cells[:, :4], cells[:, -4:] = OCCUPIED, OCCUPIED, OCCUPIED, OCCUPIED
    grid = OccupancyGrid(cells, 0.05, (0.0, 0.0, 0.0))
    costmap = make_cost_grid(grid).grid
    virtual = np.zeros(costmap.shape, bool)
    virtual[12:15, 20:24] = True  # free cells, in the open: as tnapf fills a pocket
    virtual[8, 8] = True  # one against the inflation
    assert not (virtual & costmap.occupied)[12:15, 20:24].any()
    return grid, costmap, virtual


def _panel(room, overlays=True):
    grid, costmap, virtual = room
    panel = TopDownPanel(grid, costmap, (320, 320))
    if overlays:
        details = {"virtual_obstacles": virtual, "switching_area": np.zeros_like(virtual)}
        for key, rgb, label, alpha in OVERLAYS:  # as the recorder adds them
            panel.add_overlay(details[key], costmap, rgb, label, alpha)
    return panel


def _pixel(panel, img, x, y):
    col, row = panel.to_px(x, y)
    return tuple(int(v) for v in img[int(row), int(col)])


def test_every_virtual_obstacle_cell_shows_in_its_colour(room):
    grid, costmap, virtual = room
    panel, bare = _panel(room), _panel(room, overlays=False)
    img = panel.draw({}, None, None, None, None, "")
    plain = bare.draw({}, None, None, None, None, "")
    for x, y in costmap.cells_to_world(np.argwhere(virtual)):
        assert _pixel(panel, img, x, y) == VIRTUAL_RGB
        # a tint over the light map was within 45 of the cell's own colour: hard to see
        contrast = np.linalg.norm(np.subtract(VIRTUAL_RGB, _pixel(bare, plain, x, y)))
        assert contrast > 80


def test_the_true_pose_shows_under_an_estimate_on_top_of_it(room):
    panel = _panel(room)
    pose = Pose2D(2.0, 2.0, math.pi / 2)  # heading up: the ring's left and right are clear
    img = panel.draw({}, None, pose, pose, None, "")
    assert _pixel(panel, img, 2.0, 2.0) == TRUE_RGB
    cx, cy = panel.to_px(2.0, 2.0)
    r = max(KOBUKI_RADIUS * panel.scale, 4.0)
    row = img[int(cy), int(cx - r - 1) : int(cx - r + 3)]
    assert ESTIMATE_RGB in [tuple(int(v) for v in px) for px in row]  # the estimate's ring


def test_the_panel_has_a_key_to_its_colours(room):
    panel = _panel(room)
    track = np.array([[1.0, 1.0], [1.5, 1.2], [2.0, 2.0]])
    paths = {"tnapf": np.array([[1.0, 1.0], [2.0, 3.0], [3.0, 3.0]])}
    pose = Pose2D(2.0, 2.0, 0.0)
    img = panel.draw(paths, track, pose, Pose2D(2.1, 2.0, 0.0), None, "TNAPF")
    top = panel.height - panel.key_height
    assert panel.key_height >= 12
    assert panel.to_px(0.0, 0.0)[1] <= top  # the map ends above the key
    strip = {tuple(int(v) for v in px) for px in img[top:].reshape(-1, 3)}
    for rgb in (PATH_RGB["tnapf"], TRACK_RGB, TRUE_RGB, ESTIMATE_RGB, VIRTUAL_RGB):
        assert rgb in strip
    labels = [label for _, _, label in panel.key_entries(paths, track, pose, pose, None)]
    assert {"plan", "driven", "true pose", "estimate", "virtual obstacles", "inflation"} <= set(labels)
    assert "switching area" not in labels  # its mask is empty here


def _clear(cid, a, b) -> bool:
    return p.rayTest([*a, PROBE_Z], [*b, PROBE_Z], physicsClientId=cid)[0][0] < 0


def test_the_chase_camera_stays_on_the_robots_side_of_the_walls():
    world = load_world(resolve_world("corridor"))
    with Simulation(world) as sim:
        pose = sim.true_pose()  # facing north, 1 m from the south wall
        distance, pitch = 2.6, math.radians(38.0)
        behind = distance * math.cos(pitch)
        unclipped = (pose.x - behind * math.cos(pose.yaw), pose.y - behind * math.sin(pose.yaw))
        assert not world.bounds.contains(*unclipped)  # where the camera stood: outside the wall
        x, y, z = chase_eye(sim.cid, pose, distance, -38.0)
        assert world.bounds.contains(x, y)
        near = (pose.x - PROBE_START * math.cos(pose.yaw), pose.y - PROBE_START * math.sin(pose.yaw))
        assert _clear(sim.cid, near, (x, y))
        assert z == pytest.approx(0.1 + distance * math.sin(pitch))  # as high: it sees over the walls
        open_floor = Pose2D(1.0, 3.6, math.pi / 2)  # nothing within 2 m behind
        ex, ey, _ = chase_eye(sim.cid, open_floor, distance, -38.0)
        assert math.hypot(ex - open_floor.x, ey - open_floor.y) == pytest.approx(behind)
