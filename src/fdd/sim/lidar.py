"""A 2D LiDAR (360 degrees, or another laser's field of view): one ``mj_multiRay`` per scan
into the room's walls and obstacles.

Rays are cast in the world's ray model (walls and obstacles only, see ``build_ray_spec``), so
the robot and floor can never be hit and cost nothing.

Beam ``i`` of ``N`` points at ``theta_i = -pi + 2*pi*i/N`` in the laser frame (x forward of the
laser, which is yawed 180 deg on Stretch, so theta = 0 looks behind the robot). Returns outside
[range_min, range_max] and no-returns are stored as ``r_inf``, each with its REP 117 reason in
``code`` (``fdd.rep117``). The logged scan keeps beams
``floor(linspace(0, N - 1, M))`` (the predecessor's rule: first and last raw beams kept, no
averaging). Another laser (``lidar.sensor``: its own beam count, field of view and centre) is
cast on its own beams, and its logged scan is its nearest beam at each of those angles.

Beyond the paper's constant noise, the realism models of ``sim/lidar_model.py`` run when the
config turns them on (the ``stretch`` profile); with all of them off (``ideal``) a scan is
exactly the paper's: one Gaussian draw per beam, nothing else.
"""

from __future__ import annotations

import mujoco
import numpy as np

from fdd.config.sim import LidarConfig, SensorLayout
from fdd.rep117 import INVALID, NO_RETURN
from fdd.se2 import wrap_angle
from fdd.sim import lidar_model as lm
from fdd.sim.robot import RobotHandles
from fdd.sim.world import World


def beam_angles(n_beams: int) -> np.ndarray:
    """Laser-frame angles (rad) of the raw beams, shape (n_beams,)."""
    return -np.pi + 2.0 * np.pi * np.arange(n_beams) / n_beams


def logged_indices(n_beams: int, n_logged: int) -> np.ndarray:
    """Raw-beam indices kept in the logged scan, shape (n_logged,)."""
    return np.floor(np.linspace(0, n_beams - 1, n_logged)).astype(np.int64)


def logged_grid(cfg: LidarConfig) -> np.ndarray:
    """Laser-frame angles (rad) of the logged beams, shape (n_logged,): the dataset's grid,
    whichever laser made the scan."""
    return beam_angles(cfg.n_beams)[logged_indices(cfg.n_beams, cfg.n_logged)]


