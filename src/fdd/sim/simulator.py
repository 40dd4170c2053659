"""One simulated robot in its world: physics, drive, encoders and sensors on one event clock.

It advances time and answers "what is the state"; the caller decides what to command.
"""

from __future__ import annotations

import mujoco
import numpy as np

from fdd.sim.clock import EventClock, Tick
from fdd.sim.imu import Imu
from fdd.sim.lidar import Lidar
from fdd.sim.robot import (
    DiffDrive,
    OdometryErrors,
    RobotHandles,
    WheelOdometry,
    ground_truth_pose,
    place_robot,
    tilt,
    touches_world,
)
from fdd.sim.world import World


class Simulator:
    """Owns an MjData for ``world.model`` and the robot parts that read and drive it.

    ``odometry_errors`` (with ``rng`` for their slip) make the wheel odometry a real one's.
    """

    def __init__(
        self,
        world: World,
        odometry_errors: OdometryErrors | None = None,
        rng: np.random.Generator | None = None,
    ):
        cfg = world.config
        self.world = world
        self.model = world.model
        self.data = mujoco.MjData(world.model)
        self.handles = RobotHandles.from_model(world.model)
        self.clock = EventClock.from_rates(
            cfg.physics.timestep, cfg.rates.encoder_hz, cfg.rates.control_hz, cfg.rates.lidar_hz
        )
        # What the robot's software takes the wheel radius to be (a wheel radius error: not
        # the wheels' own), for the commands it sends and the odometry it integrates.
        radius = self.handles.wheel_radius / (cfg.robot.wheel_radius_ratio or 1.0)
        self.drive = DiffDrive(
            self.handles, cfg.robot.max_wheel_speed, cfg.robot.max_wheel_accel, radius
        )
        self.odometry = WheelOdometry(radius, self.handles.wheel_separation, odometry_errors, rng)
        self.lidar = Lidar(world, self.handles, cfg.lidar)
        self.imu = Imu(self.handles, cfg.imu)
        self._wheel_l, self._wheel_r = (int(i) for i in self.handles.wheel_qpos)
        self.step = 0
        self._ready = False

    def reset(self, pose=None) -> None:
        """Place the robot at rest at ``pose`` (default: the layout's start pose)."""
        mujoco.mj_resetData(self.model, self.data)
        place_robot(self.model, self.data, self.handles, pose or self.world.layout.start_pose)
        self.drive.reset()
        self.odometry.reset(self.wheel_angles())
        self.step = 0
        self._ready = True

    @property
    def time(self) -> float:
        return self.step * self.clock.dt

    def wheel_angles(self) -> tuple[float, float]:
        """Encoder readings (rad), left and right."""
        q = self.data.qpos
        return float(q[self._wheel_l]), float(q[self._wheel_r])

    def ground_truth(self) -> np.ndarray:
        """Pose (x, y, yaw) of base_link in the world frame."""
        return ground_truth_pose(self.data, self.handles)

    def tilt(self) -> float:
        """Angle (rad) between base_link's z axis and the vertical."""
        return tilt(self.data, self.handles)

    def touches_world(self) -> bool:
        """Whether the robot is in contact with a wall or obstacle."""
        return touches_world(self.data, self.handles)

    def advance(self, tick: Tick) -> None:
        """Step physics to ``tick``; on encoder ticks update odometry and the wheel ramp.

        The wheel loop runs at the encoder rate, so a command takes effect at the next
        encoder tick, as on a base whose motor controller polls its encoders.
        """
        if not self._ready:
            raise RuntimeError("Simulator.advance called before reset")
        if tick.steps:
            mujoco.mj_step(self.model, self.data, tick.steps)
            self.step += tick.steps
        if tick.encoder:
            dt = self.clock.encoder_every * self.clock.dt
            if self.step:
                self.odometry.update(self.wheel_angles(), dt)
            self.drive.apply(self.data, dt)
