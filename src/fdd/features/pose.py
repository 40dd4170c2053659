"""Pose, localisation and uncertainty: TF kinematics, AMCL estimates, particle statistics,
covariance trace and confidence."""

from __future__ import annotations

import numpy as np

from fdd.features.base import Batch, skew, slope_i
from fdd.features.registry import feature, register_stats
from fdd.se2 import wrap_angle

F = "pose"
ALL = ("mean", "std", "min", "max", "slope")


@feature("tf_x_skew", F, "skew(TF x), odom frame", predecessor=True)
def tf_x_skew(b: Batch) -> np.ndarray:
    return skew(b["tf_x"])


@feature("tf_y_skew", F, "skew(TF y), odom frame", predecessor=True)
def tf_y_skew(b: Batch) -> np.ndarray:
    return skew(b["tf_y"])


@feature("tf_x_std", F, "std(TF x)", predecessor=True)
def tf_x_std(b: Batch) -> np.ndarray:
    return b["tf_x"].std(axis=1)


@feature("tf_y_std", F, "std(TF y)")
def tf_y_std(b: Batch) -> np.ndarray:
    return b["tf_y"].std(axis=1)


@feature("tf_speed_mean_expert", F, predecessor=True)
def tf_speed_mean(b: Batch) -> np.ndarray:
    """mean of s = sqrt(dx/dt^2 + dy/dt^2), TF, numpy gradient"""
    return b.tf_speed.mean(axis=1)


@feature("tf_speed_std_expert", F, "std of the TF speed s", predecessor=True)
def tf_speed_std(b: Batch) -> np.ndarray:
    return b.tf_speed.std(axis=1)


@feature("tf_dyaw_abs_max", F, "max |d unwrap(TF yaw) / dt|", predecessor=True)
def tf_dyaw_abs_max(b: Batch) -> np.ndarray:
    return np.abs(b.tf_dyaw).max(axis=1)


@feature("amcl_y_mean_expert", F, "mean(AMCL y): an absolute map position", predecessor=True)
def amcl_y_mean(b: Batch) -> np.ndarray:
    return b["amcl_y"].mean(axis=1)


@feature("particle_uncertainty_mean_expert", F, predecessor=True)
def uncertainty_mean(b: Batch) -> np.ndarray:
    """mean of u = particle std x + std y + std yaw (m + rad)"""
    return b.uncertainty.mean(axis=1)


@feature("particle_uncertainty_slope_expert", F, "Slope_i(u)", predecessor=True)
def uncertainty_slope(b: Batch) -> np.ndarray:
    return slope_i(b.uncertainty)


@feature("particle_uncertainty_cv", F, "std(u) / (mean(u) + 1e-10)", predecessor=True)
def uncertainty_cv(b: Batch) -> np.ndarray:
    u = b.uncertainty
    return u.std(axis=1) / (u.mean(axis=1) + 1e-10)


@feature("particle_count_std_expert", F, "std(particle count)", predecessor=True)
def particle_count_std(b: Batch) -> np.ndarray:
    return b["particle_count"].std(axis=1)


@feature("composite_health", F, predecessor=True)
def composite_health(b: Batch) -> np.ndarray:
    """mean of 1/(1 + mean |wrap(TF yaw - AMCL yaw)|), 1/(1 + mean particle std yaw) and 1/(1 +
    mean amcl_cov_trace); yaws compared in the map frame"""
    parts = (
        1 / (1 + np.abs(b.dyaw).mean(axis=1)),
        1 / (1 + b["particle_std_yaw"].mean(axis=1)),
        1 / (1 + b["amcl_cov_trace"].mean(axis=1)),
    )
    return sum(parts) / 3


