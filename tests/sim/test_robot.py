import math

import mujoco
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fdd.se2 import wrap_angle
from fdd.sim.robot import DiffDrive, RobotHandles, WheelOdometry, yaw_from_quat
from fdd.sim.simulator import Simulator


def drive(world, v, w, seconds, settle=3.0):
    """Command (v, w) for ``seconds``, then stop; return start/end poses, odometry, max tilt."""
    sim = Simulator(world)
    sim.reset()
    n_cmd = round(seconds / sim.clock.dt)
    start = sim.ground_truth()
    yaw_total, last_yaw, max_tilt = 0.0, start[2], 0.0
    for tick in sim.clock.ticks(n_cmd + sim.clock.n_steps(settle)):
        sim.advance(tick)
        if tick.control:
            active = sim.step < n_cmd
            sim.drive.command(v if active else 0.0, w if active else 0.0)
        if tick.encoder:
            yaw = sim.ground_truth()[2]
            yaw_total += float(wrap_angle(yaw - last_yaw))
            last_yaw = yaw
            mujoco.mj_kinematics(sim.model, sim.data)
            max_tilt = max(max_tilt, sim.tilt())
    end = sim.ground_truth()
    return start, end, yaw_total, sim.odometry.pose.copy(), max_tilt


def test_handles_read_the_stretch_geometry(world):
    m = world.model
    h = RobotHandles.from_model(m)
    assert h.wheel_radius == pytest.approx(0.0508)
    assert h.wheel_separation == pytest.approx(0.3153)
    assert m.body_subtreemass[h.base_body] == pytest.approx(23.0, abs=0.5)
    np.testing.assert_allclose(m.site_pos[h.lidar_site], [0.004, 0.0, 0.1664])
    assert yaw_from_quat(m.site_quat[h.lidar_site]) == pytest.approx(np.pi)
    assert len(h.geoms) <= 8 and np.all(m.geom_group[h.geoms] == 1)


def test_straight_drive_covers_distance_and_odometry_agrees(world):
    start, end, yaw, odom, max_tilt = drive(world, 0.2, 0.0, 10.0)
    dist = math.dist(start[:2], end[:2])
    assert dist == pytest.approx(2.0, rel=0.02)
    assert math.hypot(*odom[:2]) == pytest.approx(dist, rel=0.01)
    assert abs(yaw) < 0.02
    assert max_tilt < math.radians(2)


def test_a_loaded_base_with_a_wheel_radius_error(world):
    # unseen_base: 10 kg more in the chassis, and tyres 1.5 % smaller than the drive and
    # odometry assume: the wheels turn at the assumed rate, so the base covers 1.5 % less
    # than commanded, and the odometry reads the commanded distance, 1/0.985 of the true one.
    from fdd.config.sim import load_sim_config
    from fdd.sim.world import make_world

    loaded = make_world(load_sim_config(profile="unseen_base"))  # drive(): no odometry errors
    h = RobotHandles.from_model(loaded.model)
    base = world.model.body_subtreemass[RobotHandles.from_model(world.model).base_body]
    assert loaded.model.body_subtreemass[h.base_body] == pytest.approx(base + 10.0)
    start, end, _, odom, _ = drive(loaded, 0.15, 0.0, 10.0)
    dist = math.dist(start[:2], end[:2])
    assert dist == pytest.approx(1.5 * 0.985, rel=0.02)
    assert math.hypot(*odom[:2]) == pytest.approx(dist / 0.985, rel=0.005)


def test_in_place_rotation_turns_and_odometry_agrees(world):
    start, end, yaw, odom, max_tilt = drive(world, 0.0, 1.0, 2 * np.pi)
    assert yaw == pytest.approx(2 * np.pi, rel=0.02)
    assert odom[2] == pytest.approx(yaw, rel=0.01)
    assert math.dist(start[:2], end[:2]) < 0.02
    assert max_tilt < math.radians(2)


def test_arc_stays_upright_and_odometry_tracks(world):
    _, _, yaw, odom, max_tilt = drive(world, 0.25, 0.6, 8.0)
    assert max_tilt < math.radians(2)
    assert odom[2] == pytest.approx(yaw, rel=0.01)


def test_diff_drive_limits_wheel_speed_and_keeps_curvature(world):
    h = RobotHandles.from_model(world.model)
    dd = DiffDrive(h, max_wheel_speed=0.3, max_wheel_accel=0.3)
    left, right = dd.command(0.5, 1.0)
    assert max(abs(left), abs(right)) == pytest.approx(0.3)
    v, w = (left + right) / 2, (right - left) / h.wheel_separation
    assert w / v == pytest.approx(1.0 / 0.5)  # same curvature as commanded
    np.testing.assert_allclose(dd.command(0.1, 0.0), [0.1, 0.1])


def test_diff_drive_ramps_at_the_acceleration_limit(world):
    h = RobotHandles.from_model(world.model)
    d = mujoco.MjData(world.model)
    dd = DiffDrive(h, max_wheel_speed=0.3, max_wheel_accel=0.3)
    dd.command(0.2, 0.0)
    speeds = []
    for _ in range(50):
        dd.apply(d, 0.02)
        speeds.append(d.ctrl[h.actuators] * h.wheel_radius)
    speeds = np.array(speeds)
    np.testing.assert_allclose(np.diff(speeds[:, 0])[:5], 0.3 * 0.02)
    np.testing.assert_allclose(speeds[-1], [0.2, 0.2])


def test_odometry_straight_and_turn_in_place():
    odo = WheelOdometry(0.05, 0.3)
    odo.reset(np.zeros(2))
    odo.update(np.array([2.0, 2.0]), 0.1)  # both wheels roll 0.1 m
    np.testing.assert_allclose(odo.pose, [0.1, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(odo.velocity, [1.0, 0.0])
    odo.update(np.array([2.0 - 1.0, 2.0 + 1.0]), 0.1)  # +-0.05 m: turn of 0.1 / 0.3 rad
    np.testing.assert_allclose(odo.pose, [0.1, 0.0, 1 / 3], atol=1e-12)


def test_odometry_requires_reset():
    with pytest.raises(RuntimeError, match="before reset"):
        WheelOdometry(0.05, 0.3).update(np.zeros(2), 0.02)


@settings(max_examples=60, deadline=None)
@given(
    dl=st.floats(-3.0, 3.0),
    dr=st.floats(-3.0, 3.0),
    n=st.integers(2, 40),
)
def test_odometry_arc_is_exact_whatever_the_sampling(dl, dr, n):
    """Constant wheel rates trace one arc: one big increment equals many small ones."""
    one = WheelOdometry(0.05, 0.3)
    one.reset(np.zeros(2))
    one.update(np.array([dl, dr]), 1.0)
    many = WheelOdometry(0.05, 0.3)
    many.reset(np.zeros(2))
    for k in range(1, n + 1):
        many.update(np.array([dl, dr]) * k / n, 1.0 / n)
    np.testing.assert_allclose(many.pose, one.pose, atol=1e-9)


def test_contact_with_a_wall_is_detected(world):
    sim = Simulator(world)
    sim.reset((2.6, 0.0, 0.0))  # 0.4 m from the east wall, facing it
    hit = False
    for tick in sim.clock.ticks(sim.clock.n_steps(4.0)):
        sim.advance(tick)
        sim.drive.command(0.2, 0.0)
        hit |= sim.touches_world()
    assert hit
    sim.reset()
    assert not sim.touches_world()
