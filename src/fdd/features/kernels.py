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


@numba.njit(cache=True, error_model="numpy")
def scan_statistics(ranges, range_max, far, close):  # pragma: no cover (compiled)
    """Per scan (rows of ``ranges`` (n, B), B >= 2): mean, std, min, the largest valid range
    (< ``range_max``; 0 without one), mean |r[b] - r[b-1]|, sum (r[b] - r[b-1])^2, and the
    fractions >= ``far`` and < ``close``, as (n, 8): one pass, and a second about the mean for
    the std (as numpy's), every sum in beam order."""
    n, beams = ranges.shape
    out = np.zeros((n, 8))
    for k in range(n):
        total = step_abs = step_sq = top = 0.0
        low = ranges[k, 0]
        n_far = n_close = 0
        for b in range(beams):
            v = ranges[k, b]
            total += v
            low = min(low, v)
            if v < range_max:
                top = max(top, v)
            n_far += v >= far
            n_close += v < close
            if b:
                d = v - ranges[k, b - 1]
                step_abs += abs(d)
                step_sq += d * d
        mean = total / beams
        spread = 0.0
        for b in range(beams):
            c = ranges[k, b] - mean
            spread += c * c
        out[k, 0], out[k, 1], out[k, 2], out[k, 3] = mean, np.sqrt(spread / beams), low, top
        out[k, 4], out[k, 5] = step_abs / (beams - 1), step_sq
        out[k, 6], out[k, 7] = n_far / beams, n_close / beams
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


@numba.njit(cache=True)
def beams_in_long_runs(flags, k):  # pragma: no cover (compiled)
    """Per row of ``flags`` (n, B) bool: how many of its True lie in runs of at least ``k``."""
    n, beams = flags.shape
    out = np.zeros(n, np.int64)
    for i in range(n):
        run = 0
        for b in range(beams + 1):
            if b < beams and flags[i, b]:
                run += 1
            else:
                if run >= k:
                    out[i] += run
                run = 0
    return out
