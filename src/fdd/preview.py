"""`fdd preview`: drive the robot around its room with the wander controller and record it.

It shows a world (default or randomised layout) and its sensors before any fault, localiser
or navigator is involved; the same loop is the physics + LiDAR benchmark.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fdd.navigation.wander import Wander
from fdd.sim.simulator import Simulator
from fdd.sim.world import World


@dataclass(frozen=True)
class DriveTrace:
    """What one preview drive recorded at each LiDAR tick."""

    t: np.ndarray  # (n,) s
    ground_truth: np.ndarray  # (n, 3) x m, y m, yaw rad in the world frame
    odometry: np.ndarray  # (n, 3) odom -> base_link, odom frame = start pose
    scan: np.ndarray  # (n_beams,) m, the raw ranges of the last scan
    scan_origin: np.ndarray  # (3,) m, laser position of the last scan in the world
    scan_yaw: float  # rad, laser yaw of the last scan in the world
    angles: np.ndarray  # (n_beams,) rad, beam angles in the laser frame
    max_tilt: float  # rad
    collided: bool  # a robot geom touched a wall or obstacle at some scan

    @property
    def path_length(self) -> float:
        """Distance (m) driven, from the ground truth."""
        return float(np.hypot(*np.diff(self.ground_truth[:, :2], axis=0).T).sum())


def drive_preview(world: World, duration: float, seed: int) -> DriveTrace:
    """Wander for ``duration`` s of simulated time from the layout's start pose."""
    sim = Simulator(world)
    sim.reset()
    lidar_rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(1)[0])
    wander = Wander(sim.lidar.angles + np.pi, world.config.preview)  # laser yawed 180 deg
    t, gt, odom = [], [], []
    ranges = np.empty(0)
    max_tilt = 0.0
    collided = False
    for tick in sim.clock.ticks(sim.clock.n_steps(duration)):
        sim.advance(tick)
        if tick.lidar:
            ranges = sim.lidar.scan(sim.data, lidar_rng)
            t.append(sim.time)
            gt.append(sim.ground_truth())
            odom.append(sim.odometry.pose.copy())
            max_tilt = max(max_tilt, sim.tilt())
            collided |= sim.touches_world()
        if tick.control:
            sim.drive.command(*wander.command(ranges))
    pos, rot = sim.lidar.origin(sim.data)
    return DriveTrace(
        t=np.asarray(t),
        ground_truth=np.asarray(gt),
        odometry=np.asarray(odom),
        scan=ranges,
        scan_origin=pos,
        scan_yaw=float(np.arctan2(rot[1, 0], rot[0, 0])),
        angles=sim.lidar.angles,
        max_tilt=max_tilt,
        collided=collided,
    )
