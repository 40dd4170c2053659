"""The inflated costmap (nav2 semantics) and the planner's cost per cell."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fdd.config.sim import NavigationConfig
from fdd.sim.occupancy import OccupancyGrid, distance_field

LETHAL = 254  # an occupied cell
INSCRIBED = 253  # free, but closer to an obstacle than the robot radius
MAX_INFLATED = 252


@dataclass(frozen=True, eq=False)
class Costmap:
    grid: OccupancyGrid
    distance: np.ndarray  # (H, W) m to the nearest occupied cell centre
    cost: np.ndarray  # (H, W) uint8: 0 free ... 252 inflated, 253 inscribed, 254 lethal

    @property
    def blocked(self) -> np.ndarray:
        """Cells the robot's centre must not enter (inscribed or lethal)."""
        return self.cost >= INSCRIBED


def inflate(grid: OccupancyGrid, cfg: NavigationConfig) -> Costmap:
    """nav2 inflation: 252 exp(-k (d - r_robot)) from the robot radius to the inflation radius."""
    d = distance_field(grid)
    decay = MAX_INFLATED * np.exp(-cfg.cost_scaling_factor * (d - cfg.robot_radius))
    cost = np.where(d <= cfg.inflation_radius, decay, 0.0)
    cost = np.where(d < cfg.robot_radius, INSCRIBED, np.minimum(cost, MAX_INFLATED))
    cost = np.where(grid.occupied, LETHAL, cost)
    return Costmap(grid, d, np.round(cost).astype(np.uint8))
