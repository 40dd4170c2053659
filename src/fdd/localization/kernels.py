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
