"""An analytic 2D ray caster, written independently of MuJoCo, to check the LiDAR against."""

from __future__ import annotations

import numpy as np


def cast_box(origin, dirs, center, half, yaw) -> np.ndarray:
    """Distance along unit rays (N, 2) from ``origin`` to a yawed box; inf on a miss."""
    c, s = np.cos(yaw), np.sin(yaw)
    rot = np.array([[c, s], [-s, c]])  # world -> box frame
    o = rot @ (np.asarray(origin) - center)
    d = dirs @ rot.T
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (-np.asarray(half) - o) / d
        t2 = (np.asarray(half) - o) / d
    # A ray parallel to a slab misses unless its origin lies between the slab's faces.
    parallel = d == 0
    inside = np.abs(o) <= half
    lo = np.where(parallel, np.where(inside, -np.inf, np.inf), np.minimum(t1, t2))
    hi = np.where(parallel, np.where(inside, np.inf, -np.inf), np.maximum(t1, t2))
    t_near = lo.max(axis=1)
    t_far = hi.min(axis=1)
    hit = (t_near <= t_far) & (t_near > 0)
    return np.where(hit, t_near, np.inf)


def cast_circle(origin, dirs, center, radius) -> np.ndarray:
    """Distance along unit rays (N, 2) from ``origin`` (outside) to a circle; inf on a miss."""
    f = np.asarray(origin) - center
    b = dirs @ f
    disc = b * b - (f @ f - radius * radius)
    with np.errstate(invalid="ignore"):
        t = -b - np.sqrt(disc)
    return np.where((disc >= 0) & (t > 0), t, np.inf)


def cast_scene(origin, dirs, boxes, circles) -> np.ndarray:
    """Nearest hit (N,) over boxes [(center, half, yaw)] and circles [(center, radius)]."""
    dist = np.full(len(dirs), np.inf)
    for center, half, yaw in boxes:
        dist = np.minimum(dist, cast_box(origin, dirs, center, half, yaw))
    for center, radius in circles:
        dist = np.minimum(dist, cast_circle(origin, dirs, center, radius))
    return dist


ROOM = (6.0, 8.0)  # m, an axis-aligned room [0, W] x [0, H]
ROOM_BOXES = [((2.0, 5.5), (0.4, 0.3), 0.3), ((4.5, 2.0), (0.3, 0.5), 0.0)]
ROOM_CIRCLES = [((1.5, 2.0), 0.3)]


def inside_room(origin, dirs) -> np.ndarray:
    """Distance from inside ``ROOM`` to its walls along unit rays (N, 2)."""
    with np.errstate(divide="ignore"):
        t = np.where(dirs > 0, (np.array(ROOM) - origin) / dirs, -np.asarray(origin) / dirs)
    return np.where(dirs == 0, np.inf, t).min(axis=1)


def room_scan(pose, angles, range_max) -> np.ndarray:
    """The ranges of a laser at ``pose`` (x, y, yaw) in ``ROOM`` with its obstacles, capped at
    ``range_max`` (no return)."""
    a = np.asarray(angles) + pose[2]
    dirs = np.stack([np.cos(a), np.sin(a)], axis=1)
    hit = cast_scene(pose[:2], dirs, ROOM_BOXES, ROOM_CIRCLES)
    r = np.minimum(inside_room(pose[:2], dirs), hit)
    return np.where(r < range_max, r, range_max)
