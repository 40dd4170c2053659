"""What a real RPLIDAR A1M8 does to a perfect ray cast: pure functions on one scan.

``sim/lidar.py`` casts the rays and chains these; each is the model of one effect, stated
with its source in docs/realism.md and its parameters in ``configs/profiles/stretch.yaml``.
Every function takes the cast's ranges (N,) in m (NaN where a ray hit nothing) and returns
a new array or a mask; draws come from the generator passed in, in a fixed order, so a run
is a function of its seed.
"""

from __future__ import annotations

import mujoco
import numpy as np

from fdd.portable import dot_rows

BOX = int(mujoco.mjtGeom.mjGEOM_BOX)
CYLINDER = int(mujoco.mjtGeom.mjGEOM_CYLINDER)


def range_sigma(ranges: np.ndarray, noise_std: float, noise_per_m: float) -> np.ndarray:
    """Range noise (m) growing linearly with range: sigma = sigma_0 + k r.

    Triangulation error grows with range; Slamtec bounds the A1M8's resolution by 1 % of the
    distance, and a linear law is that bound's shape (docs/realism.md).
    """
    return noise_std + noise_per_m * np.nan_to_num(ranges, nan=0.0)


def quantise(ranges: np.ndarray, quantum: float) -> np.ndarray:
    """Ranges rounded to multiples of ``quantum`` (the driver reports quarter millimetres)."""
    return np.round(ranges / quantum) * quantum


def surface_normals(
    points: np.ndarray, geom: np.ndarray, kind: np.ndarray, pos: np.ndarray,
    rot: np.ndarray, size: np.ndarray,
) -> np.ndarray:  # fmt: skip
    """Unit outward normals (N, 2) in the floor plane at hit ``points`` (N, 2+) of ``geom`` (N,).

    ``kind``, ``pos`` (G, 3), ``rot`` (G, 3, 3) and ``size`` (G, 3) describe every geom; every
    geom of a room stands upright (vertical wall planes, boxes yawed about z, upright
    cylinders), so the floor plane holds every normal: a plane's is its z axis, a cylinder's
    is radial, a box's is the axis of the face the point is nearest to (the larger of
    |p_x| / half_x and |p_y| / half_y in the box's frame).
    """
    k = kind[geom]
    normals = rot[geom, :2, 2].copy()  # planes (walls, most beams): the z axis
    rel = points[:, :2] - pos[geom, :2]
    cyl = k == CYLINDER
    radial = rel[cyl]
    normals[cyl] = radial / np.maximum(np.hypot(radial[:, 0], radial[:, 1]), 1e-12)[:, None]
    box = np.flatnonzero(k == BOX)
    g = geom[box]
    ux, uy = rot[g, :2, 0], rot[g, :2, 1]  # the box's x and y axes in the world
    lx = dot_rows(rel[box], ux)
    ly = dot_rows(rel[box], uy)
    on_x = np.abs(lx) / size[g, 0] >= np.abs(ly) / size[g, 1]
    normals[box] = np.where(on_x[:, None], np.sign(lx)[:, None] * ux, np.sign(ly)[:, None] * uy)
    return normals


def return_probability(
    ranges: np.ndarray, cos_incidence: np.ndarray, surfaces: np.ndarray,
    white_range: float, softness: float,
) -> np.ndarray:  # fmt: skip
    """Chance that a beam returns, from the power its surface sends back.

    Received power ~ S / r^2 with S = rho cos(a) + s exp(-(a / w)^2): a Lambertian share of
    albedo rho and a specular lobe of peak s and width w (rad) about normal incidence
    (``surfaces`` (N, 3) = rho, s, w per beam). Detection is a logistic edge in log power,
    centred where a perfect white target at normal incidence sits at ``white_range``:
    p = 1 / (1 + (P_50 / P)^(1 / softness)). Dark surfaces lose their far returns, shiny ones
    return only near normal incidence, and every surface fails at grazing angles.
    """
    angle = np.arccos(np.clip(cos_incidence, 0.0, 1.0))
    rho, spec, lobe = surfaces.T
    strength = rho * cos_incidence + spec * np.exp(-((angle / lobe) ** 2))
    ratio = strength * white_range**2 / np.maximum(ranges, 1e-6) ** 2
    return 1.0 / (1.0 + np.maximum(ratio, 1e-300) ** (-1.0 / softness))


def depth_edges(ranges: np.ndarray, geom: np.ndarray, min_step: float) -> np.ndarray:
    """Indices ``i`` where beams i and i+1 (cyclically) see two surfaces a depth step apart."""
    nxt = np.concatenate([ranges[1:], ranges[:1]])
    seen, seen_next = np.isfinite(ranges), np.isfinite(nxt)
    step = np.abs(np.where(seen & seen_next, nxt - ranges, 0.0))
    other = geom != np.concatenate([geom[1:], geom[:1]])
    return np.flatnonzero(other & ((step > min_step) | (seen ^ seen_next)))


def mixed_pixels(
    ranges: np.ndarray, edges: np.ndarray, width: int, probability: float,
    drop_share: float, rng: np.random.Generator, read: np.ndarray | None = None,
) -> np.ndarray:  # fmt: skip
    """Beams within ``width`` of a depth edge, each with ``probability``, return a range
    between the two surfaces (uniform) or, for ``drop_share`` of them, nothing (NaN).

    A beam's footprint that straddles an edge mixes the two returns: the points a shadows
    filter exists to remove. ``read`` (a mask) limits the model to the beams that are read.
    """
    n = len(ranges)
    offsets = np.arange(width)
    near = np.concatenate([(edges[:, None] - offsets) % n, (edges[:, None] + 1 + offsets) % n])
    across = np.concatenate([np.repeat(ranges[(edges + 1) % n, None], width, axis=1),
                             np.repeat(ranges[edges, None], width, axis=1)])  # fmt: skip
    near, across = near.ravel(), across.ravel()
    if read is not None:
        keep = read[near]
        near, across = near[keep], across[keep]
    pick, drop, mix = rng.random((3, len(near)))
    hit = pick < probability
    near, across, drop, mix = near[hit], across[hit], drop[hit], mix[hit]
    own = ranges[near]
    blended = own + mix * (across - own)
    blended = np.where(np.isfinite(blended), blended, own)
    out = ranges.copy()
    out[near] = np.where(drop < drop_share, np.nan, blended)
    return out


def speckle(
    ranges: np.ndarray, probability: float, range_min: float, rng: np.random.Generator
) -> np.ndarray:
    """Isolated outliers: each beam with ``probability`` returns short of its surface, at a
    uniform range between ``range_min`` and its own (dust, a stray reflection)."""
    n = len(ranges)
    pick, where = rng.random(n), rng.random(n)
    out = ranges.copy()
    hit = (pick < probability) & np.isfinite(ranges)
    out[hit] = range_min + where[hit] * (ranges[hit] - range_min)
    return out


def in_sectors(angles: np.ndarray, sectors: list[tuple[float, float]]) -> np.ndarray:
    """Beams whose angle (rad) lies strictly inside any [low, high] sector."""
    mask = np.zeros(len(angles), dtype=bool)
    for lo, hi in sectors:
        mask |= (angles > lo) & (angles < hi)
    return mask
