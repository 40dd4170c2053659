"""AMCL's particle-by-beam loop, compiled: the likelihood field's lookup and sum
(``likelihood.LikelihoodField.weight_factors``, which states it).

numpy made ten passes over an (N particles, M beams) array per scan; this makes one, in
numpy's arithmetic and order (float32 endpoints, clipped and truncated; float64 sums by
numpy's pairwise summation: eight interleaved partial sums below 128 terms, halves above), so
the weights are the same to the bit. Imported where first used: numba takes 0.4 s to import.
"""

from __future__ import annotations

import numba
import numpy as np

_BLOCK = 128  # numpy's PW_BLOCKSIZE


@numba.njit(cache=True)
def _block_sum(a, lo, n):  # pragma: no cover (compiled)
    """numpy's pairwise_sum of at most 128 terms: eight interleaved partial sums."""
    if n < 8:
        res = 0.0
        for i in range(n):
            res += np.float64(a[lo + i])
        return res
    r0, r1 = np.float64(a[lo]), np.float64(a[lo + 1])
    r2, r3 = np.float64(a[lo + 2]), np.float64(a[lo + 3])
    r4, r5 = np.float64(a[lo + 4]), np.float64(a[lo + 5])
    r6, r7 = np.float64(a[lo + 6]), np.float64(a[lo + 7])
    i = 8
    end = n - n % 8
    while i < end:
        k = lo + i
        r0, r1 = r0 + np.float64(a[k]), r1 + np.float64(a[k + 1])
        r2, r3 = r2 + np.float64(a[k + 2]), r3 + np.float64(a[k + 3])
        r4, r5 = r4 + np.float64(a[k + 4]), r5 + np.float64(a[k + 5])
        r6, r7 = r6 + np.float64(a[k + 6]), r7 + np.float64(a[k + 7])
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += np.float64(a[lo + i])
        i += 1
    return res


@numba.njit(cache=True)
def pairwise_sum(a, lo, n):  # pragma: no cover (compiled)
    """sum(a[lo:lo + n]) in float64, term by term as numpy's ``add.reduce`` adds them: blocks
    of up to 128, and above that the sum of two halves (the first a multiple of 8 long).
    numpy recurses; this walks the same tree with a stack, since numba's cache cannot hold a
    recursive function (numba#6061: loading it back segfaults)."""
    if n <= _BLOCK:
        return _block_sum(a, lo, n)
    los = np.empty(64, dtype=np.int64)
    ns = np.empty(64, dtype=np.int64)
    state = np.zeros(64, dtype=np.int64)
    sums = np.empty(64)
    los[0], ns[0], top, held = lo, n, 0, 0
    while top >= 0:
        if ns[top] <= _BLOCK:
            sums[held] = _block_sum(a, los[top], ns[top])
            held += 1
            top -= 1
            continue
        half = ns[top] // 2
        half -= half % 8
        if state[top] == 2:  # both halves summed: combine them
            held -= 1
            sums[held - 1] = sums[held - 1] + sums[held]
            state[top] = 0
            top -= 1
            continue
        first = state[top] == 0
        state[top] += 1
        los[top + 1] = los[top] if first else los[top] + half
        ns[top + 1] = half if first else ns[top] - half
        state[top + 1] = 0
        top += 1
    return sums[0]


@numba.njit(cache=True)
def field_factors(lx, ly, c, s, rc, rs, table, h, w):  # pragma: no cover (compiled)
    """Per particle k, 1 + the sum over beams j of ``table`` at the endpoint: column
    c[k] rc[j] - s[k] rs[j] + lx[k], row s[k] rc[j] + c[k] rs[j] + ly[k] (float32, padded-cell
    units), each clipped into the padded map and truncated."""
    n, m = len(lx), len(rc)
    out = np.empty(n)
    values = np.empty(m, dtype=np.float32)
    top_col, top_row = np.float32(w + 1), np.float32(h + 1)
    zero = np.float32(0.0)
    for k in range(n):
        for j in range(m):
            col = c[k] * rc[j]
            col -= s[k] * rs[j]
            col += lx[k]
            row = s[k] * rc[j]
            row += c[k] * rs[j]
            row += ly[k]
            col = min(max(col, zero), top_col)
            row = min(max(row, zero), top_row)
            values[j] = table[np.int32(row) * np.int32(w + 2) + np.int32(col)]
        out[k] = 1.0 + pairwise_sum(values, 0, m)
    return out


@numba.njit(cache=True)
def _root(parent, i):  # pragma: no cover (compiled)
    while parent[i] != i:
        parent[i] = parent[parent[i]]
        i = parent[i]
    return i


