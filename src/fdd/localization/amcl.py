"""AMCL: a vectorised particle filter with nav2_amcl semantics and defaults.

The filter gets its motion model and laser model as parts (``motion.py``, ``likelihood.py``)
and knows nothing of MuJoCo. Per scan it is given the odom -> base_link pose the robot
publishes (possibly faulty) and the scan (possibly faulty); it updates only when odometry
moved past ``update_min_d`` / ``update_min_a`` on any axis, as nav2 does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from fdd.config.sim import AmclConfig
from fdd.localization.likelihood import LikelihoodField
from fdd.localization.motion import MOTION_MODELS, DiffMotionModel
from fdd.localization.resample import SetStats, kld_resample, set_stats
from fdd.se2 import compose, inverse, wrap_angle
from fdd.sim.occupancy import OccupancyGrid


@dataclass(frozen=True)
class AmclEstimate:
    """The filter's published state after one scan (held between updates, as ROS topics are)."""

    pose: np.ndarray  # (3,) amcl_pose in the map frame: mean of the heaviest cluster
    map_odom: np.ndarray  # (3,) map -> odom transform
    stats: SetStats  # whole-set covariance and particle statistics
    particle_count: int
    n_eff: float
    updated: bool  # the filter ran on this scan
    uniform_resets: int  # updates whose weights summed to zero and were reset (cumulative)

    @property
    def cov_trace(self) -> float:
        return self.stats.cov_xx + self.stats.cov_yy + self.stats.cov_yaw


