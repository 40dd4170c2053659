"""Sensor disagreement, residuals and drift: TF - AMCL differences and distances, drift rates,
cumulative bias and CUSUM. TF is taken into the map frame first (see ``base``)."""

from __future__ import annotations

import numpy as np

from fdd.features.base import EPS, Batch, slope_i, slope_t
from fdd.features.registry import feature, register_stats
from fdd.se2 import wrap_angle

F = "residual"
ALL = ("mean", "std", "min", "max", "slope")


@feature("tf_amcl_x_drift_rate", F, "Slope_i(TF x - AMCL x), map frame", predecessor=True)
def x_drift_rate(b: Batch) -> np.ndarray:
    return slope_i(b.dx)


@feature("tf_amcl_y_drift_rate", F, "Slope_i(TF y - AMCL y), map frame")
def y_drift_rate(b: Batch) -> np.ndarray:
    return slope_i(b.dy)


@feature("pos_drift_per_dist", F, predecessor=True)
def drift_per_dist(b: Batch) -> np.ndarray:
    """(d[T-1] - d[0]) / (sum_k s_k dt_k + 1e-10), d = ||TF - AMCL||, s the TF speed; the distance
    driven is floored at 1 cm so a standing robot cannot explode it"""
    driven = (b.tf_speed[:, :-1] * b.dt).sum(axis=1)
    return (b.dist[:, -1] - b.dist[:, 0]) / np.maximum(driven, 0.01)


@feature("tf_amcl_yaw_diff_slope", F, "Slope_t(|wrap(TF yaw - AMCL yaw)|)", predecessor=True)
def yaw_diff_slope(b: Batch) -> np.ndarray:
    return slope_t(np.abs(b.dyaw), b.t)


@feature("tf_amcl_pos_diff_slope_expert", F, "Slope_i(d)", predecessor=True)
def pos_diff_slope(b: Batch) -> np.ndarray:
    return slope_i(b.dist)


@feature("tf_amcl_x_mag_mean", F, "mean |TF x - AMCL x|", predecessor=True)
def x_mag_mean(b: Batch) -> np.ndarray:
    return np.abs(b.dx).mean(axis=1)


@feature("tf_amcl_y_mag_mean", F, "mean |TF y - AMCL y|", predecessor=True)
def y_mag_mean(b: Batch) -> np.ndarray:
    return np.abs(b.dy).mean(axis=1)


@feature("tf_amcl_y_diff_std_expert", F, "std(TF y - AMCL y)", predecessor=True)
def y_diff_std(b: Batch) -> np.ndarray:
    return b.dy.std(axis=1)


@feature("tf_amcl_x_diff_std", F, "std(TF x - AMCL x)")
def x_diff_std(b: Batch) -> np.ndarray:
    return b.dx.std(axis=1)


@feature("drift_ramp_phase", F, predecessor=True)
def ramp_phase(b: Batch) -> np.ndarray:
    """|sin(arg rfft(d)[1])|: phase of d's first harmonic"""
    c = np.fft.rfft(b.dist, axis=1)[:, 1]
    return np.where(np.abs(c) < EPS, 0.0, np.abs(np.sin(np.angle(c))))


@feature("tf_amcl_dist_diff_abs_mean", F, "mean |d[k] - d[k-1]|", predecessor=True)
def dist_diff_abs(b: Batch) -> np.ndarray:
    return np.abs(np.diff(b.dist, axis=1)).mean(axis=1)


@feature("sensor_delta_mean", F, predecessor=True)
def sensor_delta(b: Batch) -> np.ndarray:
    """mean of five deltas: mean |diff(scan mean range)|, mean |diff s|, mean |diff v_lag|, mean
    |diff w_lag|, mean |diff AMCL speed|"""
    parts = [b.scan_mean, b.tf_speed, b.v_lag, b.w_lag, b.amcl_speed]
    return np.mean([np.abs(np.diff(p, axis=1)).mean(axis=1) for p in parts], axis=0)


@feature("tf_amcl_dist_cumsum", F, "sum_k d_k dt_k (m s): accumulated disagreement")
def dist_cumsum(b: Batch) -> np.ndarray:
    return (b.dist[:, 1:] * b.dt).sum(axis=1)


