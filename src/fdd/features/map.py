"""The scan against the map: a radial offset's geometric signature (``scan_map``), and the
apparent circling of the pose estimate while the robot turns in place.

Everything here reads what a deployed robot has: the map, the laser's mount, the scan and the
pose the navigator uses (map -> odom composed with the published odometry).
"""

from __future__ import annotations

import numpy as np

from fdd.features.base import Batch
from fdd.features.registry import feature, register_stats
from fdd.features.scan_map import BEAM_STEP, FIT_TERMS, Residuals

F = "map"
TURN_RATE = 0.3  # rad/s; slower yaw is not a turn
STILL_SPEED = 0.03  # m/s of the TF; faster is driving, not turning in place
MIN_TURN = 0.1  # rad turned in a window below which the radius is 0


def _term(name: str):
    k = FIT_TERMS.index(name)
    return lambda b: b.map_fit.fit[:, k][b.rows]


def _row_mean(b: Batch, key: str, select) -> np.ndarray:
    """(W, T) mean residual per scan over the inlier beams that ``select(theta)`` keeps."""

    def fn(_):
        fit = b.map_fit
        theta = b.scan_map.angles[::BEAM_STEP]
        keep = fit.inlier & select(np.abs(theta))
        return (fit.e * keep).sum(axis=1) / np.maximum(keep.sum(axis=1), 1)

    return b.per_scan("map:" + key, fn)


def _inlier_share(fit: Residuals) -> np.ndarray:
    return np.where(fit.located, fit.inlier.mean(axis=1), np.nan)


def _front_back(b: Batch) -> np.ndarray:
    front = _row_mean(b, "front", lambda a: a < np.pi / 4)
    back = _row_mean(b, "back", lambda a: a > 3 * np.pi / 4)
    return front - back


register_stats(
    "map_offset",
    F,
    "a of the per-scan fit e = a cos(theta) + b sin(theta) + c + delta . g + eps h (m): the "
    "radial offset seen through the pose error",
    _term("cos"),
    ("mean", "median", "std"),
)
register_stats(
    "map_offset_asis",
    F,
    "a of the fit e = a cos(theta) + b sin(theta) + c, the pose taken as AMCL gives it (m)",
    lambda b: b.map_fit.offset_only[b.rows],
    ("mean", "median"),
)
register_stats("map_range_bias", F, "c of the per-scan fit (m)", _term("bias"), ("mean", "median"))
for axis in ("x", "y"):
    register_stats(
        f"map_pose_err_{axis}",
        F,
        f"delta_{axis} of the per-scan fit, laser frame (m)",
        _term("d" + axis),
        ("mean", "std"),
    )
register_stats("map_yaw_err", F, "eps of the per-scan fit (rad)", _term("yaw"), ("mean", "std"))
register_stats(
    "map_fit_rms",
    F,
    "rms of a scan's inlier residuals about its fit (m)",
    lambda b: b.map_fit.fit_rms[b.rows],
    ("mean", "max"),
)
register_stats(
    "map_residual",
    F,
    "mean signed residual e = measured - expected range of a scan's inlier beams (m)",
    lambda b: _row_mean(b, "all", lambda a: a >= 0),
    ("mean", "std"),
)
register_stats(
    "map_residual_front_back",
    F,
    "mean e of the inliers within 45 deg of the laser's x axis minus that of those within 45 "
    "deg of its -x axis (m)",
    _front_back,
    ("mean",),
)
register_stats(
    "map_inlier_frac",
    F,
    "share of a scan's beams whose residual is within 0.5 m of the map at >= 0.3 cos incidence",
    lambda b: b.per_scan("map:inliers", lambda _: _inlier_share(b.map_fit)),
    ("mean", "min"),
)


@feature("turn_apparent_radius", F)
def turn_apparent_radius(b: Batch) -> np.ndarray:
    """sum ||diff map xy|| / sum |diff TF yaw| over the samples turning in place (|yaw rate| >
    0.3 rad/s, TF speed < 0.03 m/s); 0 below 0.1 rad turned (m): a displaced sensor makes the
    estimate circle while odometry says the robot only turns"""
    dt = np.maximum(b.dt, 1e-9)
    dyaw = np.abs(np.diff(np.unwrap(b["tf_yaw"], axis=1), axis=1))
    step = np.hypot(np.diff(b["tf_x"], axis=1), np.diff(b["tf_y"], axis=1))
    turning = (dyaw / dt > TURN_RATE) & (step / dt < STILL_SPEED)
    moved = np.hypot(np.diff(b["map_x"], axis=1), np.diff(b["map_y"], axis=1))
    turned = (dyaw * turning).sum(axis=1)
    radius = (moved * turning).sum(axis=1) / np.maximum(turned, 1e-9)
    return np.where(turned < MIN_TURN, 0.0, radius)
