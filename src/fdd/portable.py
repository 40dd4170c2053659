"""Arithmetic whose bytes do not depend on the machine, for the simulation's hot paths.

A matrix product or a dot product in numpy goes to BLAS, whose kernel OpenBLAS picks for the
CPU at run time (Haswell, SkylakeX, Zen, ...): each sums in its own order and may fuse a
multiply and an add, so the last bit of a ray direction or a particle mean differs between
machines, and a closed loop turns that bit into another trajectory (the same code and seeds
gave 167,821 samples of the paper campaign on an Intel Xeon and 167,106 on an AMD EPYC).
These do the same with numpy's elementwise operations and pairwise sums, which round the
same everywhere.
"""

from __future__ import annotations

import numpy as np


def dot_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise dot products of (n, k) arrays: sum_i a[:, i] * b[:, i], in column order."""
    out = a[:, 0] * b[:, 0]
    for i in range(1, a.shape[1]):
        out += a[:, i] * b[:, i]
    return out
