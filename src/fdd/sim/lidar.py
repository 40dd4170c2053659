"""A 2D 360-degree LiDAR: one ``mj_multiRay`` per scan into the room's walls and obstacles.

Rays are cast in the world's ray model (walls and obstacles only, see ``build_ray_spec``), so
the robot and floor can never be hit and cost nothing.

Beam ``i`` of ``N`` points at ``theta_i = -pi + 2*pi*i/N`` in the laser frame (x forward of the
laser, which is yawed 180 deg on Stretch, so theta = 0 looks behind the robot). Returns outside
[range_min, range_max] and no-returns are stored as ``r_inf``. The logged scan keeps beams
``floor(linspace(0, N - 1, M))`` (the predecessor's rule: first and last raw beams kept, no
averaging).
"""

from __future__ import annotations

import mujoco
import numpy as np

from fdd.config.sim import LidarConfig
from fdd.sim.robot import RobotHandles
from fdd.sim.world import World


def beam_angles(n_beams: int) -> np.ndarray:
    """Laser-frame angles (rad) of the raw beams, shape (n_beams,)."""
    return -np.pi + 2.0 * np.pi * np.arange(n_beams) / n_beams


def logged_indices(n_beams: int, n_logged: int) -> np.ndarray:
    """Raw-beam indices kept in the logged scan, shape (n_logged,)."""
    return np.floor(np.linspace(0, n_beams - 1, n_logged)).astype(np.int64)


class Lidar:
    """Casts scans from the robot's ``laser`` site; knows nothing about faults."""

    def __init__(self, world: World, h: RobotHandles, cfg: LidarConfig):
        self._m = world.model
        self._rays = world.ray_model
        self._ray_data = mujoco.MjData(world.ray_model)
        mujoco.mj_forward(self._rays, self._ray_data)  # static geoms: poses computed once
        self._site = h.lidar_site
        self.cfg = cfg
        self.angles = beam_angles(cfg.n_beams)
        self.logged = logged_indices(cfg.n_beams, cfg.n_logged)
        self.logged_angles = self.angles[self.logged]
        self._local = np.stack(
            [np.cos(self.angles), np.sin(self.angles), np.zeros(cfg.n_beams)], axis=1
        )
        self._dirs = np.empty(3 * cfg.n_beams)
        self._dist = np.empty(cfg.n_beams)
        self._geomid = np.empty(cfg.n_beams, dtype=np.int32)

    def origin(self, d: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        """World position (3,) in m and rotation matrix (3, 3) of the laser frame."""
        return d.site_xpos[self._site].copy(), d.site_xmat[self._site].reshape(3, 3).copy()

    def scan(self, d: mujoco.MjData, rng: np.random.Generator | None = None) -> np.ndarray:
        """Raw ranges (n_beams,) in m, with baseline noise on valid returns when ``rng`` is given.

        ``d`` is the robot model's data; its kinematics are refreshed first, since after
        ``mj_step`` the site pose is one step stale.
        """
        mujoco.mj_kinematics(self._m, d)
        pos, rot = self.origin(d)
        np.matmul(self._local, rot.T, out=self._dirs.reshape(-1, 3))
        mujoco.mj_multiRay(
            self._rays,
            self._ray_data,
            pos,
            self._dirs,
            None,
            1,
            -1,
            self._geomid,
            self._dist,
            None,
            self.cfg.n_beams,
            self.cfg.range_max,
        )
        r = self._dist.copy()
        valid = (r >= self.cfg.range_min) & (r <= self.cfg.range_max)
        if rng is not None and self.cfg.noise_std > 0:
            r += rng.normal(0.0, self.cfg.noise_std, r.shape)
        r[~valid] = self.cfg.r_inf
        return r

    def downsample(self, ranges: np.ndarray) -> np.ndarray:
        """The logged beams of a raw scan, as float32 (n_logged,)."""
        return ranges[self.logged].astype(np.float32)
