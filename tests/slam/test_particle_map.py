"""What each particle's own map records (``GmappingConfig.particle_map``), on scans worked by hand:
every beam in log-odds, or the beams' end cells alone, as slam_gmapping keeps its particles' maps."""

import numpy as np
import pytest

from tnapf_sim.slam import GmappingConfig, GmappingLite, MapExtent
from tnapf_sim.types import Pose2D, Scan

EXTENT = MapExtent(0.0, 0.0, 3.0, 3.0)
START = Pose2D(1.025, 1.025, 0.0)  # the centre of cell (20, 20) at 0.05 m


def _scan(ranges, angles):
    ranges = np.asarray(ranges, float)
    return Scan(0.0, np.asarray(angles, float), ranges, np.isfinite(ranges), 0.15, 12.0)


def _first_scan(model, ranges, angles):
    slam = GmappingLite(GmappingConfig(particles=2, particle_map=model), EXTENT, START)
    slam.process(_scan(ranges, angles), START)
    return slam


def test_a_hit_only_map_holds_the_end_cells_and_nothing_before_them():
    # three beams along row 20 and column 20: ends in cells (20, 30), (30, 20) and, off to the
    # left, (20, 12); one no-return beam straight down
    ranges, angles = [0.5, 0.5, 0.4, np.inf], [0.0, np.pi / 2, np.pi, -np.pi / 2]
    hits = _first_scan("hits", ranges, angles)
    logodds, sums = hits.particle_map(0)
    written = np.argwhere(logodds != 0.0)
    assert sorted(map(tuple, written)) == [(20, 12), (20, 30), (30, 20)]
    l_occ = np.float32(GmappingConfig().l_occ)
    assert np.all(logodds[tuple(written.T)] == l_occ)
    # the mean hit points, as the matcher reads them, are those of the log-odds map
    full = _first_scan("logodds", ranges, angles)
    np.testing.assert_array_equal(sums, full.particle_map(0)[1])
    # the log-odds map also freed the cells the beams crossed: 10 along +x (the start cell
    # among them), 9 more along +y, 7 along -x, and the no-return beam's 20 down to the map's edge
    assert (full.particle_map(0)[0] < 0).sum() == 10 + 9 + 7 + 20
    # the published map is traced from the trajectory either way: the same map
    np.testing.assert_array_equal(hits.publish().cells, full.publish().cells)


def test_a_wall_crossed_by_later_beams_stays_in_a_hit_only_map():
    # a first scan hits cell (20, 30); later scans from the same pose see 1 m through it, as
    # when a door that was shut is open: log-odds frees the cell back to the clamp's floor,
    # the hit-only map keeps it a wall
    wall = ([0.5], [0.0])
    through = ([1.0] * 9, [0.0001 * k for k in range(9)])
    maps = {}
    for model in ("logodds", "hits"):
        slam = GmappingLite(GmappingConfig(particles=2, particle_map=model, linearUpdate=0.0), EXTENT, START)
        slam.process(_scan(*wall), START)
        for _ in range(3):
            slam._integrate_all(slam._beams(_scan(*through)))  # mapped where they were taken
        maps[model] = slam.particle_map(0)[0]
    assert maps["logodds"][20, 30] == np.float32(GmappingConfig().clamp_min)
    assert maps["hits"][20, 30] == np.float32(GmappingConfig().l_occ)
    assert maps["hits"][20, 40] > 0 and maps["logodds"][20, 40] > 0  # where the later beams ended


def test_particle_map_is_checked():
    with pytest.raises(ValueError, match="gmapping.particle_map must be one of logodds, hits, got 'hit'"):
        GmappingConfig(particle_map="hit")


def test_a_scan_ending_in_more_tiles_than_a_round_grants_is_mapped_whole():
    # 720 beams ending 1-14 m out on a 30 m map: several hundred distinct 32-cell tiles, more
    # than the 64 slots a round grants each particle, so the integration stops and resumes
    rng = np.random.default_rng(5)
    angles = np.linspace(-np.pi, np.pi, 720, endpoint=False)
    ranges = rng.uniform(1.0, 14.0, angles.size)
    extent = MapExtent(0.0, 0.0, 30.0, 30.0)
    start = Pose2D(15.0, 15.0, 0.3)
    config = GmappingConfig(particles=3, particle_map="hits")
    slam = GmappingLite(config, extent, start)
    scan = Scan(0.0, angles, ranges, np.ones(angles.size, bool), 0.15, 20.0)
    slam.process(scan, start)
    # the same by hand: l_occ once per beam at its end cell, clamped at clamp_max
    expected = np.zeros(slam.shape, np.float32)
    ex = (start.x - slam.x0 + ranges * np.cos(start.yaw + angles)) / config.delta
    ey = (start.y - slam.y0 + ranges * np.sin(start.yaw + angles)) / config.delta
    cells = np.floor(np.column_stack([ey, ex])).astype(int)
    for r, c in cells:
        expected[r, c] = min(expected[r, c] + np.float32(config.l_occ), np.float32(config.clamp_max))
    tiles = {(r >> 5, c >> 5) for r, c in cells}
    assert len(tiles) > 64
    for i in range(config.particles):
        logodds, sums = slam.particle_map(i)
        np.testing.assert_array_equal(logodds, expected)
        assert sums[..., 2].sum() == angles.size
