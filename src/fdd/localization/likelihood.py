"""The likelihood-field laser model of nav2_amcl, as a flat lookup table.

Each map cell stores ``pz^3`` for a beam ending there, with
``pz = z_hit * exp(-z^2 / (2 sigma_hit^2)) + z_rand / range_max`` and ``z`` the cell's distance
to the nearest occupied cell (capped). A particle's weight factor is ``1 + sum(pz^3)`` over its
beams (nav2's ad-hoc rule); beams at or beyond range_max are skipped.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from fdd.sim.occupancy import OccupancyGrid, distance_field


@dataclass(frozen=True, eq=False)
class LikelihoodField:
    """Per-cell ``pz^3`` of a beam endpoint, flat, plus two sentinels after the last cell.

    ``table[H*W]`` is an endpoint off the map (``z = max_dist``) and ``table[H*W + 1]`` a
    skipped beam (0), so one gather handles every case.
    """

    table: np.ndarray  # (H*W + 2,) float32
    origin: tuple[float, float]
    resolution: float
    shape: tuple[int, int]
    range_max: float  # m; beams at or beyond are skipped
    range_min: float  # m; beams at or below are treated as range_max (skipped)

    @property
    def off_map(self) -> int:
        return self.shape[0] * self.shape[1]

    @property
    def skipped(self) -> int:
        return self.off_map + 1

    @classmethod
    def build(
        cls,
        grid: OccupancyGrid,
        *,
        z_hit: float,
        z_rand: float,
        sigma_hit: float,
        max_dist: float,
        range_min: float,
        range_max: float,
    ) -> LikelihoodField:
        def pz(z):
            return z_hit * np.exp(-(z**2) / (2 * sigma_hit**2)) + z_rand / range_max

        z = distance_field(grid, max_dist).ravel()
        table = np.concatenate([pz(z) ** 3, [pz(max_dist) ** 3, 0.0]]).astype(np.float32)
        return cls(table, grid.origin, grid.resolution, grid.shape, range_max, range_min)

    def weight_factors(
        self,
        poses: np.ndarray,
        laser: tuple[float, float, float],
        ranges: np.ndarray,
        bearings: np.ndarray,
    ) -> np.ndarray:
        """``1 + sum(pz^3)`` per particle.

        Parameters
        ----------
        poses : (N, 3) float, particle poses (m, m, rad) of base_link in the map frame.
        laser : laser pose (m, m, rad) in base_link.
        ranges : (M,) float, m; the beams used.
        bearings : (M,) float, rad; their angles in the laser frame.
        """
        skip = (ranges >= self.range_max) | (ranges <= self.range_min) | ~np.isfinite(ranges)
        r = np.where(skip, 0.0, ranges)
        rc = (r * np.cos(bearings)).astype(np.float32)
        rs = (r * np.sin(bearings)).astype(np.float32)
        c, s = np.cos(poses[:, 2] + laser[2]), np.sin(poses[:, 2] + laser[2])
        cb, sb = np.cos(poses[:, 2]), np.sin(poses[:, 2])
        lx = poses[:, 0] + cb * laser[0] - sb * laser[1] - self.origin[0]
        ly = poses[:, 1] + sb * laser[0] + cb * laser[1] - self.origin[1]
        inv = 1.0 / self.resolution
        c32, s32 = c.astype(np.float32)[:, None], s.astype(np.float32)[:, None]
        col = np.floor(((lx.astype(np.float32)[:, None] + c32 * rc - s32 * rs) * inv))
        row = np.floor(((ly.astype(np.float32)[:, None] + s32 * rc + c32 * rs) * inv))
        h, w = self.shape
        inside = (row >= 0) & (row < h) & (col >= 0) & (col < w)
        idx = np.where(inside, row * w + col, self.off_map).astype(np.int64)
        idx[:, skip] = self.skipped
        return 1.0 + self.table[idx].sum(axis=1, dtype=np.float64)
