import math

import numpy as np
import pytest

from tests.sim.helpers import box_room, exact_ranges
from tnapf_sim.grid.occupancy import FREE, OCCUPIED, OccupancyGrid
from tnapf_sim.localization.map_matcher import MapLocalizer, MatcherConfig
from tnapf_sim.sim.lidar import beam_angles
from tnapf_sim.types import Pose2D, Scan
from tnapf_sim.world import rasterize

ROOM = box_room()
ANGLES = beam_angles(360)


def scan_at(p: Pose2D) -> Scan:
    c, s = math.cos(p.yaw), math.sin(p.yaw)
    rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    r = exact_ranges(ROOM, np.array([p.x, p.y, 0.15]), rot, ANGLES)
    return Scan(0.0, ANGLES, r, np.isfinite(r), 0.15, 12.0)


@pytest.fixture(scope="module")
def localizer():
    return MapLocalizer(rasterize(ROOM, 0.05, margin=0.5))


@pytest.mark.parametrize("offset", [(0.06, -0.04, 0.03), (-0.1, 0.05, -0.05), (0.0, 0.0, 0.0)])
def test_scan_matching_pulls_a_wrong_prediction_back(localizer, offset):
    truth = Pose2D(1.7, 2.1, 0.3)
    localizer.reset(Pose2D(truth.x + offset[0], truth.y + offset[1], truth.yaw + offset[2]), Pose2D(0, 0, 0))
    est = localizer.correct(scan_at(truth), Pose2D(0, 0, 0))
    # the field measures to occupied cell centres, half a cell behind a wall lying on a cell edge
    assert math.hypot(est.x - truth.x, est.y - truth.y) < 0.02
    assert abs(est.yaw - truth.yaw) < 0.01


def test_odometry_prediction_composes_increments(localizer):
    localizer.reset(Pose2D(1.0, 1.0, math.pi / 2), Pose2D(5.0, 5.0, 0.0))
    est = localizer.predict(Pose2D(5.5, 5.0, 0.0))  # 0.5 m forward in the odom frame
    assert est.x == pytest.approx(1.0) and est.y == pytest.approx(1.5)


def test_a_scan_the_map_cannot_explain_is_rejected(localizer):
    localizer.reset(Pose2D(1.7, 2.1, 0.3), Pose2D(0, 0, 0))
    ranges = np.full(360, 0.5)  # a wall all round at 0.5 m: nothing like the room
    junk = Scan(0.0, ANGLES, ranges, np.ones(360, bool), 0.15, 12.0)
    before = localizer.rejections
    est = localizer.correct(junk, Pose2D(0, 0, 0))
    assert localizer.rejections == before + 1
    assert est.as_array() == pytest.approx([1.7, 2.1, 0.3])


def test_bad_settings_are_refused():
    with pytest.raises(ValueError, match="sigma"):
        MatcherConfig(sigma=0)


def _room_seen_by_beams() -> OccupancyGrid:
    """The room as gmapping-lite would map it from exact scans at a few poses: a cell is
    occupied where a beam ended, and carries the mean of the ends in it. The cells are laid so
    that every face lies a fifth of the way into a cell (x0 = -0.61 m, y0 = -0.61 m)."""
    template = rasterize(ROOM, 0.05, margin=0.51)
    sums = np.zeros((*template.shape, 3))
    for pose in (Pose2D(1.0, 1.0, 0.0), Pose2D(3.0, 2.2, 1.0), Pose2D(1.5, 2.5, -2.0), Pose2D(3.3, 0.5, 2.5)):
        s = scan_at(pose)
        ends = np.column_stack(
            (pose.x + s.ranges * np.cos(pose.yaw + s.angles), pose.y + s.ranges * np.sin(pose.yaw + s.angles))
        )[s.valid]
        for x, y in ends:
            r, c = template.world_to_cell(x, y)
            cx, cy = template.cell_to_world(r, c)
            sums[r, c] += (x - cx, y - cy, 1.0)
    hit = sums[..., 2] > 0
    with np.errstate(invalid="ignore"):
        surface = sums[..., :2] / sums[..., 2:]
    cells = np.where(hit, OCCUPIED, FREE).astype(np.uint8)
    return OccupancyGrid(cells, template.resolution, template.origin, surface=surface)


def test_the_field_measures_from_where_the_walls_were_seen_not_from_cell_centres():
    grid = _room_seen_by_beams()
    centres = MapLocalizer(grid, MatcherConfig(surface_split=1))
    seen = MapLocalizer(grid)
    assert seen.field_resolution == pytest.approx(0.01) and centres.field_resolution == 0.05
    # the inner face x = 0 lies a fifth of the way into its cells, whose centres are 1.5 cm in
    # front of it; the beam ends are on it, and their means are drawn on 1 cm cells, whose centres
    # are 5 mm in front of it (the face lies on a fine cell's edge)
    ys = np.linspace(0.4, 2.6, 12)
    xs = np.full_like(ys, 0.3)
    assert centres.distance_to_map(xs, ys) == pytest.approx(0.285, abs=1e-9)
    assert seen.distance_to_map(xs, ys) == pytest.approx(0.295, abs=1e-4)


def test_localising_on_the_seen_surface_is_closer_than_on_cell_centres():
    grid = _room_seen_by_beams()
    for truth in (Pose2D(2.2, 1.6, 0.7), Pose2D(0.8, 2.3, 2.0), Pose2D(3.0, 2.0, -1.0)):
        errors = {}
        for split in (1, 5):
            loc = MapLocalizer(grid, MatcherConfig(surface_split=split))
            loc.reset(Pose2D(truth.x + 0.04, truth.y - 0.03, truth.yaw + 0.02), Pose2D(0, 0, 0))
            est = loc.correct(scan_at(truth), Pose2D(0, 0, 0))
            errors[split] = math.hypot(est.x - truth.x, est.y - truth.y)
        # from the centres the room looks 1.5 cm further along x and y (about 2 cm off); from the
        # surface, what is left is the 1 cm cells' half a cell in each (about 7 mm)
        assert errors[5] < 0.008 < 0.018 < errors[1], errors


def test_a_map_without_surface_points_is_measured_from_cell_centres():
    grid = rasterize(ROOM, 0.05, margin=0.5)
    loc = MapLocalizer(grid)  # the default split, no points to place
    assert loc.field_resolution == 0.05
    assert loc.field.shape == grid.shape
