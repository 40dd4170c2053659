"""A reactive wander controller: drive ahead, turn toward open space when something is close.

It needs no map or localisation, so it can show a world before the navigator is involved.
"""

from __future__ import annotations

import numpy as np

from fdd.se2 import wrap_angle
from fdd.config import PreviewConfig


class Wander:
    """Body commands from single scans; beam sectors are fixed, so they are computed once.

    Parameters
    ----------
    bearings : (N,) float array, rad; beam directions in the base frame (0 = ahead).
    """

    def __init__(self, bearings: np.ndarray, cfg: PreviewConfig):
        b = wrap_angle(bearings)
        self.cfg = cfg
        self._ahead = np.abs(b) < cfg.front_half_angle
        self._left = (b > 0) & (b < np.pi / 2)
        self._right = (b < 0) & (b > -np.pi / 2)

    def command(self, ranges: np.ndarray) -> tuple[float, float]:
        """(v m/s, w rad/s) from ranges (N,) in m; invalid beams hold a value beyond range."""
        cfg = self.cfg
        clear_ahead = float(ranges[self._ahead].min())
        capped = np.minimum(ranges, cfg.open_range)
        left = float(capped[self._left].mean())
        right = float(capped[self._right].mean())
        if clear_ahead < cfg.safe_distance:
            return 0.0, cfg.turn_rate if left >= right else -cfg.turn_rate
        return cfg.speed, cfg.turn_rate * (left - right) / (2 * cfg.open_range)
