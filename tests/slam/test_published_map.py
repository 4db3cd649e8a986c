"""gmapping-lite's published map models and its speckle filter, on scans worked by hand."""

import math

import numpy as np
import pytest

from tnapf_sim.grid import FREE, OCCUPIED, UNKNOWN
from tnapf_sim.slam import GmappingConfig, GmappingLite, MapExtent
from tnapf_sim.types import Pose2D, Scan

EXTENT = MapExtent(0.0, 0.0, 3.0, 3.0)
START = Pose2D(1.025, 1.025, 0.0)  # the centre of cell (20, 20) at 0.05 m


def first_scan_map(config: GmappingConfig, ranges, angles):
    """The map the filter publishes from one scan (the first is mapped from the start pose as it is)."""
    ranges = np.asarray(ranges, float)
    scan = Scan(0.0, np.asarray(angles, float), ranges, np.isfinite(ranges), 0.15, 12.0)
    slam = GmappingLite(config, EXTENT, START)
    slam.process(scan, START)
    return slam


def test_one_beam_hit_ratio_map_by_hand():
    slam = first_scan_map(GmappingConfig(published_map="hit_ratio", particles=2), [0.5], [0.0])
    cells = slam.publish().cells
    # the beam runs along row 20 from cell 20; its end, 0.5 m on, is in cell 30
    assert cells[20, 30] == OCCUPIED
    assert np.all(cells[20, 20:30] == FREE)
    seen = np.zeros(cells.shape, bool)
    seen[20, 20:31] = True
    assert np.all(cells[~seen] == UNKNOWN)
    hits, visits = slam.hit_counts()
    assert hits.sum() == 1 and visits[20, 30] == 1 and visits.sum() == 11


@pytest.mark.parametrize("model", ["hit_ratio", "logodds"])
def test_the_published_map_carries_where_in_each_cell_the_beams_ended(model):
    # two beams along row 20 end 0.51 and 0.52 m on, at x = 1.535 and 1.545 in cell 30, whose
    # centre is x = 1.525: the mean end is 1.5 cm past the centre, on the row's centre line
    slam = first_scan_map(GmappingConfig(published_map=model, particles=2), [0.51, 0.52], [0.0, 0.0])
    grid = slam.publish()
    assert grid.cells[20, 30] == OCCUPIED
    assert grid.surface[20, 30] == pytest.approx([0.015, 0.0], abs=1e-6)
    assert np.isnan(grid.surface[20, :30]).all() and np.isnan(grid.surface[21]).all()


def _stray_return_scan():
    """Ten beams (within a thousandth of a radian of each other) cross cell (20, 30) to a
    surface 1 m ahead, then one beam ends in that cell: a false echo after ten looks through."""
    angles = [0.0001 * k for k in range(10)] + [0.0]
    ranges = [1.0] * 10 + [0.5]
    return ranges, angles


@pytest.mark.parametrize(("model", "expected"), [("logodds", UNKNOWN), ("hit_ratio", FREE)])
def test_one_stray_return_after_many_looks_through(model, expected):
    slam = first_scan_map(GmappingConfig(published_map=model, particles=2), *_stray_return_scan())
    cells = slam.publish().cells
    # log-odds: ten frees reach the clamp's floor (-2), one hit lifts it to -1.15, an occupancy
    # of 0.24, between free_thresh (0.196) and occupied_thresh: unknown. Hit ratio: 1 hit in 11.
    assert cells[20, 30] == expected
    assert cells[20, 40] == OCCUPIED  # the surface the ten beams ended on, either way
    hits, visits = slam.hit_counts()
    assert (hits[20, 30], visits[20, 30]) == (1.0, 11.0)


def test_the_speckle_filter_drops_a_lone_return_before_mapping():
    # a run of beams on a wall 1 m ahead, and at the far side one lone return 0.4 m out
    angles = np.radians(np.arange(-10, 11, 1.0)).tolist() + [math.pi]
    ranges = [1.0 / math.cos(a) for a in angles[:-1]] + [0.4]
    kept = first_scan_map(GmappingConfig(particles=2), ranges, angles)
    filtered = first_scan_map(GmappingConfig(particles=2, speckle_filter_distance=0.1), ranges, angles)
    lone = (20, 12)  # 0.4 m behind the start
    assert kept.publish().cells[lone] == OCCUPIED
    assert filtered.publish().cells[lone] == UNKNOWN
    # the wall's returns have neighbours within 0.1 m, so every one of them stays
    assert filtered.hit_counts()[0].sum() == kept.hit_counts()[0].sum() - 1


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"published_map": "ratio"}, "gmapping.published_map must be one of logodds, hit_ratio, got 'ratio'"),
        ({"occ_thresh": 1.0}, "gmapping.occ_thresh must be a number strictly between 0 and 1"),
        ({"speckle_filter_distance": -0.1}, "speckle_filter_distance must be a non-negative number"),
    ],
)
def test_bad_settings_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        GmappingConfig(**kwargs)


def test_the_default_is_gmappings_hit_ratio_map():
    assert GmappingConfig().published_map == "hit_ratio"
    cells = first_scan_map(GmappingConfig(particles=2), *_stray_return_scan()).publish().cells
    assert cells[20, 30] == FREE  # 1 hit in 11 beams, at or below occ_thresh


@pytest.mark.parametrize(("model", "per_cell"), [("hit_ratio", 29), ("logodds", 33)])
def test_fixed_bytes_count_the_published_maps_peak(model, per_cell):
    # 10 m at 0.05 m: 200 x 200 cells, 7 x 7 tiles of 32 cells; each particle's tile table takes
    # 8 bytes a tile, publishing takes the grid (1), hit sums (12) and surface offsets (8), and
    # visits (4) and ratios (4) for the hit ratio, log-odds (4) and probabilities (8) for log-odds
    config = GmappingConfig(particles=30, published_map=model)
    expected = 30 * 49 * 8 + 200 * 200 * per_cell
    assert GmappingLite.fixed_bytes(config, MapExtent(0.0, 0.0, 10.0, 10.0)) == expected
