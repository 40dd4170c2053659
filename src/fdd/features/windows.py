"""Sliding windows inside one run: 60 samples, stride 30, never across runs.

Windows are causal: the k-th ends at row ``size - 1 + k * stride``. Label policies:
``pure`` (the paper's) drops windows whose samples do not all share one label; ``majority``
keeps every window, labels it with its last sample and stores the fraction of faulty samples.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fdd.config.features import POLICIES


@dataclass(frozen=True)
class WindowSet:
    """The windows of one run: row ranges, labels and how many were dropped."""

    start: np.ndarray  # (W,) first row of each window
    label: np.ndarray  # (W,) str, label of the last sample
    fault_fraction: np.ndarray  # (W,) share of samples with a fault active
    dropped_mixed: int  # windows dropped by the pure policy
    dropped_time: int  # windows dropped because time did not increase

    def rows(self, size: int) -> np.ndarray:
        """Row indices (W, size) of every window."""
        return self.start[:, None] + np.arange(size)[None, :]


def make_windows(
    t: np.ndarray,
    labels: np.ndarray,
    fault_active: np.ndarray,
    *,
    size: int = 60,
    stride: int = 30,
    policy: str = "pure",
) -> WindowSet:
    """Windows of one run's rows.

    Parameters
    ----------
    t : (n,) float, s; sample times, which must increase inside a window.
    labels : (n,) str; per-sample class.
    fault_active : (n,) bool.
    """
    if policy not in POLICIES:
        raise ValueError(f"label policy must be one of {set(POLICIES)}; got {policy!r}")
    n = len(t)
    empty = WindowSet(np.zeros(0, np.int64), np.zeros(0, object), np.zeros(0), 0, 0)
    if n < size:
        return empty
    start = np.arange(0, n - size + 1, stride)
    rows = start[:, None] + np.arange(size)[None, :]
    increasing = np.all(np.diff(np.asarray(t)[rows], axis=1) > 0, axis=1)
    lab = np.asarray(labels)[rows]
    pure = np.all(lab == lab[:, -1:], axis=1)
    keep = increasing & (pure if policy == "pure" else True)
    fraction = np.asarray(fault_active, dtype=float)[rows].mean(axis=1)
    return WindowSet(
        start=start[keep],
        label=lab[keep, -1],
        fault_fraction=fraction[keep],
        dropped_mixed=int(np.sum(increasing & ~pure)) if policy == "pure" else 0,
        dropped_time=int(np.sum(~increasing)),
    )
