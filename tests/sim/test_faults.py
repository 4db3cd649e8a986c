"""Faults in the simulator: each one does what its documentation says, measured against the same
run without it, and a run without faults is unchanged by their existence."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tnapf_sim.config_tree import ConfigError, build
from tnapf_sim.sim import SimConfig, Simulation
from tnapf_sim.sim.faults import FaultsConfig, check_faults_world, place_on_path, point_on_path
from tnapf_sim.types import Pose2D, Twist2D
from tnapf_sim.world import load_world, resolve_world

from .helpers import box_room


def faults(data) -> FaultsConfig:
    return build(FaultsConfig, data, "faults")


@pytest.fixture(scope="module")
def corridor():
    return load_world(resolve_world("corridor"))


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"lidar": {"dropot": 0.2}}, "faults.lidar.dropot: unknown key"),
        ({"lidar": {"dropout": 1.0}}, "lidar.dropout must be below 1"),
        ({"lidar": {"latency_s": 3.0}}, "lidar.latency_s must be at most 2 s"),
        ({"wheels": {"slip_patches": [{"radius": 0.4}]}}, "give exactly one of center [x, y] or on_path"),
        ({"wheels": {"slip_patches": [{"center": [1, 1], "traction": 2}]}}, "slip_patch.traction"),
        ({"events": [{"at_s": 1.0}]}, "faults.events[0]: a fault event needs exactly one of"),
        ({"events": [{"at_s": 1.0, "close": "a", "open": "b"}]}, "got close, open"),
        (
            {"events": [{"at_s": 1, "add_box": {"center": [1, 1], "sise": 1}}]},
            "faults.events[0].add_box.sise",
        ),
        ({"events": [{"at_s": -1.0, "close": "a"}]}, "event.at_s must be a non-negative number"),
        (
            {"events": [{"at_s": 1.0, "add_box": 3}]},
            "faults.events[0]: add_box must be a mapping of its settings",
        ),
        ({"events": [{"at_s": 1.0, "close": 3}]}, "faults.events[0].close: expected text, got 3"),
    ],
)
def test_bad_fault_settings_are_one_line_naming_the_key(data, message):
    with pytest.raises(ConfigError) as err:
        faults(data)
    assert message in str(err.value) and "\n" not in str(err.value)


@pytest.mark.parametrize(
    ("events", "message"),
    [
        ([{"at_s": 1, "close": "door_north"}], "faults.events[0].close: corridor has no door 'door_north'"),
        (
            [{"at_s": 1, "remove": "crate"}],
            "faults.events[0].remove: no box named 'crate' was added before 1 s",
        ),
        (
            [{"at_s": 5, "remove": "b"}, {"at_s": 9, "add_box": {"center": [1, 3], "name": "b"}}],
            "faults.events[0].remove: no box named 'b'",
        ),
        (
            [{"at_s": 1, "kidnap": {"x": 2.8, "y": 3.0}}],
            "faults.events[0].kidnap: the robot (radius 0.176 m)",
        ),
        (
            [{"at_s": 1, "kidnap": {"x": 40.0, "y": 1.0}}],
            "faults.events[0].kidnap: (40, 1) is outside corridor's bounds x 0..5.5, y 0..6",
        ),
        (
            [{"at_s": 2, "add_box": {"center": [50, 50], "size": [0.3, 0.3]}}],
            "faults.events[0].add_box.center [50.0, 50.0] is outside corridor's bounds",
        ),
    ],
)
def test_events_the_world_cannot_hold_are_refused(corridor, events, message):
    with pytest.raises(ConfigError) as err:
        check_faults_world(faults({"events": events}), corridor, 0.176)
    assert message in str(err.value)


def test_a_slip_patch_outside_the_world_is_refused(corridor):
    patches = {"slip_patches": [{"center": [1.0, 1.0], "radius": 0.3}, {"center": [99, 99], "radius": 0.3}]}
    with pytest.raises(
        ConfigError, match=r"faults.wheels.slip_patches\[1\].center \[99.0, 99.0\] is outside"
    ):
        check_faults_world(faults({"wheels": patches}), corridor, 0.176)


def test_on_path_places_at_a_fraction_of_the_path_length():
    path = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 1.0]])
    assert point_on_path(path, 0.5) == (2.0, 0.0)
    assert point_on_path(path, 0.875) == pytest.approx((3.0, 0.5))
    placed = place_on_path(
        faults({
            "events": [{"at_s": 1, "add_box": {"on_path": 0.25}}],
            "wheels": {"slip_patches": [{"on_path": 0.5}]},
        }),
        path,
    )  # fmt: skip
    assert placed.events[0].add_box.center == (1.0, 0.0) and placed.events[0].add_box.on_path is None
    assert placed.wheels.slip_patches[0].center == (2.0, 0.0)


def _scans(world, fault_data, steps=20, seed=3, config=None, start=None):
    with Simulation(world, config or SimConfig(), seed=seed, start=start, faults=faults(fault_data)) as sim:
        out = [sim.last_scan]
        for _ in range(steps):
            out.extend(sim.step(Twist2D()).scans)
        return out, sim


def test_a_run_with_default_faults_is_the_run_without_any():
    a, _ = _scans(box_room(), {})
    with Simulation(box_room(), SimConfig(), seed=3) as sim:
        b = [sim.last_scan] + [r for _ in range(20) for r in sim.step(Twist2D()).scans]
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x.scan.ranges, y.scan.ranges)
        assert x.odom_pose == y.odom_pose


def test_dropout_drops_that_share_of_beams_and_leaves_the_sensor_own_draws_alone():
    clean, _ = _scans(box_room(), {})
    faulty, _ = _scans(box_room(), {"lidar": {"dropout": 0.5}})
    nan = np.mean([np.isnan(r.scan.ranges).mean() for r in faulty])
    # the sensor's own 1 % and the fault's 50 % together: 1 - 0.99 * 0.5
    assert nan == pytest.approx(0.505, abs=0.03)
    for c, f in zip(clean, faulty, strict=True):
        kept = ~np.isnan(f.scan.ranges)
        np.testing.assert_array_equal(c.scan.ranges[kept], f.scan.ranges[kept])


def test_noise_scale_multiplies_the_range_error():
    cfg = SimConfig()
    truth, sim0 = _scans(box_room(), {}, config=cfg)
    noisy, _ = _scans(box_room(), {"lidar": {"noise_scale": 4.0}}, config=cfg)
    with Simulation(box_room(), cfg.noiseless(), seed=3) as sim:
        exact = sim.lidar.true_ranges()
    ok = np.isfinite(exact)
    e1 = np.nanstd(truth[0].scan.ranges[ok] - exact[ok])
    e4 = np.nanstd(noisy[0].scan.ranges[ok] - exact[ok])
    assert e4 / e1 == pytest.approx(4.0, rel=0.02)


def test_bias_and_spurious_returns():
    cfg = SimConfig().noiseless()
    clean, _ = _scans(box_room(), {}, config=cfg, steps=0)
    biased, _ = _scans(box_room(), {"lidar": {"bias_m": 0.1}}, config=cfg, steps=0)
    ok = np.isfinite(clean[0].scan.ranges)
    np.testing.assert_allclose(biased[0].scan.ranges[ok] - clean[0].scan.ranges[ok], 0.1, atol=1e-9)
    spur, _ = _scans(box_room(), {"lidar": {"spurious_rate": 0.3}}, config=cfg, steps=0)
    short = spur[0].scan.ranges < clean[0].scan.ranges - 1e-9
    assert 0.2 < short.mean() < 0.4  # false returns always come short of the true range
    assert np.all(spur[0].scan.ranges[short] >= cfg.lidar.range_min)


def test_a_turned_lidar_reports_the_beams_of_the_turned_angles():
    cfg = SimConfig().noiseless()
    clean, _ = _scans(box_room(), {}, config=cfg, steps=0)
    turned, _ = _scans(box_room(), {"lidar": {"yaw_offset_deg": 10.0}}, config=cfg, steps=0)
    # beams are 1 degree apart: the turned sensor's beam k sees what beam k + 10 saw
    np.testing.assert_allclose(turned[0].scan.ranges, np.roll(clean[0].scan.ranges, -10), atol=1e-5)


def test_latency_delivers_each_scan_late_with_the_odometry_of_its_arrival():
    cfg = SimConfig()
    with Simulation(box_room(), cfg, seed=1, faults=faults({"lidar": {"latency_s": 0.25}})) as sim:
        arrivals = []
        for _ in range(30):
            step = sim.step(Twist2D(0.2, 0.0))
            arrivals += [(step.time, rec) for rec in step.scans]
    assert arrivals
    for t, rec in arrivals:
        assert t - rec.scan.time == pytest.approx(0.25, abs=1.0 / cfg.physics_hz + 1.0 / cfg.control_hz)
        # the odometry is the arrival's: ahead of the pose the scan was taken at
        assert rec.odom_pose.x - rec.true_pose.x > 0.02


def test_slip_patch_is_friction_the_encoders_do_not_know_about():
    def odometry_error(data):
        world = box_room(Pose2D(1.2, 1.5, 0.0))
        with Simulation(world, SimConfig().noiseless(), seed=0, faults=faults(data)) as sim:
            for k in range(80):
                sim.step(Twist2D(0.0, 1.5) if k < 40 else Twist2D(0.3, 0.0))
            truth, odom = sim.true_pose(), sim.odom_pose()
        return math.hypot(truth.x - odom.x, truth.y - odom.y), abs(
            math.remainder(truth.yaw - odom.yaw, 2 * math.pi)
        )

    dry = odometry_error({})
    ice = odometry_error(
        {"wheels": {"slip_patches": [{"center": [1.2, 1.5], "radius": 0.5, "traction": 0.02}]}}
    )
    elsewhere = odometry_error(
        {"wheels": {"slip_patches": [{"center": [3.5, 2.5], "radius": 0.3, "traction": 0.02}]}}
    )
    assert dry[1] < 0.02 and elsewhere == dry
    assert ice[1] > 10 * dry[1] or ice[0] > 10 * dry[0]


def test_odometry_faults_bend_and_stretch_the_dead_reckoning():
    def drive_straight(data):
        world = load_world(resolve_world("corridor"))
        with Simulation(world, SimConfig().noiseless(), seed=0, start=Pose2D(1.0, 1.05, math.pi / 2),
                        faults=faults(data)) as sim:  # fmt: skip
            for _ in range(100):
                sim.step(Twist2D(0.3, 0.0))
            return sim.true_pose(), sim.odom_pose()

    truth, odom = drive_straight({"odometry": {"scale_error": 0.1}})
    driven = truth.y - 1.05
    assert (odom.y - 1.05) / driven == pytest.approx(1.1, abs=0.01)
    truth, odom = drive_straight({"odometry": {"yaw_drift_deg_per_m": 10.0}})
    assert math.degrees(odom.yaw - truth.yaw) / (truth.y - 1.05) == pytest.approx(10.0, rel=0.05)


def test_events_change_the_world_at_their_times(corridor):
    data = {
        "events": [
            {"at_s": 0.5, "close": "door_west"},
            {"at_s": 1.0, "add_box": {"center": [1.0, 1.7], "size": [0.3, 0.3], "name": "b"}},
            {"at_s": 1.5, "remove": "b"},
            {"at_s": 2.0, "open": "door_west"},
            {"at_s": 2.5, "kidnap": {"x": 4.3, "y": 1.0, "yaw": 0.0}},
        ]
    }
    seen = []
    with Simulation(corridor, SimConfig(), seed=0, faults=faults(data)) as sim:
        for _ in range(60):
            sim.step(Twist2D())
            seen.append((round(sim.time, 2), sim.world.clearance(0.875, 2.0), sim.world.clearance(1.0, 1.7)))
        log = sim.event_log
        truth, odom = sim.true_pose(), sim.odom_pose()
    assert [text for _, text in log] == [
        "door door_west closes", "box b appears at (1.00, 1.70)", "box b leaves", "door door_west opens",
        "robot carried to (4.30, 1.00, 0.00)",
    ]  # fmt: skip
    assert [t for t, _ in log] == pytest.approx([0.5, 1.0, 1.5, 2.0, 2.5], abs=1 / 240)
    by_time = dict((t, (door, box)) for t, door, box in seen)
    assert by_time[0.45][0] > 0.0 and by_time[0.75][0] == 0.0 and by_time[2.25][0] > 0.0
    assert by_time[0.75][1] > 0.0 and by_time[1.25][1] == 0.0 and by_time[1.75][1] > 0.0
    assert truth.distance_to(Pose2D(4.3, 1.0, 0.0)) < 0.01
    assert odom.distance_to(corridor.start) < 0.01  # carried: the wheels did not turn
