"""The LiDAR's per-beam loops, compiled: the stretch models' (``lidar_model`` states each)
and the ideal scan's directions and returns (``lidar.Lidar.scan``).

A scan's few hundred to 2,000 beams went through some fifty numpy calls per scan, whose call
overhead was most of a realistic scan's time. Each kernel does numpy's operations in numpy's
order on float64 (no fastmath: nothing fused or reordered), so a run's bytes are the same as
before (the guarded runs' digests, tests/guards.py). Imported where first used (``lidar_model``'s
functions, the realistic scan's beam directions in ``lidar``), not with those modules: numba
takes 0.4 s to import.
"""

from __future__ import annotations

import math

import mujoco
import numba
import numpy as np

from fdd.rep117 import INVALID, NO_RETURN, RETURN, TOO_CLOSE

BOX = int(mujoco.mjtGeom.mjGEOM_BOX)  # module constants: numba freezes them when it compiles
CYLINDER = int(mujoco.mjtGeom.mjGEOM_CYLINDER)


@numba.njit(cache=True)
def _normal(px, py, g, kind, pos, rot, size):  # pragma: no cover (compiled)
    """The outward floor-plane normal at (px, py) on geom ``g``."""
    rx, ry = px - pos[g, 0], py - pos[g, 1]
    k = kind[g]
    if k == CYLINDER:
        norm = max(math.hypot(rx, ry), 1e-12)
        return rx / norm, ry / norm
    if k == BOX:
        lx = rx * rot[g, 0, 0] + ry * rot[g, 1, 0]
        ly = rx * rot[g, 0, 1] + ry * rot[g, 1, 1]
        if abs(lx) / size[g, 0] >= abs(ly) / size[g, 1]:
            s = np.sign(lx)
            return s * rot[g, 0, 0], s * rot[g, 1, 0]
        s = np.sign(ly)
        return s * rot[g, 0, 1], s * rot[g, 1, 1]
    return rot[g, 0, 2], rot[g, 1, 2]


@numba.njit(cache=True)
def _chance(r, c, rho, spec, lobe, white_sq, exponent):  # pragma: no cover (compiled)
    """The return probability of one beam (``lidar_model.return_probability``)."""
    x = math.acos(min(max(c, 0.0), 1.0)) / lobe
    strength = rho * c + spec * math.exp(-(x * x))
    m = max(r, 1e-6)
    return 1.0 / (1.0 + max(strength * white_sq / (m * m), 1e-300) ** exponent)


@numba.njit(cache=True)
def normals(points, geom, kind, pos, rot, size, out):  # pragma: no cover (compiled)
    """``lidar_model.surface_normals`` into ``out`` (N, 2)."""
    for i in range(len(geom)):
        out[i, 0], out[i, 1] = _normal(points[i, 0], points[i, 1], geom[i], kind, pos, rot, size)


@numba.njit(cache=True)
def detection(ranges, cos_inc, surfaces, white_sq, exponent, out):  # pragma: no cover (compiled)
    """``lidar_model.return_probability`` into ``out``; ``white_sq`` the white range squared
    and ``exponent`` -1 / softness, as Python computes them."""
    for i in range(len(ranges)):
        s = surfaces[i]
        out[i] = _chance(ranges[i], cos_inc[i], s[0], s[1], s[2], white_sq, exponent)


@numba.njit(cache=True)
def returns(
    origin, dirs, dist, geom, read, kind, pos, rot, size, surfaces, white_sq, exponent
):  # pragma: no cover (compiled)
    """The read beams that hit a surface (indices, in ``read``'s order) and the chance each
    returns (``lidar_model.beam_returns``): the hit point origin + direction x distance, its
    surface's normal and |cos| of incidence, the surface's power law."""
    hit = np.empty(len(read), dtype=np.int64)
    p = np.empty(len(read))
    count = 0
    for k in range(len(read)):
        i = read[k]
        g = geom[i]
        if g < 0:
            continue
        r = dist[i]
        nx, ny = _normal(origin[0] + dirs[i, 0] * r, origin[1] + dirs[i, 1] * r, g,
                         kind, pos, rot, size)  # fmt: skip
        c = abs(nx * dirs[i, 0] + ny * dirs[i, 1])
        s = surfaces[g]
        hit[count] = i
        p[count] = _chance(r, c, s[0], s[1], s[2], white_sq, exponent)
        count += 1
    return hit[:count], p[:count]


@numba.njit(cache=True)
def edges(ranges, geom, min_step, cyclic):  # pragma: no cover (compiled)
    """``lidar_model.depth_edges``."""
    n = len(ranges)
    out = np.empty(n, dtype=np.int64)
    count = 0
    for i in range(n if cyclic else n - 1):
        j = i + 1 if i + 1 < n else 0
        seen, seen_next = np.isfinite(ranges[i]), np.isfinite(ranges[j])
        step = abs(ranges[j] - ranges[i]) if seen and seen_next else 0.0
        if geom[i] != geom[j] and (step > min_step or seen != seen_next):
            out[count] = i
            count += 1
    return out[:count]


