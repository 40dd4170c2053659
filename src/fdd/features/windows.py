"""Sliding windows inside one run: 60 samples, stride 30, never across runs.

Windows are causal: the k-th ends at row ``size - 1 + k * stride``. Label policies, for the
windows that straddle a change of label:

- ``pure`` (the paper's) drops them: every kept window's samples share one label;
- ``last`` keeps every window and labels it with its last sample (what a causal detector knows
  to be true at the window's end);
- ``majority`` keeps every window and labels it with its most frequent label (ties: the later
  one);
- ``fault_active`` keeps every window and labels it with its last sample, after each fault has
  been made to count from its first ON phase to the end of its schedule, OFF phases included
  (``scheduled_labels``): a robot whose LiDAR drops out every few seconds has that fault all
  along, not only while a beam is lost.

Every policy stores each window's fraction of samples with a fault active.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fdd.config.features import POLICIES
from fdd.faults.schedule import EPS


@dataclass(frozen=True)
class WindowSet:
    """The windows of one run: row ranges, labels and how many were dropped."""

    start: np.ndarray  # (W,) first row of each window
    label: np.ndarray  # (W,) str, the window's label under the policy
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
    labels : (n,) str; per-sample class (for ``fault_active``, ``scheduled_labels``'s).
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
        label=(_most_frequent(lab) if policy == "majority" else lab[:, -1])[keep],
        fault_fraction=fraction[keep],
        dropped_mixed=int(np.sum(increasing & ~pure)) if policy == "pure" else 0,
        dropped_time=int(np.sum(~increasing)),
    )


def _most_frequent(lab: np.ndarray) -> np.ndarray:
    """Per row of ``lab`` (W, size), its most frequent label; a tie goes to the label whose
    last sample comes later."""
    names, codes = np.unique(lab, return_inverse=True)
    size = lab.shape[1]
    hit = codes.reshape(lab.shape)[:, :, None] == np.arange(len(names))  # (W, size, labels)
    last = np.where(hit, np.arange(1, size + 1)[None, :, None], 0).max(axis=1)  # 0: absent
    return names[np.argmax(hit.sum(axis=1) * (size + 1) + last, axis=1)]


def scheduled_labels(
    t: np.ndarray, labels: np.ndarray, faults: list[dict], specs: list[dict]
) -> np.ndarray:
    """Per-sample class when every fault counts from its first ON phase to the end of its
    schedule, ON and OFF phases alike: to the end of the run, or, for a fault configured to
    exist for a while only, to the end of its last ON phase. Where spans overlap the
    first-listed fault wins, as for ``label``.

    ``faults``: the run's fault records (``RunMetadata.faults``, with their ``phases``);
    ``specs``: the scenario's fault configs, in the same order (for their ``duration``).
    """
    out = np.array(labels, dtype=object)
    t = np.asarray(t)
    for fault, spec in reversed(list(zip(faults, specs, strict=True))):
        phases = fault["phases"]
        if not phases:
            continue
        stop = np.inf if spec.get("duration") is None else phases[-1][1]
        out[(t >= phases[0][0] - EPS) & (t < stop - EPS)] = fault["class"]
    return out