register_stats("tf_speed", F, "the TF speed s (m/s)", lambda b: b.tf_speed, ("min", "max", "slope"))
register_stats(
    "tf_dyaw", F, "the TF yaw rate (rad/s)", lambda b: b.tf_dyaw, ("mean", "std", "absmean")
)
register_stats(
    "tf_accel",
    F,
    "the TF speed's time derivative (m/s^2)",
    lambda b: np.gradient(b.tf_speed, axis=1) / np.gradient(b.t, axis=1),
    ("std", "absmax"),
)
register_stats(
    "amcl_speed", F, "the AMCL pose speed (m/s)", lambda b: b.amcl_speed, ("mean", "std", "max")
)
register_stats(
    "amcl_step",
    F,
    "the AMCL pose's jump between samples (m)",
    lambda b: np.hypot(np.diff(b["amcl_x"], axis=1), np.diff(b["amcl_y"], axis=1)),
    ("mean", "max"),
)
register_stats("amcl_x", F, "AMCL x (map)", lambda b: b["amcl_x"], ("mean", "std"))
register_stats("amcl_y", F, "AMCL y (map)", lambda b: b["amcl_y"], ("std",))
register_stats("amcl_cov_trace", F, "amcl_cov_trace", lambda b: b["amcl_cov_trace"], ALL)
register_stats(
    "amcl_cov_log",
    F,
    "log(amcl_cov_trace + 1e-10)",
    lambda b: np.log(b["amcl_cov_trace"] + 1e-10),
    ("mean", "slope"),
)
register_stats("amcl_cov_xy", F, "amcl_cov_xy", lambda b: b["amcl_cov_xy"], ("mean", "absmax"))
register_stats("particle_uncertainty", F, "u", lambda b: b.uncertainty, ("std", "max", "min"))
for _axis in ("x", "y", "yaw"):
    register_stats(
        f"particle_std_{_axis}",
        F,
        f"particle std {_axis}",
        lambda b, a=_axis: b[f"particle_std_{a}"],
        ("mean", "max", "slope"),
    )
register_stats(
    "particle_std_xy",
    F,
    "sqrt(particle std x^2 + std y^2)",
    lambda b: np.hypot(b["particle_std_x"], b["particle_std_y"]),
    ("mean", "max", "slope"),
)
register_stats(
    "particle_count", F, "particle count", lambda b: b["particle_count"], ("mean", "max", "slope")
)
register_stats("n_eff", F, "n_eff", lambda b: b["n_eff"], ("mean", "min", "std"))
register_stats(
    "n_eff_ratio",
    F,
    "n_eff / particle count",
    lambda b: b["n_eff"] / np.maximum(b["particle_count"], 1),
    ("mean", "min"),
)
register_stats("n_clusters", F, "clusters", lambda b: b["n_clusters"], ("mean", "max", "std"))
register_stats("amcl_updated", F, "the filter-update flag", lambda b: b["amcl_updated"], ("mean",))
register_stats(
    "particle_amcl_dist",
    F,
    "||particle mean - AMCL pose|| (m)",
    lambda b: np.hypot(b["particle_mean_x"] - b["amcl_x"], b["particle_mean_y"] - b["amcl_y"]),
    ("mean", "max"),
)
register_stats(
    "particle_amcl_yaw_diff",
    F,
    "|wrap(particle mean yaw - AMCL yaw)| (rad)",
    lambda b: np.abs(wrap_angle(b["particle_mean_yaw"] - b["amcl_yaw"])),
    ("mean", "max"),
)
register_stats(
    "nav_recovery",
    F,
    "the share of samples in spin or back-up recovery",
    lambda b: b["nav_recovery"],
    ("mean",),
)
register_stats(
    "imu_acc_z", F, "IMU acceleration z (m/s^2)", lambda b: b["imu_acc_z"], ("mean", "std")
)
register_stats(
    "imu_acc_xy",
    F,
    "|IMU acceleration x, y| (m/s^2)",
    lambda b: np.hypot(b["imu_acc_x"], b["imu_acc_y"]),
    ("mean", "std", "max"),
)
register_stats(
    "amcl_dyaw",
    F,
    "the AMCL yaw rate (rad/s)",
    lambda b: np.gradient(np.unwrap(b["amcl_yaw"], axis=1), axis=1) / np.gradient(b.t, axis=1),
    ("mean", "std", "absmax"),
)
register_stats("tf_x", F, "TF x (odom)", lambda b: b["tf_x"], ("range",))
register_stats("tf_y", F, "TF y (odom)", lambda b: b["tf_y"], ("range",))
register_stats("amcl_cov_xx", F, "amcl_cov_xx", lambda b: b["amcl_cov_xx"], ("mean", "max"))
register_stats("amcl_cov_yy", F, "amcl_cov_yy", lambda b: b["amcl_cov_yy"], ("mean", "max"))
register_stats("n_clusters_trend", F, "clusters", lambda b: b["n_clusters"], ("slope",))
register_stats(
    "imu_gyro_z", F, "IMU gyro z (rad/s)", lambda b: b["imu_gyro_z"], ("mean", "std", "absmax")
)
register_stats(
    "imu_acc_x", F, "IMU acceleration x (m/s^2)", lambda b: b["imu_acc_x"], ("mean", "std")
)