@feature("tf_amcl_dist_cusum", F)
def dist_cusum(b: Batch) -> np.ndarray:
    """max of the one-sided CUSUM of d increments: S_k = max(0, S_(k-1) + diff d_k - mean diff d)"""
    inc = np.diff(b.dist, axis=1)
    dev = inc - inc.mean(axis=1, keepdims=True)
    # The running max(0, ...) recursion, vectorised: S_k = C_k - min(0, min_{j<=k} C_j).
    c = np.cumsum(dev, axis=1)
    s = c - np.minimum(0.0, np.minimum.accumulate(c, axis=1))
    return s.max(axis=1)


@feature("tf_amcl_dist_growth", F, "(d[T-1] - d[0]) / (t[T-1] - t[0]) (m/s)")
def dist_growth(b: Batch) -> np.ndarray:
    return (b.dist[:, -1] - b.dist[:, 0]) / np.maximum(b.t[:, -1] - b.t[:, 0], EPS)


@feature("tf_amcl_heading_bias", F, "mean of (TF - AMCL) projected on the TF heading (m)")
def heading_bias(b: Batch) -> np.ndarray:
    yaw = b.tf_map[2]
    return (b.dx * np.cos(yaw) + b.dy * np.sin(yaw)).mean(axis=1)


@feature("tf_amcl_lateral_bias", F, "mean of (TF - AMCL) across the TF heading (m)")
def lateral_bias(b: Batch) -> np.ndarray:
    yaw = b.tf_map[2]
    return (-b.dx * np.sin(yaw) + b.dy * np.cos(yaw)).mean(axis=1)


@feature("map_correction_step_max", F)
def correction_step(b: Batch) -> np.ndarray:
    """max jump of map -> odom between samples: max ||diff(AMCL-implied map pose - TF)|| (m)"""
    return np.hypot(np.diff(b.dx, axis=1), np.diff(b.dy, axis=1)).max(axis=1)


register_stats(
    "tf_amcl_dist", F, "d = ||TF - AMCL|| (m)", lambda b: b.dist, (*ALL, "last", "range")
)
register_stats(
    "tf_amcl_yaw_diff",
    F,
    "|wrap(TF yaw - AMCL yaw)| (rad)",
    lambda b: np.abs(b.dyaw),
    ("mean", "max", "std"),
)
register_stats("tf_amcl_x_diff", F, "TF x - AMCL x (m)", lambda b: b.dx, ("mean", "last"))
register_stats("tf_amcl_y_diff", F, "TF y - AMCL y (m)", lambda b: b.dy, ("mean", "last"))
register_stats(
    "tf_amcl_speed_diff",
    F,
    "TF speed - AMCL speed (m/s)",
    lambda b: b.tf_speed - b.amcl_speed,
    ("mean", "std", "absmax"),
)
register_stats(
    "particle_tf_dist",
    F,
    "||particle mean - TF|| in the map frame (m)",
    lambda b: np.hypot(b["particle_mean_x"] - b.tf_map[0], b["particle_mean_y"] - b.tf_map[1]),
    ("mean", "max", "slope"),
)
register_stats(
    "map_tf_dist",
    F,
    "||map pose the navigator uses - TF in the map frame|| (m): map -> odom's correction",
    lambda b: np.hypot(b["map_x"] - b.tf_map[0], b["map_y"] - b.tf_map[1]),
    ("mean", "max", "slope"),
)
register_stats(
    "dist_per_uncertainty",
    F,
    "d / (u + 1e-3): disagreement in units of particle spread",
    lambda b: b.dist / (b.uncertainty + 1e-3),
    ("mean", "max"),
)
register_stats(
    "tf_amcl_yaw_bias",
    F,
    "wrap(TF yaw - AMCL yaw) (rad), signed",
    lambda b: b.dyaw,
    ("mean", "slope"),
)
register_stats(
    "map_tf_yaw_diff",
    F,
    "|wrap(map yaw - TF yaw in the map frame)| (rad): map -> odom's rotation",
    lambda b: np.abs(wrap_angle(b["map_yaw"] - b.tf_map[2])),
    ("mean", "max"),
)
