"""The room as plain 2D geometry: walls and obstacles that both MuJoCo and the grid are built from.

One description feeds the MjSpec (world.py) and the occupancy grid (occupancy.py), so the map
that AMCL and the planner use can never disagree with what the LiDAR sees.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fdd.config.sim import BoxObstacle, CylinderObstacle, RoomConfig
from fdd.errors import ConfigError

_TOUCH_TOL = 1e-9  # m; squares that only touch a shape are not occupied


@dataclass(frozen=True)
class Box:
    """A yawed box: centre (m), half extents (m), yaw (rad) and height (m)."""

    center: tuple[float, float]
    half: tuple[float, float]
    yaw: float
    height: float

    @property
    def bounding_radius(self) -> float:
        return float(np.hypot(*self.half))

    def overlaps_squares(self, centers: np.ndarray, half_side: float) -> np.ndarray:
        """Whether axis-aligned squares intersect the box (separating axis test).

        Parameters
        ----------
        centers : (N, 2) float array, m
        half_side : float, m
        """
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        rel = np.asarray(centers, dtype=float) - self.center
        hx, hy = self.half
        # World axes: the box's projected half extent against the square's.
        ext_x = abs(c) * hx + abs(s) * hy
        ext_y = abs(s) * hx + abs(c) * hy
        sep = (np.abs(rel[:, 0]) - (half_side + ext_x) > -_TOUCH_TOL) | (
            np.abs(rel[:, 1]) - (half_side + ext_y) > -_TOUCH_TOL
        )
        # Box axes: the square projects to half_side * (|c| + |s|) on either.
        sq = half_side * (abs(c) + abs(s))
        u = rel[:, 0] * c + rel[:, 1] * s
        v = -rel[:, 0] * s + rel[:, 1] * c
        sep |= (np.abs(u) - (hx + sq) > -_TOUCH_TOL) | (np.abs(v) - (hy + sq) > -_TOUCH_TOL)
        return ~sep

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Whether points (N, 2) in m lie strictly inside the box footprint."""
        return self.overlaps_squares(points, 0.0)


@dataclass(frozen=True)
class Cylinder:
    """An upright cylinder: centre (m), radius (m) and height (m)."""

    center: tuple[float, float]
    radius: float
    height: float

    @property
    def bounding_radius(self) -> float:
        return self.radius

    def overlaps_squares(self, centers: np.ndarray, half_side: float) -> np.ndarray:
        """Whether axis-aligned squares (centres (N, 2) m, half side m) intersect the disc."""
        centers = np.asarray(centers, dtype=float)
        nearest = np.clip(self.center, centers - half_side, centers + half_side)
        gap = np.hypot(*(nearest - self.center).T) - self.radius
        return gap < -_TOUCH_TOL

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Whether points (N, 2) in m lie strictly inside the disc."""
        return self.overlaps_squares(points, 0.0)


Shape = Box | Cylinder


@dataclass(frozen=True)
class RoomLayout:
    """Walls and obstacles of one room, and the robot's start pose (x m, y m, yaw rad)."""

    walls: tuple[Box, ...]
    obstacles: tuple[Shape, ...]
    start_pose: tuple[float, float, float]
    bounds: tuple[float, float, float, float]  # xmin, ymin, xmax, ymax of the outer wall faces

    @property
    def shapes(self) -> tuple[Shape, ...]:
        return self.walls + self.obstacles


def _walls(cfg: RoomConfig) -> tuple[Box, ...]:
    sx, sy = cfg.size
    t, h = cfg.wall_thickness, cfg.wall_height
    # Long walls along x cover the corners; short walls along y fit between them.
    return (
        Box((0.0, sy / 2 + t / 2), (sx / 2 + t, t / 2), 0.0, h),
        Box((0.0, -sy / 2 - t / 2), (sx / 2 + t, t / 2), 0.0, h),
        Box((sx / 2 + t / 2, 0.0), (t / 2, sy / 2), 0.0, h),
        Box((-sx / 2 - t / 2, 0.0), (t / 2, sy / 2), 0.0, h),
    )


def _obstacle(spec: BoxObstacle | CylinderObstacle, pos, yaw: float, height: float) -> Shape:
    if isinstance(spec, BoxObstacle):
        return Box(
            (float(pos[0]), float(pos[1])), (spec.size[0] / 2, spec.size[1] / 2), yaw, height
        )
    return Cylinder((float(pos[0]), float(pos[1])), spec.radius, height)


def _random_obstacles(cfg: RoomConfig, rng: np.random.Generator) -> tuple[Shape, ...]:
    """Draw obstacle poses; bounding circles keep every gap at least the configured clearance."""
    rl = cfg.random_layout
    start = np.asarray(cfg.start_pose[:2])
    placed: list[Shape] = []
    for spec in cfg.obstacles:
        template = _obstacle(spec, (0.0, 0.0), 0.0, cfg.obstacle_height)
        radius = template.bounding_radius
        limit = np.asarray(cfg.size) / 2 - radius - rl.clearance
        if np.any(limit <= 0):
            raise ConfigError(
                f"room.random_layout.clearance: an obstacle of radius {radius:.2f} m with "
                f"clearance {rl.clearance} m does not fit in a {cfg.size} m room"
            )
        for _ in range(rl.max_tries):
            pos = rng.uniform(-limit, limit)
            yaw = float(rng.uniform(0.0, np.pi))
            if np.hypot(*(pos - start)) < radius + rl.start_clearance:
                continue
            if all(
                np.hypot(*(pos - other.center)) >= radius + other.bounding_radius + rl.clearance
                for other in placed
            ):
                placed.append(_obstacle(spec, pos, yaw, cfg.obstacle_height))
                break
        else:
            raise ConfigError(
                f"room.random_layout: could not place obstacle {len(placed) + 1} in "
                f"{rl.max_tries} tries; lower clearance or start_clearance"
            )
    return tuple(placed)


def make_layout(cfg: RoomConfig, layout_seed: int | None = None) -> RoomLayout:
    """The default layout, or with a seed one whose obstacle poses are drawn from it."""
    seed = cfg.layout_seed if layout_seed is None else layout_seed
    if seed is None:
        obstacles = tuple(
            _obstacle(o, o.pos, getattr(o, "yaw", 0.0), cfg.obstacle_height) for o in cfg.obstacles
        )
    else:
        obstacles = _random_obstacles(cfg, np.random.default_rng(seed))
    sx, sy, t = cfg.size[0], cfg.size[1], cfg.wall_thickness
    bounds = (-sx / 2 - t, -sy / 2 - t, sx / 2 + t, sy / 2 + t)
    layout = RoomLayout(_walls(cfg), obstacles, tuple(cfg.start_pose), bounds)
    if any(o.contains(np.asarray([cfg.start_pose[:2]]))[0] for o in layout.shapes):
        raise ConfigError(f"room.start_pose: {cfg.start_pose} lies inside an obstacle")
    return layout