def beam_subset(n_beams: int, max_beams: int) -> np.ndarray:
    """nav2's beam subsampling: every ``(n - 1) // (max_beams - 1)``-th beam from the first."""
    step = max(1, (n_beams - 1) // (max_beams - 1))
    return np.arange(0, n_beams, step)


class Amcl:
    """Monte Carlo localisation on an occupancy grid.

    Parameters
    ----------
    cfg : the ``amcl`` section of the sim config.
    grid : the map; its free cells are where injected random particles land.
    field : the likelihood field of that map.
    laser_pose : (x m, y m, yaw rad) of the laser in base_link.
    beam_angles : (n_beams,) rad, angles of the scan's beams in the laser frame.
    rng : the filter's own random stream.
    """

    def __init__(
        self,
        cfg: AmclConfig,
        grid: OccupancyGrid,
        field: LikelihoodField,
        laser_pose,
        beam_angles: np.ndarray,
        rng: np.random.Generator,
    ):
        self.cfg = cfg
        self.motion: DiffMotionModel = MOTION_MODELS[cfg.motion_model](cfg.alphas)
        self.field = field
        self.laser = tuple(float(v) for v in laser_pose)
        self.beams = beam_subset(len(beam_angles), cfg.max_beams)
        self.bearings = np.asarray(beam_angles)[self.beams]
        self.rng = rng
        free = np.argwhere(~grid.occupied)
        self._free_xy = grid.cell_to_world(free)
        self.particles = np.empty((0, 3))
        self.weights = np.empty(0)
        self._odom_at_update: np.ndarray | None = None
        self._updates = 0
        self._w_slow = self._w_fast = 0.0
        self._n_eff = 0.0
        self._resets = 0
        self.estimate: AmclEstimate | None = None

    @classmethod
    def for_map(
        cls,
        cfg: AmclConfig,
        grid: OccupancyGrid,
        laser_pose,
        beam_angles: np.ndarray,
        scan_range_min: float,
        scan_range_max: float,
        rng: np.random.Generator,
    ) -> Amcl:
        """Build the likelihood field from the map and the scan's range limits, nav2-style."""
        range_max = scan_range_max
        if cfg.laser_max_range > 0:
            range_max = min(range_max, cfg.laser_max_range)
        range_min = cfg.laser_min_range if cfg.laser_min_range > 0 else scan_range_min
        field = LikelihoodField.build(
            grid,
            z_hit=cfg.z_hit,
            z_rand=cfg.z_rand,
            sigma_hit=cfg.sigma_hit,
            max_dist=cfg.laser_likelihood_max_dist,
            range_min=range_min,
            range_max=range_max,
        )
        return cls(cfg, grid, field, laser_pose, beam_angles, rng)

    def initialize(self, pose, cov=None) -> AmclEstimate:
        """Draw ``max_particles`` around ``pose`` (map frame) with diagonal covariance ``cov``."""
        cov = np.asarray(self.cfg.initial_cov if cov is None else cov, dtype=float)
        n = self.cfg.max_particles
        self.particles = np.asarray(pose, dtype=float) + self.rng.normal(size=(n, 3)) * np.sqrt(cov)
        self.weights = np.full(n, 1.0 / n)
        self._odom_at_update = None
        self._updates = 0
        self._w_slow = self._w_fast = 0.0
        self._n_eff = float(n)
        stats = set_stats(self.particles, self.weights, self.cfg.kld_bin)
        self.estimate = AmclEstimate(
            pose=stats.best_pose,
            map_odom=np.asarray(pose, dtype=float),
            stats=stats,
            particle_count=n,
            n_eff=self._n_eff,
            updated=False,
            uniform_resets=self._resets,
        )
        return self.estimate

    def map_pose(self, odom_pose) -> np.ndarray:
        """The robot's map-frame pose: map -> odom composed with odom -> base_link."""
        if self.estimate is None:
            raise RuntimeError("Amcl.map_pose called before initialize")
        return compose(self.estimate.map_odom, odom_pose)

    def _moved(self, odom_pose) -> bool:
        d = np.asarray(odom_pose) - self._odom_at_update
        return (
            abs(d[0]) > self.cfg.update_min_d
            or abs(d[1]) > self.cfg.update_min_d
            or abs(float(wrap_angle(d[2]))) > self.cfg.update_min_a
        )

    def update(self, odom_pose, ranges: np.ndarray) -> AmclEstimate:
        """Process one scan (raw beams, m) taken at odometry pose ``odom_pose`` (odom frame)."""
        if self.estimate is None:
            raise RuntimeError("Amcl.update called before initialize")
        odom_pose = np.asarray(odom_pose, dtype=float)
        first = self._odom_at_update is None
        if not first and not self._moved(odom_pose):
            if self.estimate.updated:  # the same estimate, held; frozen, so shared until then
                self.estimate = replace(self.estimate, updated=False)
            return self.estimate
        if not first:
            self.particles = self.motion.sample(
                self.particles, self._odom_at_update, odom_pose, self.rng
            )
        self._sensor_update(np.asarray(ranges)[self.beams])
        self._odom_at_update = odom_pose
        self._updates += 1
        if self._updates % self.cfg.resample_interval == 0:
            self._resample()
            stats = set_stats(self.particles, self.weights, self.cfg.kld_bin)
            pose = stats.best_pose
            map_odom = compose(pose, inverse(odom_pose))
        else:
            stats = self.estimate.stats
            pose, map_odom = self.estimate.pose, self.estimate.map_odom
        self.estimate = AmclEstimate(
            pose=pose,
            map_odom=map_odom,
            stats=stats,
            particle_count=len(self.particles),
            n_eff=self._n_eff,
            updated=True,
            uniform_resets=self._resets,
        )
        return self.estimate

    def _sensor_update(self, ranges: np.ndarray) -> None:
        """Weights times the laser factor, taken in log space; w_slow / w_fast; n_eff."""
        factors = self.field.weight_factors(self.particles, self.laser, ranges, self.bearings)
        log_w = np.log(self.weights) + np.log(factors)
        top = float(log_w.max())
        if not math.isfinite(top):
            self._uniform_reset()
            return
        scaled = np.exp(log_w - top)
        total = float(scaled.sum())
        self.weights = scaled / total
        w_avg = math.exp(top) * total / len(self.weights)
        a_slow, a_fast = self.cfg.recovery_alpha_slow, self.cfg.recovery_alpha_fast
        self._w_slow = _smooth(self._w_slow, w_avg, a_slow)
        self._w_fast = _smooth(self._w_fast, w_avg, a_fast)
        self._n_eff = float(1.0 / np.sum(self.weights**2))

    def _uniform_reset(self) -> None:
        self.weights = np.full(len(self.particles), 1.0 / len(self.particles))
        self._n_eff = float(len(self.particles))
        self._resets += 1

    def _random_poses(self, n: int) -> np.ndarray:
        cells = self._free_xy[self.rng.integers(0, len(self._free_xy), n)]
        yaw = self.rng.uniform(-math.pi, math.pi, n)
        return np.column_stack([cells, yaw])

    def _resample(self) -> None:
        w_diff = 0.0
        if self._w_slow > 0.0:
            w_diff = max(0.0, 1.0 - self._w_fast / self._w_slow)
        cfg = self.cfg
        self.particles = kld_resample(
            self.particles,
            self.weights,
            self.rng,
            bins=cfg.kld_bin,
            pf_err=cfg.pf_err,
            pf_z=cfg.pf_z,
            n_min=cfg.min_particles,
            n_max=cfg.max_particles,
            w_diff=w_diff,
            random_poses=self._random_poses,
        )
        self.weights = np.full(len(self.particles), 1.0 / len(self.particles))
        if w_diff > 0.0:
            self._w_slow = self._w_fast = 0.0


def _smooth(previous: float, value: float, alpha: float) -> float:
    """pf.c's running average of the mean weight, seeded with the first value."""
    return value if previous == 0.0 else previous + alpha * (value - previous)
