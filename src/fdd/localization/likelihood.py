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
    """Per-cell ``pz^3`` of a beam endpoint in a flat table with an off-map border.

    The table is the map padded by one cell of off-map sentinels (scored as
    ``z = max_dist``, as nav2 scores endpoints off the map); endpoints are clipped into the
    padded map, so every endpoint outside the map lands on a sentinel and one gather scores
    every beam without a bounds mask.
    """

    table: np.ndarray  # ((H + 2) * (W + 2),) float32, row-major, padded by one cell
    origin: tuple[float, float]  # m, world position of the map's cell (0, 0) lower-left corner
    resolution: float
    shape: tuple[int, int]  # (H, W) of the map, without the border
    range_max: float  # m; beams at or beyond are skipped
    range_min: float  # m; beams at or below are treated as range_max (skipped)

    @property
    def off_map(self) -> float:
        """The score of an endpoint off the map."""
        return float(self.table[0])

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

        z = np.pad(distance_field(grid, max_dist), 1, constant_values=max_dist)
        table = (pz(z) ** 3).astype(np.float32).ravel()
        return cls(table, grid.origin, grid.resolution, grid.shape, range_max, range_min)

    def cell_value(self, row: int, col: int) -> float:
        """The table entry of map cell (row, col)."""
        return float(self.table[(row + 1) * (self.shape[1] + 2) + col + 1])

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
        use = (ranges < self.range_max) & (ranges > self.range_min) & np.isfinite(ranges)
        r, b = ranges[use], bearings[use]
        if len(r) == 0:
            return np.ones(len(poses))
        from fdd.localization.kernels import field_factors

        rc = (r * np.cos(b)).astype(np.float32)
        rs = (r * np.sin(b)).astype(np.float32)
        yaw = poses[:, 2]
        cb, sb = np.cos(yaw), np.sin(yaw)
        inv = 1.0 / self.resolution
        # Laser origins in padded-cell units (+1 for the border); the kernel places each
        # beam's endpoint (truncation is floor: both coordinates are >= 0 after the clip).
        lx = (poses[:, 0] + cb * laser[0] - sb * laser[1] - self.origin[0]) * inv + 1.0
        ly = (poses[:, 1] + sb * laser[0] + cb * laser[1] - self.origin[1]) * inv + 1.0
        c = (np.cos(yaw + laser[2]) * inv).astype(np.float32)
        s = (np.sin(yaw + laser[2]) * inv).astype(np.float32)
        return field_factors(lx.astype(np.float32), ly.astype(np.float32), c, s, rc, rs,
                             self.table, *self.shape)  # fmt: skip
