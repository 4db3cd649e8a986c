import math

import numpy as np
import pytest

from tests.sim.helpers import box_room, exact_ranges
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