@numba.njit(cache=True)
def clusters(flat, shape, w):  # pragma: no cover (compiled)
    """The particles' clusters, as ``scipy.ndimage.label`` numbers them on the occupied bins
    of the box ``shape`` with all 26 neighbours (in the row-major order of each cluster's
    first bin): per particle its cluster (from 0), each cluster's summed weight (in the
    particles' order, as ``np.bincount``), and the number of clusters."""
    nx, ny, nz = shape[0], shape[1], shape[2]
    size = nx * ny * nz
    occupied = np.zeros(size, dtype=np.bool_)
    for i in range(len(flat)):
        occupied[flat[i]] = True
    parent = np.arange(size)
    for c in range(size):
        if not occupied[c]:
            continue
        x, rest = divmod(c, ny * nz)
        y, z = divmod(rest, nz)
        for dx in range(-1, 2):
            for dy in range(-1, 2):
                for dz in range(-1, 2):
                    u, v, t = x + dx, y + dy, z + dz
                    if 0 <= u < nx and 0 <= v < ny and 0 <= t < nz:
                        d = (u * ny + v) * nz + t
                        if d < c and occupied[d]:
                            a, b = _root(parent, c), _root(parent, d)
                            if a != b:
                                parent[max(a, b)] = min(a, b)
    label = np.full(size, -1)
    n = 0
    for c in range(size):
        if occupied[c]:
            r = _root(parent, c)
            if label[r] < 0:
                label[r] = n
                n += 1
            label[c] = label[r]
    member = np.empty(len(flat), dtype=np.int64)
    weight = np.zeros(n)
    for i in range(len(flat)):
        member[i] = label[flat[i]]
        weight[member[i]] += w[i]
    return member, weight, n


@numba.njit(cache=True)
def _weighted(w, x, mask, scratch):  # pragma: no cover (compiled)
    """sum(w[mask] * x[mask]), numpy's way (the products, then their pairwise sum)."""
    k = 0
    for i in range(len(w)):
        if mask[i]:
            scratch[k] = w[i] * x[i]
            k += 1
    return pairwise_sum(scratch, 0, k)


@numba.njit(cache=True)
def pose_sums(poses, w, cos, sin, best):  # pragma: no cover (compiled)
    """What ``resample.set_stats`` divides and takes angles of, each as numpy summed it:
    over the heaviest cluster (``best``) and over every particle, sum(w), sum(w x),
    sum(w y), sum(w sin), sum(w cos); then about the whole set's mean, sum(w dx^2),
    sum(w dx dy), sum(w dy^2)."""
    n = len(w)
    scratch = np.empty(n)
    ones = np.ones(n)  # w * 1.0 is w, exactly
    every = np.ones(n, dtype=np.bool_)
    x, y = poses[:, 0].copy(), poses[:, 1].copy()
    out = np.empty(13)
    for part in range(2):
        mask = best if part == 0 else every
        for j, v in enumerate((ones, x, y, sin, cos)):
            out[5 * part + j] = _weighted(w, v, mask, scratch)
    mx, my = out[6] / out[5], out[7] / out[5]
    for j in range(3):
        for i in range(n):
            dx, dy = x[i] - mx, y[i] - my
            scratch[i] = w[i] * (dx * dx if j == 0 else (dx * dy if j == 1 else dy * dy))
        out[10 + j] = pairwise_sum(scratch, 0, n)
    return out


@numba.njit(cache=True)
def box_indices(keys):  # pragma: no cover (compiled)
    """Row-major indices (N,) of integer keys (N, 3) in their bounding box, and its shape."""
    low = keys[0].copy()
    high = keys[0].copy()
    for i in range(1, len(keys)):
        for j in range(3):
            low[j] = min(low[j], keys[i, j])
            high[j] = max(high[j], keys[i, j])
    shape = high - low + 1
    flat = np.empty(len(keys), dtype=np.int64)
    for i in range(len(keys)):
        x, y, z = keys[i, 0] - low[0], keys[i, 1] - low[1], keys[i, 2] - low[2]
        flat[i] = (x * shape[1] + y) * shape[2] + z
    return flat, shape


@numba.njit(cache=True)
def multinomial(poses, cdf, u):  # pragma: no cover (compiled)
    """The poses drawn by ``u``: per draw, the index i with cdf[i-1] <= u < cdf[i]
    (``np.searchsorted``'s side="right"), the last one for draws at or past the end.

    Each draw starts from its bucket of ``len(cdf)`` equal slices of [0, cdf[-1]] (the count
    of cdf values at or below the bucket's edge) and counts on from there: the same index as a
    bisection, in about one comparison a draw, where a bisection on unsorted draws mispredicts
    a branch at every level."""
    n = len(cdf)
    width = cdf[-1] / n
    edges = np.arange(n + 1) * width
    start = np.empty(n + 1, dtype=np.int64)
    i = 0
    for b in range(n + 1):
        while i < n and cdf[i] <= edges[b]:
            i += 1
        start[b] = i
    out = np.empty((len(u), poses.shape[1]))
    for k in range(len(u)):
        b = min(int(u[k] / width), n) if width > 0 else 0
        while b > 0 and edges[b] > u[k]:  # the quotient rounded up: an edge at or below u
            b -= 1
        j = start[b]
        while j < n and cdf[j] <= u[k]:
            j += 1
        out[k] = poses[min(j, n - 1)]
    return out


@numba.njit(cache=True)
def kld_stop(flat, shape, limits):  # pragma: no cover (compiled)
    """How many of the draws pf.c keeps, from their histogram bins (``box_indices``): the
    first count exceeding ``limits`` (the KLD limit per number of occupied bins) of the bins
    filled so far, else all of them."""
    seen = np.zeros(shape[0] * shape[1] * shape[2], dtype=np.bool_)
    k = 0
    for i in range(len(flat)):
        if not seen[flat[i]]:
            seen[flat[i]] = True
            k += 1
        if i + 1 > limits[k]:
            return i + 1
    return len(flat)
