"""Global planning as a cost-to-goal field: one Dijkstra per goal, then any path is a lookup.

The map is static, so the optimal 8-connected path from every cell to the goal is computed
once (scipy's compiled Dijkstra) and each 1 Hz replan only follows a next-cell pointer from
the robot's cell. Inscribed cells are traversable only at a cost above any path that avoids
them, so a robot believed inside one still gets out, while no plan from free space enters one.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from fdd.config.sim import NavigationConfig
from fdd.navigation.costmap import INSCRIBED, LETHAL, Costmap

_NEIGHBOURS = [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)]


class Planner:
    """Builds the grid graph of a costmap once; ``field(goal)`` gives a cost-to-goal field."""

    def __init__(self, costmap: Costmap, cfg: NavigationConfig):
        self.costmap = costmap
        h, w = costmap.cost.shape
        cell_cost = cfg.neutral_cost + cfg.cost_factor * costmap.cost.astype(float)
        free_max = cfg.neutral_cost + cfg.cost_factor * (INSCRIBED - 1)
        # Dearer than the longest possible path through free cells.
        cell_cost[costmap.cost == INSCRIBED] = free_max * h * w * math.sqrt(2)
        passable = costmap.cost < LETHAL
        rows, cols, weights = [], [], []
        index = np.arange(h * w).reshape(h, w)
        for dr, dc in _NEIGHBOURS:
            a = index[max(0, -dr) : h - max(0, dr), max(0, -dc) : w - max(0, dc)]
            b = index[max(0, dr) : h + min(0, dr), max(0, dc) : w + min(0, dc)]
            ok = passable.ravel()[a] & passable.ravel()[b]
            length = costmap.grid.resolution * math.hypot(dr, dc)
            cost = length * (cell_cost.ravel()[a] + cell_cost.ravel()[b]) / 2
            rows.append(a[ok])
            cols.append(b[ok])
            weights.append(cost[ok])
        self._graph = coo_matrix(
            (np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))),
            shape=(h * w, h * w),
        ).tocsr()

    def field(self, goal_xy) -> CostToGoal:
        grid = self.costmap.grid
        goal = grid.world_to_cell(np.asarray(goal_xy, dtype=float))
        if not grid.in_bounds(goal) or self.costmap.cost[goal[0], goal[1]] >= INSCRIBED:
            raise ValueError(f"goal {tuple(goal_xy)} is not in free space")
        goal_index = int(goal[0] * grid.shape[1] + goal[1])
        dist, predecessors = dijkstra(
            self._graph, directed=True, indices=goal_index, return_predecessors=True
        )
        return CostToGoal(self.costmap, np.asarray(goal_xy, dtype=float), dist, predecessors)


class CostToGoal:
    """Optimal paths to one goal from every reachable cell."""

    def __init__(self, costmap: Costmap, goal_xy, dist, predecessors):
        self.costmap = costmap
        self.goal = goal_xy
        self.dist = dist  # (H*W,) cost to the goal, inf where unreachable
        # The graph is symmetric, so a cell's predecessor on the way from the goal is its next
        # cell on the way to the goal.
        self._next = predecessors

    def reachable(self, xy) -> bool:
        idx = self._index(xy)
        return idx is not None and math.isfinite(self.dist[idx])

    def _index(self, xy) -> int | None:
        grid = self.costmap.grid
        rc = grid.world_to_cell(np.asarray(xy, dtype=float))
        if not grid.in_bounds(rc):
            return None
        return int(rc[0] * grid.shape[1] + rc[1])

    def path(self, start_xy) -> np.ndarray | None:
        """Cell centres (K, 2) in m from the start's cell to the goal, or None if unreachable."""
        idx = self._index(start_xy)
        if idx is None or not math.isfinite(self.dist[idx]):
            return None
        cells = [idx]
        while self._next[idx] >= 0:
            idx = int(self._next[idx])
            cells.append(idx)
        grid = self.costmap.grid
        rc = np.column_stack(np.divmod(np.asarray(cells), grid.shape[1]))
        return grid.cell_to_world(rc)
