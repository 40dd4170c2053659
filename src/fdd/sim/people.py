"""People walking through the room: seen by the LiDAR, absent from the map.

Each walker goes in a straight line at its own speed to a destination on the free floor
whose segment is clear of the mapped walls and obstacles, stands there a while, and picks
another. People step aside for robots: a walker with the robot within ``keep_away``
ahead of it turns to a destination away from it (an assumption: pedestrians yield to a slow
robot, and a robot stopped by its collision monitor must not wait for them forever). They live in
the LiDAR's ray scene only (mocap bodies), so they never push the robot.
"""

from __future__ import annotations

import mujoco
import numpy as np

from fdd.config.sim import PeopleConfig
from fdd.portable import dot_rows
from fdd.sim.occupancy import OccupancyGrid, distance_field
from fdd.sim.world import PARKED

_TRIES = 200  # destinations drawn before a walker stays where it is


class Walkers:
    """The people of one run; ``step`` moves them and writes their poses into the ray scene."""

    def __init__(self, cfg: PeopleConfig, grid: OccupancyGrid, ray_model: mujoco.MjModel,
                 rng: np.random.Generator, avoid: np.ndarray):  # fmt: skip
        self.cfg = cfg
        self._rng = rng
        self._grid = grid
        self._ray_model = ray_model
        self._clear = distance_field(grid) >= cfg.radius + grid.resolution
        self._free = grid.cell_to_world(np.argwhere(self._clear))
        self._body = np.array([ray_model.body(f"person_{i}").mocapid[0]
                               for i in range(cfg.count[1])])  # fmt: skip
        n = int(rng.integers(cfg.count[0], cfg.count[1] + 1))
        far = self._free[np.hypot(*(self._free - avoid).T) > 1.5]
        self.pos = far[rng.integers(len(far), size=n)] if n and len(far) else np.zeros((0, 2))
        self.speed = rng.uniform(*cfg.speed, size=len(self.pos))
        self.goal = np.array([self._destination(p) for p in self.pos]).reshape(-1, 2)
        self.wait = np.zeros(len(self.pos))

    @property
    def count(self) -> int:
        return len(self.pos)

    def _destination(self, start: np.ndarray, away: np.ndarray | None = None) -> np.ndarray:
        """A free point reachable in a straight line from ``start`` (or ``start`` itself),
        in a direction with no component along ``away`` when given."""
        for _ in range(_TRIES):
            goal = self._free[self._rng.integers(len(self._free))]
            if away is not None and dot_rows((goal - start)[None], away[None])[0] > 0:
                continue
            line = start + np.linspace(0.0, 1.0, 50)[:, None] * (goal - start)
            rc = self._grid.world_to_cell(line)
            if self._clear[rc[:, 0], rc[:, 1]].all():
                return goal
        return start

    def step(self, dt: float, robot_xy: np.ndarray, ray_data: mujoco.MjData) -> None:
        """Advance ``dt`` s with the robot at ``robot_xy`` (m, world); update the ray scene."""
        to_goal = self.goal - self.pos
        dist = np.hypot(*to_goal.T)
        heading = to_goal / np.maximum(dist, 1e-9)[:, None]
        rel = robot_xy - self.pos
        ahead = (np.hypot(*rel.T) < self.cfg.keep_away) & (dot_rows(rel, heading) > 0)
        moving = (self.wait <= 0) & ~ahead
        stride = np.minimum(self.speed * dt, dist)
        self.pos = self.pos + np.where(moving[:, None], heading * stride[:, None], 0.0)
        self.wait = np.maximum(self.wait - dt, 0.0)
        for i in np.flatnonzero(moving & (dist <= self.speed * dt)):
            self.goal[i] = self._destination(self.pos[i])
            self.wait[i] = self._rng.uniform(*self.cfg.pause)
        for i in np.flatnonzero(ahead):  # step aside: a new way that leads away from the robot
            self.goal[i] = self._destination(self.pos[i], away=rel[i])
        ray_data.mocap_pos[self._body] = PARKED
        ray_data.mocap_pos[self._body[: self.count], :2] = self.pos
        ray_data.mocap_pos[self._body[: self.count], 2] = 0.0
        mujoco.mj_kinematics(self._ray_model, ray_data)
