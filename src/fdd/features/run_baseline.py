"""Each residual's run baseline and CUSUMs, row by row in one compiled pass (``motion``).

A sequential loop in a fixed order: blocks continued from the carried history give the bytes
of one pass over the run, and no machine sums in another order.
"""

from __future__ import annotations

import numba
import numpy as np

NOISE_PER_DIFF = float(np.sqrt(np.pi) / 2)  # white noise s: mean |first diff| = 2 s / sqrt(pi)


@numba.njit(cache=True)
def baseline_pass(r, h, min_history, slack, out):  # pragma: no cover (compiled)
    """Row by row, in order: each row's baseline (count and mean of the valid rows before it)
    and the two-sided CUSUM after it, continuing the history ``h`` (updated in place):
    count, sum about the anchor, anchor, sum and count of |first differences|, last value,
    CUSUM up, CUSUM down."""
    for i in range(len(r)):
        n, mean = h[0], h[2] + h[1] / h[0] if h[0] > 0 else 0.0
        out[i, 0], out[i, 1] = n, mean
        x = r[i]
        if np.isfinite(x):
            if n >= min_history and h[4] > 0:
                # Noise from first differences: a level shift moves one difference only.
                scale = NOISE_PER_DIFF * h[3] / h[4]
                z = (x - mean) / max(scale, 1e-12)
                h[6] = max(0.0, h[6] + z - slack)
                h[7] = max(0.0, h[7] - z - slack)
            if h[0] == 0:
                h[2] = x
            else:
                h[3] += abs(x - h[5])
                h[4] += 1
            h[0] += 1
            h[1] += x - h[2]
            h[5] = x
        out[i, 2], out[i, 3] = h[6], h[7]
