"""Cross-checks between the sensors (analytical redundancy): per window, each residual of
``motion.RESIDUALS`` against its run baseline, its trend and its spread, and how often LiDAR
odometry could be trusted.

Which residuals move isolates the sensor (reference/redundancy.md): a gyro bias moves
gyro - LiDAR and odometry - gyro but not odometry - LiDAR; a wheel's scale error moves both
odometry residuals and not gyro - LiDAR, and on steady rows odometry - gyro by its share of
the speed; an accelerometer bias moves the acceleration residuals, and on steady rows
(``motion.STEADY``) nothing else of a healthy base does. No
feature here holds a residual's level itself: a run-constant offset only identifies a unit
(its turn-on bias, its wheels). A level enters only as the change against the
run's own history (``_shift``, and the run's CUSUMs against it); trends and spreads do not
see an offset at all.
"""

from __future__ import annotations

import numpy as np

from fdd.errors import DataContractError
from fdd.features.base import EPS, Batch
from fdd.features.motion import (
    MIN_HISTORY,
    RESIDUALS,
    STEADY,
    baseline_columns,
    column,
    slack,
)
from fdd.features.registry import feature, register

F = "redundancy"
MIN_ROWS = 10  # valid rows a window needs for a statistic; fewer give 0
SE_FLOOR = 1e-6  # of a window mean, in the residual's unit: far below any sensor's noise


def _column(b: Batch, name: str) -> np.ndarray:
    try:
        return b[name]
    except KeyError:
        raise DataContractError(
            "the redundancy features need LiDAR odometry, which needs the laser's beam angles "
            "and mount from the run's map source; this source has none"
        ) from None


def _masked(b: Batch, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A residual's values (W, T) with 0 where undefined, the mask, and valid rows per window."""
    r = _column(b, column(name))
    w = np.isfinite(r)
    return np.where(w, r, 0.0), w, w.sum(axis=1)


def shift(b: Batch, name: str) -> np.ndarray:
    """(window mean - run baseline) in standard errors of the window mean, the baseline the
    mean of all rows before the window; 0 with too little history or too few valid rows.

    The window's own spread scales it, not the baseline's: once a fault has run a while the
    baseline holds some of it, and its spread would grow with the very change it measures."""
    r, _, n = _masked(b, name)
    mean = r.sum(axis=1) / np.maximum(n, 1)
    count, base = (_column(b, c)[:, 0] for c in baseline_columns(name)[:2])
    error = spread(b, name) / np.sqrt(np.maximum(n, 1))
    z = (mean - base) / np.maximum(error, SE_FLOOR)
    return np.where((n >= MIN_ROWS) & (count >= MIN_HISTORY), z, 0.0)


def cusum(b: Batch, name: str, direction: int) -> np.ndarray:
    """The run's CUSUM of the residual against its baseline (``run_baseline.baseline_pass``),
    up (2) or down (3), at the window's last row: evidence of a change accumulated since it
    began."""
    return _column(b, baseline_columns(name)[direction])[:, -1]


def slope(b: Batch, name: str) -> np.ndarray:
    """Least-squares slope per second over the window's valid rows."""
    r, w, n = _masked(b, name)
    t = b.t
    tm = (t * w).sum(axis=1, keepdims=True) / np.maximum(n, 1)[:, None]
    rm = r.sum(axis=1, keepdims=True) / np.maximum(n, 1)[:, None]
    tc = np.where(w, t - tm, 0.0)
    den = (tc * tc).sum(axis=1)
    s = (tc * (r - rm)).sum(axis=1) / np.maximum(den, EPS)
    return np.where(n >= MIN_ROWS, s, 0.0)


def spread(b: Batch, name: str) -> np.ndarray:
    """Standard deviation over the window's valid rows."""
    r, w, n = _masked(b, name)
    mean = r.sum(axis=1) / np.maximum(n, 1)
    var = (np.where(w, r - mean[:, None], 0.0) ** 2).sum(axis=1) / np.maximum(n, 1)
    return np.where(n >= MIN_ROWS, np.sqrt(var), 0.0)


_TEXT = {
    "shift": "(mean over the window - mean of the run's earlier rows) / (std / sqrt(n)) of {r}",
    "slope": "Slope_t of {r} over the window's valid rows",
    "std": "std of {r} over the window's valid rows",
    "cusum_up": "the run's one-sided CUSUM up of {r} against the mean of earlier rows, in its "
    "row noise (mean |first difference| sqrt(pi) / 2), slack {k}, at the window's last row",
    "cusum_down": "the same CUSUM down of {r}",
}
_STATS = {
    "shift": shift,
    "slope": slope,
    "std": spread,
    "cusum_up": lambda b, name: cusum(b, name, 2),
    "cusum_down": lambda b, name: cusum(b, name, 3),
}

for _name, (_a, _b) in RESIDUALS.items():
    _quantity = {"yaw": "yaw rate (rad/s)", "speed": "forward speed (m/s)",
                 "accel": "forward acceleration (m/s^2)"}[_name.split("_", 1)[0]]  # fmt: skip
    _r = f"{_a} - {_b} {_quantity}" + (" on steady rows" if _name in STEADY else "")
    for _stat, _fn in _STATS.items():
        register(
            f"{_name}_{_stat}", F, _TEXT[_stat].format(r=_r, k=slack(_name)),
            lambda b, n=_name, fn=_fn: fn(b, n),
        )  # fmt: skip


@feature("lidar_odometry_valid", F, "share of the window's scan pairs LiDAR odometry trusts")
def lidar_odometry_valid(b: Batch) -> np.ndarray:
    return _column(b, column("valid")).mean(axis=1)