def nearest_beams(
    n: int, angle_min: float, inc: float, target: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """For every target angle the nearest of ``n`` beams at ``angle_min + i * inc``, and
    whether one lies within half a step of it (a scan of less than 360 degrees leaves the
    rest without)."""
    if n == 0 or inc == 0:
        return np.zeros(len(target), np.int64), np.zeros(len(target), bool)
    off = np.mod(target - angle_min + np.pi, 2 * np.pi) - np.pi  # in [-pi, pi)
    if inc < 0:
        off, inc = -off, -inc
    pos = np.where(off < -inc / 2, off + 2 * np.pi, off) / inc
    idx = np.rint(pos).astype(np.int64)
    inside = (idx >= 0) & (idx < n) & (np.abs(pos - idx) <= 0.5 + 1e-6)
    return np.clip(idx, 0, n - 1), inside


def sensor_layout(sensor: SensorLayout) -> tuple[float, float]:
    """(angle of the first beam, step between beams), rad, of another laser's scan."""
    return sensor.center - sensor.fov / 2, sensor.fov / (sensor.beams - 1)


class Lidar:
    """Casts scans from the robot's ``laser`` site; knows nothing about faults."""

    def __init__(self, world: World, h: RobotHandles, cfg: LidarConfig):
        self._m = world.model
        self._rays = world.ray_model
        self._ray_data = mujoco.MjData(world.ray_model)
        mujoco.mj_forward(self._rays, self._ray_data)  # static geoms: poses computed once
        self._site = h.lidar_site
        self.cfg = cfg
        self._outside = None  # logged beams no beam of the laser points at
        if cfg.sensor is None:
            self.angles = beam_angles(cfg.n_beams)
            self.logged = logged_indices(cfg.n_beams, cfg.n_logged)
        else:
            first, step = sensor_layout(cfg.sensor)
            self.angles = wrap_angle(first + step * np.arange(cfg.sensor.beams))
            self.logged, inside = nearest_beams(cfg.sensor.beams, first, step, logged_grid(cfg))
            self._outside = ~inside if not inside.all() else None
        self.n_raw = n = len(self.angles)
        self.logged_angles = self.angles[self.logged]
        self._local = np.stack([np.cos(self.angles), np.sin(self.angles), np.zeros(n)], axis=1)
        self._dirs = np.empty(3 * n)
        self._dist = np.empty(n)
        self._geomid = np.empty(n, dtype=np.int32)
        self._surfaces = world.surfaces
        self._occluded = lm.in_sectors(self.angles, cfg.occluded)
        self.realistic = bool(
            cfg.noise_per_m or cfg.bias_std or cfg.quantum or cfg.azimuth_std
            or cfg.speckle_probability or cfg.occluded or cfg.mixed_pixels.probability
            or cfg.returns.enabled
        )  # fmt: skip
        self.bias = 0.0  # m, this run's calibration bias
        self.code = np.full(n, NO_RETURN, np.uint8)  # the last scan's, per raw beam
        self.read_only(np.arange(n))  # every beam, until a run says which it reads

    def read_only(self, beams: np.ndarray) -> None:
        """Compute the realism models only for ``beams`` (raw indices); the others hold r_inf.

        A run reads a few hundred of the 2000 raw beams (the logged ones, AMCL's subset), and
        every fault acts beam by beam, so the beams nobody reads need no model: the same
        scans for a fifth of the work. The ideal profile casts only these beams (the others
        hold r_inf; every random draw still covers all 2000, so the streams are unchanged);
        the realistic one casts all of them, since depth edges need neighbours.
        """
        self.read = np.unique(np.asarray(beams, dtype=np.int64))
        self._read_mask = np.zeros(self.n_raw, dtype=bool)
        self._read_mask[self.read] = True

    def reset(self, rng: np.random.Generator) -> None:
        """Start a run: draw its calibration bias (when the config has one)."""
        self.bias = float(rng.normal(0.0, self.cfg.bias_std)) if self.cfg.bias_std else 0.0

    @property
    def ray_data(self) -> mujoco.MjData:
        """The ray scene's state: a run moves its people through ``mocap_pos``, then calls
        ``mj_kinematics`` on it."""
        return self._ray_data

    def origin(self, d: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        """World position (3,) in m and rotation matrix (3, 3) of the laser frame."""
        return d.site_xpos[self._site].copy(), d.site_xmat[self._site].reshape(3, 3).copy()

    def scan(self, d: mujoco.MjData, rng: np.random.Generator | None = None) -> np.ndarray:
        """Raw ranges (n_raw,) in m, with baseline noise on valid returns when ``rng`` is given.

        ``d`` is the robot model's data; its kinematics are refreshed first, since after
        ``mj_step`` the site pose is one step stale.
        """
        mujoco.mj_kinematics(self._m, d)
        pos, rot = self.origin(d)
        if self.realistic:
            return self._realistic_scan(pos, rot, rng)
        from fdd.sim.lidar_kernels import ideal_returns, packed_directions

        c, read = self.cfg, self.read
        packed_directions(self._local, read, rot, self._dirs.reshape(-1, 3))
        self._cast(pos, len(read))
        # One draw per raw beam, read or not, so the stream is every beam's
        noisy = rng is not None and c.noise_std > 0
        noise = rng.normal(0.0, c.noise_std, self.n_raw) if noisy else np.empty(0)
        r, self.code = ideal_returns(self._dist, read, self.n_raw, c.range_min, c.range_max,
                                     noise, c.r_inf)  # fmt: skip
        return r

    def _cast(self, pos: np.ndarray, n: int | None = None) -> None:
        """Cast the first ``n`` directions of ``_dirs`` (default: every beam's)."""
        n = self.n_raw if n is None else n
        mujoco.mj_multiRay(
            self._rays,
            self._ray_data,
            pos,
            self._dirs[: 3 * n],
            None,
            1,
            -1,
            self._geomid[:n],
            self._dist[:n],
            None,
            n,
            self.cfg.range_max,
        )

    def _realistic_scan(self, pos, rot, rng: np.random.Generator) -> np.ndarray:
        """The chain of docs/realism.md: jittered beams, return loss, mixed pixels, speckle,
        range-growing noise and bias, range limits, the body's sector, quantisation."""
        if rng is None:
            raise ValueError("the LiDAR's realism models draw from a generator: pass rng")
        c = self.cfg
        read = self.read
        from fdd.sim.lidar_kernels import directions

        # cos and sin of theta + d to first order: |d| ~ 1e-3 rad
        jitter = rng.normal(0.0, c.azimuth_std, len(read)) if c.azimuth_std else np.empty(0)
        dirs = self._dirs.reshape(-1, 3)
        directions(self._local, read, jitter, rot, dirs)
        self._cast(pos)
        r = np.where(self._geomid >= 0, self._dist, np.nan)
        geom = self._geomid
        if c.returns.enabled:
            rd = self._ray_data
            scene = (self._rays.geom_type, rd.geom_xpos, rd.geom_xmat.reshape(-1, 3, 3),
                     self._rays.geom_size)  # fmt: skip
            hit, p = lm.beam_returns(pos, dirs, self._dist, geom, read, scene, self._surfaces,
                                     c.returns.white_range, c.returns.softness)  # fmt: skip
            r[hit[rng.random(len(hit)) >= p]] = np.nan
        mp = c.mixed_pixels
        if mp.probability:
            edges = lm.depth_edges(r, geom, mp.min_step, cyclic=c.sensor is None)
            r = lm.mixed_pixels(r, edges, mp.width, mp.probability, mp.drop_share, rng,
                                self._read_mask, cyclic=c.sensor is None)  # fmt: skip
        out, self.code = lm.finish(
            r, read, self.n_raw, rng, speckle=c.speckle_probability, noise_std=c.noise_std,
            noise_per_m=c.noise_per_m, bias=self.bias, quantum=c.quantum,
            range_min=c.range_min, range_max=c.range_max, occluded=self._occluded,
            r_inf=c.r_inf,
        )  # fmt: skip
        return out

    def logged_scan(self, ranges: np.ndarray) -> np.ndarray:
        """The logged beams of a raw scan (n_logged,): r_inf where the laser has none."""
        out = ranges[self.logged]
        if self._outside is not None:
            out[self._outside] = self.cfg.r_inf
        return out

    def logged_codes(self) -> np.ndarray:
        """REP 117 codes of the last scan's logged beams: INVALID where the laser has none."""
        out = self.code[self.logged]
        if self._outside is not None:
            out[self._outside] = INVALID
        return out
