import math

import numpy as np
import pytest

from tnapf_sim.errors import InputFileError
from tnapf_sim.nav.scripted import play_twists
from tnapf_sim.sim import RobotConfig, SimConfig, Simulation, StartPoseError
from tnapf_sim.types import Pose2D, Twist2D, wrap_angle

from .helpers import box_room, open_floor

NOISELESS = SimConfig().noiseless()


def test_straight_two_metres_odometry_within_2cm_and_1deg():
    with Simulation(open_floor(), NOISELESS) as sim:
        # ramp up at 0.3 m/s^2 (0.15 m), cruise 5.75 s (1.725 m), brake at 0.36 m/s^2 (0.125 m)
        play_twists(sim, [(Twist2D(0.3, 0.0), 6.75), (Twist2D(), 2.0)])
        truth, odom = sim.true_pose(), sim.odom_pose()
    assert truth.x == pytest.approx(2.0, abs=0.01)
    assert truth.distance_to(odom) < 0.02
    assert abs(math.degrees(wrap_angle(truth.yaw - odom.yaw))) < 1.0


def test_full_spin_odometry_within_2cm_and_1deg():
    turned = 0.0
    with Simulation(open_floor(), NOISELESS) as sim:
        last = sim.true_pose().yaw
        # ramp-up (3.5 rad/s^2) and braking (4.2 rad/s^2) add 0.024 s to the 2 pi s at 1 rad/s
        for twist, duration in ((Twist2D(0.0, 1.0), 2 * math.pi + 0.024), (Twist2D(), 2.0)):
            for _ in range(round(duration * 20)):
                yaw = sim.step(twist).true_pose.yaw
                turned += wrap_angle(yaw - last)
                last = yaw
        truth, odom = sim.true_pose(), sim.odom_pose()
    assert turned == pytest.approx(2 * math.pi, abs=0.1)  # it really went round once
    assert truth.distance_to(odom) < 0.02
    assert abs(math.degrees(wrap_angle(truth.yaw - odom.yaw))) < 1.0


def test_driver_limits_hold_in_the_physics():
    with Simulation(open_floor(), NOISELESS) as sim:
        speeds = [sim.robot.true_twist().v for _ in range(60) if sim.step(Twist2D(3.0, 0.0))]
        # 0.3 m/s^2 from rest: 0.15 m/s after half a second, and never above 0.7 m/s
        assert speeds[9] == pytest.approx(0.15, abs=0.01)
        for _ in range(60):
            sim.step(Twist2D(3.0, 0.0))
        assert sim.robot.true_twist().v == pytest.approx(0.7, abs=0.01)
        assert sim.step(Twist2D(3.0, 0.0)).command.v == pytest.approx(0.7)


def test_odometry_noise_is_seeded():
    def final_odom(seed):
        with Simulation(open_floor(), SimConfig(), seed=seed) as sim:
            play_twists(sim, [(Twist2D(0.4, 0.2), 4.0), (Twist2D(), 1.0)])
            return sim.odom_pose(), sim.true_pose()

    (a, ta), (b, _), (c, _) = final_odom(3), final_odom(3), final_odom(4)
    assert a == b and a != c
    assert a.distance_to(ta) > 1e-4  # noise is on by default


def test_urdf_that_disagrees_with_the_kinematics_is_refused():
    with pytest.raises(InputFileError, match=r"kobuki.urdf: wheels are 0.035 m in radius and 0.23 m apart"):
        Simulation(open_floor(), SimConfig(robot=RobotConfig(wheel_radius=0.04)))
    with pytest.raises(InputFileError, match="robot URDF not found"):
        Simulation(open_floor(), SimConfig(robot=RobotConfig(urdf="nonexistent.urdf")))


def test_urdf_whose_base_disagrees_with_the_footprint_is_refused():
    with pytest.raises(
        InputFileError,
        match=r"kobuki.urdf: the base's collision cylinder is 0.176 m in radius, but robot.base_radius "
        r"\(the footprint's robot_radius\) is 0.2 m",
    ):
        Simulation(open_floor(), SimConfig(robot=RobotConfig(base_radius=0.2)))


def test_start_pose_where_the_robot_does_not_fit():
    with pytest.raises(StartPoseError, match=r"does not fit at \(0.1, 1\): nearest obstacle 0.100 m away"):
        Simulation(box_room(), NOISELESS, start=Pose2D(0.1, 1.0))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"control_hz": 7}, "must divide physics_hz"),
        ({"physics_hz": 0}, "sim.physics_hz must be an integer of at least 1"),
        ({"solver_iterations": 0}, "solver_iterations"),
    ],
)
def test_rates_that_do_not_fit_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        SimConfig(**kwargs)


def test_lidar_rate_is_rounded_to_whole_physics_steps():
    from tnapf_sim.sim import LidarConfig

    assert SimConfig().scan_steps == 44 and SimConfig().lidar_hz == pytest.approx(240 / 44)
    assert SimConfig(lidar=LidarConfig(rate_hz=10.0)).scan_steps == 24
    with pytest.raises(ValueError, match="not within 1 %"):
        SimConfig(lidar=LidarConfig(rate_hz=9.7))
    with pytest.raises(ValueError, match="1-10 Hz"):
        LidarConfig(rate_hz=12.0)


def test_time_is_counted_in_physics_steps():
    with Simulation(open_floor(), NOISELESS) as sim:
        times = [sim.step(Twist2D()).time for _ in range(400)]
    assert times[-1] == 400 / 20 and times[0] == 12 / 240
    np.testing.assert_allclose(np.diff(times), 0.05, rtol=0, atol=1e-12)
