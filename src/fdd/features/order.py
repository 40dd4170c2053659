"""Order statistics of overlapping windows, exactly as numpy computes them, from sorted halves.

Windows of T scans with stride T / 2 are two consecutive half-blocks of rows, and every
half-block belongs to two windows. Sorting each half-block once and selecting the k-th value
of two sorted arrays by binary search gives a window's percentiles and histogram counts
without partitioning its T x B values again: the same numbers as ``np.percentile`` (method
``linear``) and the same counts as binning every value, at a fraction of the cost. Windows
made otherwise (another stride, an offset start) or values that are not finite go to numpy.

``Halves`` are the sorted half-blocks (each framed by -inf and +inf, so that no selection
needs a bound check) and the two blocks of each window; nothing is copied per window.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class Halves(NamedTuple):
    """A run's half-blocks of ranges, each sorted once, and which two make up each window."""

    sorted: np.ndarray  # (n_blocks, m + 2): -inf, a half-block's m values ascending, +inf
    blocks: np.ndarray  # (W, 2) int: each window's first and second half-block

    @property
    def m(self) -> int:
        """Values per half-block."""
        return self.sorted.shape[1] - 2

    def at(self, half: int, k: np.ndarray) -> np.ndarray:
        """Value k (W, ...) of each window's first (0) or second (1) half, framed: k = 0 is
        -inf, k = m + 1 is +inf."""
        rows = self.blocks[:, half].reshape(-1, *(1,) * (k.ndim - 1))
        return self.sorted[rows, k]

    @property
    def lowest(self) -> np.ndarray:
        """(W,) each window's smallest value."""
        return np.minimum(*(self.sorted[self.blocks[:, h], 1] for h in (0, 1)))

    @property
    def highest(self) -> np.ndarray:
        """(W,) each window's largest value."""
        return np.maximum(*(self.sorted[self.blocks[:, h], self.m] for h in (0, 1)))


def row_median(x: np.ndarray) -> np.ndarray:
    """``np.median(x, axis=1)`` through one sort of each row (numpy partitions, which is
    slower for rows of a few hundred values); NaN for rows holding a NaN, as numpy."""
    s = np.sort(x, axis=1)
    m = s.shape[1]
    if m == 0:  # numpy's median of nothing
        return np.full(len(s), np.nan, dtype=s.dtype)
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


def halves(values: np.ndarray, rows: np.ndarray) -> Halves | None:
    """The sorted half-blocks of the run's rows ``values`` (n, B) under the windows ``rows``
    (W, T); None when the windows are not two half-blocks or a value is not finite (numpy's
    rules for NaN and infinities are left to numpy)."""
    blocks = half_blocks(rows)
    if blocks is None:
        return None
    h, n_blocks = rows.shape[1] // 2, int(blocks.max()) + 1
    s = np.sort(values[: n_blocks * h].reshape(n_blocks, -1), axis=1)
    if not np.isfinite(s[:, [0, -1]]).all():  # -inf sorts first, +inf and NaN last
        return None
    frame = np.full((n_blocks, 1), -np.inf, dtype=s.dtype)
    return Halves(np.concatenate([frame, s, -frame], axis=1), blocks)


def kth(hv: Halves, k: np.ndarray) -> np.ndarray:
    """The k-th smallest (0-based) value of each window, for k (W, Q) int.

    Binary search for i, the values taken from the first half: the smallest i with
    a_i >= b_(k-i) (a, b the two halves, 0-based); the answer is max(a_(i-1), b_(k-i)).
    """
    m = hv.m
    lo = np.maximum(0, k + 1 - m)
    hi = np.minimum(k + 1, m)
    while np.any(active := lo < hi):
        mid = (lo + hi) // 2
        later = hv.at(0, mid + 1) >= hv.at(1, k - mid + 1)
        hi = np.where(active & later, mid, hi)
        lo = np.where(active & ~later, mid + 1, lo)
    return np.maximum(hv.at(0, lo), hv.at(1, k - lo + 1))


def percentiles(hv: Halves, qs: tuple[float, ...]) -> np.ndarray:
    """(Q, W) ``np.percentile`` (linear) of each window, with numpy's index arithmetic and
    interpolation, so the values are equal (a tie of -0.0 and +0.0 may give either zero,
    as it may in numpy's partition)."""
    n = 2 * hv.m
    virtual = (n - 1) * (np.asarray(qs, dtype=np.float64) / 100)
    top = virtual >= n - 1
    below = np.where(top, n - 1, np.floor(virtual)).astype(np.intp)
    above = np.where(top, n - 1, np.floor(virtual) + 1).astype(np.intp)
    gamma = (virtual - np.floor(virtual))[:, None]
    k = np.broadcast_to(np.concatenate([below, above]), (len(hv.blocks), 2 * len(qs)))
    v = kth(hv, k).T
    low, high = v[: len(qs)], v[len(qs) :]
    diff = high - low
    out = low + diff * gamma
    np.subtract(high, diff * (1 - gamma), out=out, where=np.broadcast_to(gamma >= 0.5, out.shape))
    return out


def bin_counts(hv: Halves, bin_of, n_bins: int) -> np.ndarray:
    """(W, n_bins) how many values of each window fall in each bin, where ``bin_of(values)``
    maps values (W, E) of the windows to bins and never decreases with the value: the count
    below each bin edge is found by binary search in both sorted halves."""
    m, w = hv.m, len(hv.blocks)
    edges = np.broadcast_to(np.arange(1, n_bins), (w, n_bins - 1))
    below = np.zeros((w, n_bins - 1), dtype=np.int64)
    for half in (0, 1):
        lo = np.zeros_like(edges)
        hi = np.full_like(edges, m)
        while np.any(active := lo < hi):  # the first position whose bin reaches the edge
            mid = (lo + hi) // 2
            done = np.minimum(mid, m - 1)  # a finished search's mid may be m: keep off +inf
            beyond = bin_of(hv.at(half, done + 1)) >= edges
            hi = np.where(active & beyond, mid, hi)
            lo = np.where(active & ~beyond, mid + 1, lo)
        below += lo
    cum = np.concatenate([np.zeros((w, 1), np.int64), below, np.full((w, 1), 2 * m)], axis=1)
    return np.diff(cum, axis=1)
