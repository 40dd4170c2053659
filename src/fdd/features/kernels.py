"""The features' loops that numpy takes several passes and temporaries for, compiled: per-scan
LiDAR statistics in one pass over a scan's beams (``lidar`` registers the features that read
them), and sums over each window's rows (``Batch``). Imported where first used: numba takes
0.4 s to import."""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, error_model="numpy")
def histogram_entropy(ranges, n_bins, eps):  # pragma: no cover (compiled)
    """Per scan (rows of ``ranges``): the entropy (natural log) of its ``n_bins``-bin
    histogram over [min, max]; a value whose bin is undefined (NaN) counts in the first."""
    n, beams = ranges.shape
    out = np.zeros(n)
    counts = np.zeros(n_bins, np.int64)
    for k in range(n):
        lo, hi = ranges[k, 0], ranges[k, 0]
        for b in range(1, beams):
            lo, hi = min(lo, ranges[k, b]), max(hi, ranges[k, b])
        den = max(hi - lo, eps)
        counts[:] = 0
        for b in range(beams):
            x = (ranges[k, b] - lo) / den * n_bins
            counts[int(min(max(x, 0.0), n_bins - 1.0)) if x == x else 0] += 1
        total = 0.0
        for i in range(n_bins):
            if counts[i]:
                p = counts[i] / beams
                total += p * np.log(p)
        out[k] = -total
    return out


@numba.njit(cache=True)
def longest_run(flags):  # pragma: no cover (compiled)
    """Per row of ``flags`` (n, B) bool: the length of its longest run of True."""
    n, beams = flags.shape
    out = np.zeros(n, np.int64)
    for k in range(n):
        run = 0
        for b in range(beams):
            run = run + 1 if flags[k, b] else 0
            out[k] = max(out[k], run)
    return out


@numba.njit(cache=True)
def window_sums(per_row, first, size):  # pragma: no cover (compiled)
    """Sums (W, k) of the per-row array ``per_row`` (n, k) over the ``size`` rows of each
    window from row ``first[w]``: row by row in order, so every machine adds alike."""
    out = np.zeros((first.shape[0], per_row.shape[1]))
    for w in range(first.shape[0]):
        for t in range(first[w], first[w] + size):
            for j in range(per_row.shape[1]):
                out[w, j] += per_row[t, j]
    return out
