"""A reactive wander controller: drive ahead, turn toward open space when something is close.

It needs no map or localisation, so it can show a world before the navigator is involved.
"""

from __future__ import annotations

import numpy as np

from fdd.angles import wrap_angle
from fdd.config import PreviewConfig


def wander_command(
    ranges: np.ndarray, bearings: np.ndarray, cfg: PreviewConfig
) -> tuple[float, float]:
    """Body command (v m/s, w rad/s) from one scan.

    Parameters
    ----------
    ranges : (N,) float array, m; invalid beams hold a value beyond the sensor's range.
    bearings : (N,) float array, rad; beam directions in the base frame (0 = ahead).
    """
    b = wrap_angle(bearings)
    clear_ahead = float(ranges[np.abs(b) < cfg.front_half_angle].min())
    capped = np.minimum(ranges, cfg.open_range)
    left = capped[(b > 0) & (b < np.pi / 2)].mean()
    right = capped[(b < 0) & (b > -np.pi / 2)].mean()
    if clear_ahead < cfg.safe_distance:
        return 0.0, cfg.turn_rate if left >= right else -cfg.turn_rate
    return cfg.speed, cfg.turn_rate * float(left - right) / (2 * cfg.open_range)