@numba.njit(cache=True)
def directions(local, read, jitter, rot, out):  # pragma: no cover (compiled)
    """World directions (N, 3) of the laser-frame beams ``local`` (N, 3), the ``read`` ones
    turned by ``jitter`` (rad, first order: x - d y, y + d x; none when it is empty), then
    rotated by ``rot``: each component v0 r0 + v1 r1 + v2 r2, left to right, as numpy's
    column-by-column products summed them."""
    n = len(local)
    v = local.copy()
    if len(jitter):
        for k in range(len(read)):
            i = read[k]
            v[i, 0] = local[i, 0] - jitter[k] * local[i, 1]
            v[i, 1] = local[i, 1] + jitter[k] * local[i, 0]
    for i in range(n):
        for j in range(3):
            out[i, j] = v[i, 0] * rot[j, 0] + v[i, 1] * rot[j, 1] + v[i, 2] * rot[j, 2]


@numba.njit(cache=True)
def edge_beams(ranges, edges, width, read, cyclic):  # pragma: no cover (compiled)
    """The beams within ``width`` of each depth edge that are ``read`` (a mask), and the
    range across the edge from each: first every edge's own side (i, i - 1, ...; across:
    beam i + 1), then every edge's far side (i + 1, i + 2, ...; across: beam i), as
    ``lidar_model.mixed_pixels`` lists them; past the ends of a scan that is not ``cyclic``
    there is no beam."""
    n = len(ranges)
    near = np.empty(2 * len(edges) * width, dtype=np.int64)
    across = np.empty(len(near))
    count = 0
    for side in range(2):
        for e in edges:
            for o in range(width):
                b = e - o if side == 0 else e + 1 + o
                if not cyclic and (b < 0 or b >= n):
                    continue
                b = b % n
                if read[b]:
                    near[count] = b
                    across[count] = ranges[(e + 1) % n] if side == 0 else ranges[e]
                    count += 1
    return near[:count], across[:count]


@numba.njit(cache=True)
def blend(ranges, near, across, draws, probability, drop_share):  # pragma: no cover (compiled)
    """``lidar_model.mixed_pixels``' beams with their draws (3, len(near)): pick, drop, mix."""
    out = ranges.copy()
    for k in range(len(near)):
        if not draws[0, k] < probability:
            continue
        own = ranges[near[k]]
        b = own + draws[2, k] * (across[k] - own)
        if not np.isfinite(b):
            b = own
        out[near[k]] = np.nan if draws[1, k] < drop_share else b
    return out


@numba.njit(cache=True)
def packed_directions(local, read, rot, out):  # pragma: no cover (compiled)
    """World directions of the ``read`` beams only, packed into ``out[:len(read)]``, summed
    as ``directions`` sums them."""
    for k in range(len(read)):
        i = read[k]
        for j in range(3):
            out[k, j] = local[i, 0] * rot[j, 0] + local[i, 1] * rot[j, 1] + local[i, 2] * rot[j, 2]


@numba.njit(cache=True)
def ideal_returns(dist, read, n, range_min, range_max, noise, r_inf):  # pragma: no cover
    """The paper's scan from the cast distances of the ``read`` beams (``dist[k]`` for beam
    ``read[k]``, -1 where nothing was hit): a range in [range_min, range_max] plus its noise
    draw (``noise``, one per raw beam, or none), r_inf elsewhere; and every beam's REP 117
    code (a return, too close, or no return, the unread beams among them)."""
    r = np.full(n, r_inf)
    code = np.full(n, NO_RETURN, dtype=np.uint8)
    noisy = len(noise) > 0
    for k in range(len(read)):
        i, d = read[k], dist[k]
        if d >= range_min and d <= range_max:
            r[i] = d + noise[i] if noisy else d
            code[i] = RETURN
        elif d >= 0 and d < range_min:
            code[i] = TOO_CLOSE
    return r, code


@numba.njit(cache=True)
def finish(r, read, n, pick, where, z, p_speckle, sigma0, per_m, bias, quantum,
           range_min, range_max, occluded, r_inf):  # pragma: no cover (compiled)  # fmt: skip
    """``lidar_model.finish``, beam by beam in its order: speckle, noise, bias, quantum, the
    limits, and every raw beam's range (r_inf unless valid) and REP 117 code."""
    out = np.full(n, r_inf)
    code = np.full(n, NO_RETURN, dtype=np.uint8)
    speckled = len(pick) > 0
    for k in range(len(read)):
        i = read[k]
        x = r[i]
        seen = np.isfinite(x)
        if speckled and pick[k] < p_speckle and seen:
            x = range_min + where[k] * (x - range_min)
        x = x + z[k] * (sigma0 + per_m * (x if seen else 0.0))
        x = x + bias
        if quantum:
            x = np.rint(x / quantum) * quantum
        if occluded[i]:
            code[i] = INVALID
        elif np.isfinite(x) and x >= range_min and x <= range_max:
            out[i] = x
            code[i] = RETURN
        elif x < range_min:
            code[i] = TOO_CLOSE
    for i in range(n):
        if occluded[i]:
            code[i] = INVALID
    return out, code
