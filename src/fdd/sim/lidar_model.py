"""What a real RPLIDAR A1M8 does to a perfect ray cast: pure functions on one scan.

``sim/lidar.py`` casts the rays and chains these; each is the model of one effect, stated
with its source in docs/realism.md and its parameters in ``configs/profiles/stretch.yaml``.
Every function takes the cast's ranges (N,) in m (NaN where a ray hit nothing) or its hits
and returns new arrays or a mask; draws come from the generator passed in, in a fixed order,
so a run is a function of its seed. The per-beam loops are compiled (``lidar_kernels``).
"""

from __future__ import annotations

import numpy as np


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
    from fdd.sim.lidar_kernels import normals

    out = np.empty((len(geom), 2))
    normals(points, geom, kind, pos, rot, size, out)
    return out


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
    from fdd.sim.lidar_kernels import detection

    ranges, cos_incidence = np.asarray(ranges, float), np.asarray(cos_incidence, float)
    out = np.empty(len(ranges))
    detection(ranges, cos_incidence, np.asarray(surfaces, float), float(white_range) ** 2,
              -1.0 / softness, out)  # fmt: skip
    return out


def beam_returns(
    origin: np.ndarray, dirs: np.ndarray, dist: np.ndarray, geom: np.ndarray, read: np.ndarray,
    scene, surfaces: np.ndarray, white_range: float, softness: float,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """The two models above on a cast: the ``read`` beams (raw indices) that hit a geom
    (``geom`` >= 0), and the chance each returns, its hit point ``origin`` + ``dirs`` x
    ``dist`` on that geom of ``scene`` (the ray model's geoms as ``surface_normals`` reads
    them: kind, pos, rot, size), |cos| of its incidence and the geom's ``surfaces`` row."""
    from fdd.sim.lidar_kernels import returns

    kind, pos, rot, size = scene
    return returns(origin, dirs, dist, geom, read, kind, pos, rot, size, surfaces,
                   float(white_range) ** 2, -1.0 / softness)  # fmt: skip


def depth_edges(
    ranges: np.ndarray, geom: np.ndarray, min_step: float, cyclic: bool = True
) -> np.ndarray:
    """Indices ``i`` where beams i and i+1 see two surfaces a depth step apart; the last and
    the first beam are neighbours when the scan is ``cyclic`` (360 degrees)."""
    from fdd.sim.lidar_kernels import edges

    return edges(np.asarray(ranges, float), np.asarray(geom), float(min_step), cyclic)


def mixed_pixels(
    ranges: np.ndarray, edges: np.ndarray, width: int, probability: float,
    drop_share: float, rng: np.random.Generator, read: np.ndarray | None = None,
    cyclic: bool = True,
) -> np.ndarray:  # fmt: skip
    """Beams within ``width`` of a depth edge, each with ``probability``, return a range
    between the two surfaces (uniform) or, for ``drop_share`` of them, nothing (NaN).

    A beam's footprint that straddles an edge mixes the two returns: the points a shadows
    filter exists to remove. ``read`` (a mask) limits the model to the beams that are read;
    a scan that is not ``cyclic`` has no beams beyond its first and last.
    """
    from fdd.sim.lidar_kernels import blend, edge_beams

    ranges = np.asarray(ranges, float)
    read = np.ones(len(ranges), bool) if read is None else read
    near, across = edge_beams(ranges, np.asarray(edges, np.int64), int(width), read, cyclic)
    return blend(ranges, near, across, rng.random((3, len(near))), probability, drop_share)


def finish(
    ranges: np.ndarray, read: np.ndarray, n_raw: int, rng: np.random.Generator, *,
    speckle: float, noise_std: float, noise_per_m: float, bias: float, quantum: float,
    range_min: float, range_max: float, occluded: np.ndarray, r_inf: float,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """The end of the chain, per read beam in this order (docs/realism.md):

    - speckle: with probability ``speckle`` a beam that saw a surface returns short of it, at
      a uniform range between ``range_min`` and its own (dust, a stray reflection);
    - range noise growing linearly with range, sigma = ``noise_std`` + ``noise_per_m`` r
      (triangulation error grows with range; Slamtec bounds the A1M8's resolution by 1 % of
      the distance, and a linear law is that bound's shape);
    - the run's calibration ``bias``, then rounding to multiples of ``quantum`` (the driver
      reports quarter millimetres);
    - the limits: a range in [range_min, range_max] outside the ``occluded`` beams (a mask
      over the raw beams) is kept, every other beam is r_inf.

    ``ranges`` holds the raw beams (NaN: nothing hit or nothing returned). Returns the raw
    scan (n_raw,) and every beam's REP 117 code. Draws: the speckle's two uniforms per beam
    (when it is on), then one normal per beam.
    """
    from fdd.sim.lidar_kernels import finish as kernel

    n = len(read)
    pick, where = (rng.random(n), rng.random(n)) if speckle else (np.empty(0), np.empty(0))
    z = rng.normal(0.0, 1.0, n)
    return kernel(np.asarray(ranges, float), read, n_raw, pick, where, z, speckle, noise_std,
                  noise_per_m, bias, quantum, range_min, range_max, occluded, r_inf)  # fmt: skip


def in_sectors(angles: np.ndarray, sectors: list[tuple[float, float]]) -> np.ndarray:
    """Beams whose angle (rad) lies strictly inside any [low, high] sector."""
    mask = np.zeros(len(angles), dtype=bool)
    for lo, hi in sectors:
        mask |= (angles > lo) & (angles < hi)
    return mask
