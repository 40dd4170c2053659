"""Order statistics of overlapping windows, exactly as numpy computes them, from sorted halves.

Windows of T scans with stride T / 2 are two consecutive half-blocks of rows, and every
half-block belongs to two windows. Sorting each half-block once and selecting the k-th value
of two sorted arrays by binary search gives a window's percentiles and histogram counts
without partitioning its T x B values again: the same numbers as ``np.percentile`` (method
``linear``) and the same counts as binning every value, at a fraction of the cost.
"""

from __future__ import annotations

import numpy as np


def row_median(x: np.ndarray) -> np.ndarray:
    """``np.median(x, axis=1)`` through one sort of each row (numpy partitions, which is
    slower for rows of a few hundred values); NaN for rows holding a NaN, as numpy."""
    s = np.sort(x, axis=1)
    m = s.shape[1]
    mid = s[:, m // 2] if m % 2 else (s[:, m // 2 - 1] + s[:, m // 2]) / 2
    return np.where(np.isnan(s[:, -1]), np.nan, mid)


def half_blocks(rows: np.ndarray) -> np.ndarray | None:
    """(W, 2) indices of the two half-blocks (``T / 2`` rows from row 0 of the run) that make
    up each window of ``rows`` (W, T), or None when the windows are not made that way."""
    if rows.ndim != 2 or rows.shape[1] % 2 or len(rows) == 0:
        return None
    h = rows.shape[1] // 2
    first = rows[:, 0]
    contiguous = np.array_equal(rows, first[:, None] + np.arange(2 * h))
    if not contiguous or np.any(first % h):
        return None
    b = first // h
    return np.stack([b, b + 1], axis=1)


def sorted_blocks(values: np.ndarray, h: int, n_blocks: int) -> np.ndarray:
    """(n_blocks, h * B) each half-block of the run's rows ``values`` (n, B), sorted, framed
    by -inf and +inf so that selections need no bound checks: (n_blocks, h * B + 2)."""
    blocks = np.sort(values[: n_blocks * h].reshape(n_blocks, -1), axis=1)
    lo = np.full((n_blocks, 1), -np.inf, dtype=blocks.dtype)
    return np.concatenate([lo, blocks, -lo], axis=1)


def kth(a: np.ndarray, b: np.ndarray, k: np.ndarray) -> np.ndarray:
    """The k-th smallest (0-based) of the union of two sorted rows, per row and k.

    ``a``, ``b``: (W, m + 2) framed sorted rows (``sorted_blocks``); ``k``: (W, Q) int.
    Binary search for i, the values taken from ``a``: the smallest i with a_i >= b_(k-i);
    the answer is max(a_(i-1), b_(k-i)).
    """
    m = a.shape[1] - 2
    lo = np.maximum(0, k + 1 - m)
    hi = np.minimum(k + 1, m)
    while np.any(active := lo < hi):
        mid = (lo + hi) // 2
        later = np.take_along_axis(a, mid + 1, axis=1) >= np.take_along_axis(b, k - mid + 1, 1)
        hi = np.where(active & later, mid, hi)
        lo = np.where(active & ~later, mid + 1, lo)
    return np.maximum(np.take_along_axis(a, lo, axis=1), np.take_along_axis(b, k - lo + 1, 1))


def percentiles(a: np.ndarray, b: np.ndarray, qs: tuple[float, ...]) -> np.ndarray:
    """(Q, W) ``np.percentile`` (linear) of each window of the sorted halves ``a``, ``b``
    (W, m + 2), with numpy's index arithmetic and interpolation, so the values are equal."""
    n = 2 * (a.shape[1] - 2)
    virtual = (n - 1) * (np.asarray(qs, dtype=np.float64) / 100)
    prev = np.floor(virtual)
    nxt = prev + 1
    top = virtual >= n - 1
    prev, nxt = np.where(top, n - 1, prev).astype(np.intp), np.where(top, n - 1, nxt)
    gamma = (virtual - np.floor(virtual))[:, None]
    k = np.broadcast_to(np.concatenate([prev, nxt.astype(np.intp)]), (len(a), 2 * len(qs)))
    v = kth(a, b, k).T
    below, above = v[: len(qs)], v[len(qs) :]
    diff = above - below
    out = below + diff * gamma
    np.subtract(above, diff * (1 - gamma), out=out, where=np.broadcast_to(gamma >= 0.5, out.shape))
    nan = np.isnan(a[:, -2]) | np.isnan(b[:, -2])
    return np.where(nan, np.nan, out)


def bin_counts(a: np.ndarray, b: np.ndarray, bin_of, n_bins: int) -> np.ndarray:
    """(W, n_bins) how many values of each window fall in each bin, where ``bin_of(values)``
    maps values (W, E) of the windows to bins and never decreases with the value: the count
    below each bin edge is found by binary search in both sorted halves."""
    m = a.shape[1] - 2
    w = len(a)
    edges = np.broadcast_to(np.arange(1, n_bins), (w, n_bins - 1))
    below = np.zeros((w, n_bins - 1), dtype=np.int64)
    for half in (a, b):
        lo = np.zeros_like(edges)
        hi = np.full_like(edges, m)
        while np.any(active := lo < hi):  # the first position whose bin reaches the edge
            mid = (lo + hi) // 2
            beyond = bin_of(np.take_along_axis(half, np.minimum(mid, m - 1) + 1, 1)) >= edges
            hi = np.where(active & beyond, mid, hi)
            lo = np.where(active & ~beyond, mid + 1, lo)
        below += lo
    cum = np.concatenate([np.zeros((w, 1), np.int64), below, np.full((w, 1), 2 * m)], axis=1)
    return np.diff(cum, axis=1)
