"""When gmapping-lite updates: after linearUpdate of travel or angularUpdate of turn, as gmapping
does, and sooner when the lidar drops beams (``full_scan_returns``), on steps worked by hand."""

import math

import numpy as np
import pytest

from tnapf_sim.slam import GmappingConfig, GmappingLite, MapExtent
from tnapf_sim.types import Pose2D, Scan

EXTENT = MapExtent(0.0, 0.0, 4.0, 4.0)
STEP = 0.0625  # exact in binary, so the travel adds up without rounding


def _scan(returned: int, beams: int) -> Scan:
    angles = np.linspace(-math.pi, math.pi, beams, endpoint=False)
    ranges = np.full(beams, 1.0)
    ranges[returned:] = np.nan  # dropped beams, as the simulated lidar reports them
    return Scan(0.0, angles, ranges, np.isfinite(ranges), 0.15, 12.0)


def _update_steps(config: GmappingConfig, scan: Scan, steps: int, turn: bool = False) -> list[int]:
    """The steps (1-based) at which the filter updated, driving STEP m (or turning STEP rad) each."""
    slam = GmappingLite(config, EXTENT, Pose2D(1.0, 2.0, 0.0))
    slam.process(scan, Pose2D(1.0, 2.0, 0.0))  # the first scan is mapped, never counted
    updated = []
    for k in range(1, steps + 1):
        odom = Pose2D(1.0, 2.0, k * STEP) if turn else Pose2D(1.0 + k * STEP, 2.0, 0.0)
        if slam.process(scan, odom).updated:
            updated.append(k)
    return updated


@pytest.mark.parametrize(
    ("returned", "beams", "every"),
    [
        (20, 20, 8),  # whole scans: every linearUpdate, 0.5 m = 8 steps
        (19, 20, 8),  # 95 % of returns, over full_scan_returns (0.9): gmapping's rule
        (10, 20, 5),  # 50 %: due after 0.5 / 0.9 of 0.5 m = 0.278 m, 5 steps (4 make 0.25)
        (9, 50, 2),  # 18 %: due after 0.1 m, reached at the second step (0.125 m)
        (1, 50, 1),  # 2 %: due after a tenth of 0.5 m at the earliest, so every 0.0625 m step
        (0, 20, 1),  # nothing returned: the same floor (the update keeps the odometry poses)
    ],
)
def test_an_update_is_due_sooner_the_fewer_beams_return(returned, beams, every):
    config = GmappingConfig(particles=2)
    assert config.linearUpdate == 0.5 and config.full_scan_returns == 0.9
    assert _update_steps(config, _scan(returned, beams), 16) == list(range(every, 17, every))


def test_a_standing_robot_never_updates_whatever_returns():
    for returned in (0, 1, 20):
        slam = GmappingLite(GmappingConfig(particles=2), EXTENT, Pose2D(1.0, 2.0, 0.0))
        assert slam.process(_scan(returned, 20), Pose2D(1.0, 2.0, 0.0)).updated  # the first scan
        assert not any(slam.process(_scan(returned, 20), Pose2D(1.0, 2.0, 0.0)).updated for _ in range(20))
    # a 2 % scan while creeping 4 mm a step: due after 0.05 m, not at every step
    slam = GmappingLite(GmappingConfig(particles=2), EXTENT, Pose2D(1.0, 2.0, 0.0))
    slam.process(_scan(1, 50), Pose2D(1.0, 2.0, 0.0))
    updated = [k for k in range(1, 41) if slam.process(_scan(1, 50), Pose2D(1.0 + k / 256, 2.0, 0.0)).updated]
    assert updated == [13, 26, 39]  # 13 steps of 1/256 m are the first past 0.05 m


def test_the_count_is_of_the_scan_as_the_lidar_gave_it():
    # the speckle filter turns returns it drops into NaN; they do not make updates come sooner
    angles = np.linspace(-math.pi, math.pi, 20, endpoint=False)
    ranges = np.where(np.arange(20) % 2 == 0, 1.0, 3.0)  # every neighbour 2 m away: all dropped
    scan = Scan(0.0, angles, ranges, np.isfinite(ranges), 0.15, 12.0)
    config = GmappingConfig(particles=2, speckle_filter_distance=0.1)
    assert _update_steps(config, scan, 16) == [8, 16]


def test_gmappings_own_rule_when_turned_off():
    config = GmappingConfig(particles=2, full_scan_returns=0.0)
    assert _update_steps(config, _scan(9, 50), 16) == [8, 16]


def test_turning_in_place_is_scaled_alike():
    # angularUpdate 0.436 rad: 7 steps of 0.0625 rad with whole scans (6 make 0.375), and at 45 %
    # of returns half of it, 0.218 rad: 4 steps (3 make 0.1875)
    config = GmappingConfig(particles=2)
    assert _update_steps(config, _scan(20, 20), 14, turn=True) == [7, 14]
    assert _update_steps(config, _scan(9, 20), 12, turn=True) == [4, 8, 12]


@pytest.mark.parametrize("value", [-0.1, 1.5, True, "0.9"])
def test_a_bad_full_scan_returns_is_refused(value):
    with pytest.raises(ValueError, match="gmapping.full_scan_returns must be a number from 0 to 1"):
        GmappingConfig(full_scan_returns=value)
