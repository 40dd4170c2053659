import mujoco
import numpy as np
import pytest

from fdd.sim.imu import Imu
from fdd.sim.robot import RobotHandles, place_robot
from fdd.sim.simulator import Simulator


def test_at_rest_reads_gravity_and_no_rotation(cfg, world):
    m, d = world.model, mujoco.MjData(world.model)
    h = RobotHandles.from_model(m)
    place_robot(m, d, h, cfg.room.start_pose)
    mujoco.mj_step(m, d, 200)  # settle on the wheels and caster for 1 s
    acc, gyro = Imu(h, cfg.imu).read(d)
    np.testing.assert_allclose(acc, [0.0, 0.0, 9.81], atol=0.02)
    np.testing.assert_allclose(gyro, 0.0, atol=1e-3)


def test_noise_has_configured_std(cfg, world):
    m, d = world.model, mujoco.MjData(world.model)
    h = RobotHandles.from_model(m)
    place_robot(m, d, h, cfg.room.start_pose)
    imu = Imu(h, cfg.imu)
    clean_acc, clean_gyro = imu.read(d)
    rng = np.random.default_rng(0)
    reads = [imu.read(d, rng) for _ in range(20_000)]
    acc = np.array([r[0] for r in reads]) - clean_acc
    gyro = np.array([r[1] for r in reads]) - clean_gyro
    np.testing.assert_allclose(acc.std(axis=0), cfg.imu.acc_noise_std, rtol=0.03)
    np.testing.assert_allclose(gyro.std(axis=0), cfg.imu.gyro_noise_std, rtol=0.03)


def test_gyro_measures_yaw_rate(world):
    sim = Simulator(world)
    sim.reset()
    for tick in sim.clock.ticks(sim.clock.n_steps(3.0)):
        sim.advance(tick)
        if tick.control:
            sim.drive.command(0.0, 0.8)
    _, gyro = sim.imu.read(sim.data)
    assert gyro[2] == pytest.approx(0.8, rel=0.03)
