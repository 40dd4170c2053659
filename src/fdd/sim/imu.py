"""The base IMU: MuJoCo accelerometer and gyro on the ``imu`` site, plus white noise."""

from __future__ import annotations

import mujoco
import numpy as np

from fdd.config.sim import ImuConfig
from fdd.sim.robot import RobotHandles


class Imu:
    """Reads specific force (m/s^2, gravity included) and angular rate (rad/s) in the IMU frame."""

    def __init__(self, h: RobotHandles, cfg: ImuConfig):
        self._acc = slice(h.acc_adr, h.acc_adr + 3)
        self._gyro = slice(h.gyro_adr, h.gyro_adr + 3)
        self.cfg = cfg

    def read(
        self, d: mujoco.MjData, rng: np.random.Generator | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Accelerometer (3,) and gyro (3,) readings; noisy when ``rng`` is given."""
        acc = d.sensordata[self._acc].copy()
        gyro = d.sensordata[self._gyro].copy()
        if rng is not None:
            acc += rng.normal(0.0, self.cfg.acc_noise_std, 3)
            gyro += rng.normal(0.0, self.cfg.gyro_noise_std, 3)
        return acc, gyro
