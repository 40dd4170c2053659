"""Command-response consistency and temporal diagnostics: velocity and yaw residuals,
correlations, autocorrelation and slopes. Commands are lagged by one sample, as the
predecessor's: the command acting during a sample is the one sent before it."""

from __future__ import annotations

import numpy as np

from fdd.features.base import Batch, autocorr1, pearson, ratio
from fdd.features.lidar import invalid_frac
from fdd.features.registry import feature, register, register_stats

F = "temporal"
YAW_FLOOR = 0.05  # rad; commanded turns smaller than this do not define a yaw ratio


@feature("tf_dyaw_abs_cmd_ang_corr", F, "Pearson(w_lag[1:], |TF yaw rate|[1:])", predecessor=True)
def dyaw_abs_cmd_corr(b: Batch) -> np.ndarray:
    return pearson(b.w_lag[:, 1:], np.abs(b.tf_dyaw[:, 1:]))


@feature("cmd_ang_tf_dyaw_corr", F, "Pearson(w_lag[1:], TF yaw rate[1:])", predecessor=True)
def cmd_dyaw_corr(b: Batch) -> np.ndarray:
    return pearson(b.w_lag[:, 1:], b.tf_dyaw[:, 1:])


@feature("tf_cmd_yaw_ratio", F, predecessor=True)
def yaw_ratio(b: Batch) -> np.ndarray:
    """|sum diff unwrap(TF yaw)| / max(|sum w_lag dt|, 0.05 rad): the predecessor's ratio with its
    denominator floored (it exploded to 1e8 when the commanded turn was near 0)"""
    turned = np.abs(np.diff(np.unwrap(b["tf_yaw"], axis=1), axis=1).sum(axis=1))
    commanded = (b.w_lag[:, 1:] * b.dt).sum(axis=1)
    return ratio(turned, commanded, YAW_FLOOR)


@feature("tf_ax_cmd_accel_corr", F, predecessor=True)
def ax_cmd_corr(b: Batch) -> np.ndarray:
    """Pearson(a_x[1:], a_cmd[:-1]), a_x = d(dx/dt)/dt of TF"""
    vx = b.tf_vel[0]
    ax = np.gradient(vx, axis=1) / np.gradient(b.t, axis=1)
    return pearson(ax[:, 1:], b.a_cmd[:, :-1])


@feature("cmd_lin_ang_corr", F, "Pearson(v_lag, w_lag)", predecessor=True)
def lin_ang_corr(b: Batch) -> np.ndarray:
    return pearson(b.v_lag, b.w_lag)


@feature("cmd_accel_mean", F, "mean(a_cmd), a_cmd = d v_lag / dt", predecessor=True)
def cmd_accel_mean(b: Batch) -> np.ndarray:
    return b.a_cmd.mean(axis=1)


def _yaw_residual(b: Batch) -> np.ndarray:
    """Per sample: TF yaw change minus the commanded one, diff(unwrap psi) - w_lag dt (rad)."""
    return np.diff(np.unwrap(b["tf_yaw"], axis=1), axis=1) - b.w_lag[:, 1:] * b.dt


@feature("tf_cmd_yaw_residual_mean", F, "mean(diff psi_TF - w_lag dt) (paper eq. 12)")
def yaw_residual_mean(b: Batch) -> np.ndarray:
    return _yaw_residual(b).mean(axis=1)


@feature("tf_cmd_yaw_residual_cumsum", F, "sum(diff psi_TF - w_lag dt) (rad)")
def yaw_residual_cumsum(b: Batch) -> np.ndarray:
    return _yaw_residual(b).sum(axis=1)


def _speed_residual(b: Batch) -> np.ndarray:
    return b.tf_speed - np.abs(b.v_lag)


def _gyro_residual(b: Batch) -> np.ndarray:
    return b["imu_gyro_z"] - b.tf_dyaw


register_stats(
    "tf_cmd_yaw_residual",
    F,
    "diff psi_TF - w_lag dt (rad)",
    _yaw_residual,
    ("std", "absmean", "absmax"),
)
register_stats(
    "tf_cmd_speed_residual",
    F,
    "TF speed - |v_lag| (m/s)",
    _speed_residual,
    ("mean", "std", "absmax", "slope"),
)
register_stats(
    "gyro_tf_yaw_residual",
    F,
    "IMU gyro z - TF yaw rate (rad/s)",
    _gyro_residual,
    ("mean", "std", "absmax"),
)
for _side in ("left", "right"):
    register(
        f"wheel_{_side}_cmd_corr",
        F,
        f"Pearson(measured {_side} wheel rate, commanded {_side} wheel speed)",
        lambda b, s=_side: pearson(b[f"wheel_rate_{s}"], b[f"cmd_wheel_{s}"]),
    )
register_stats(
    "cmd_v", F, "commanded speed v (m/s)", lambda b: b["cmd_v"], ("mean", "std", "slope")
)
register_stats(
    "cmd_w",
    F,
    "commanded yaw rate w (rad/s)",
    lambda b: b["cmd_w"],
    ("mean", "std", "absmean", "slope"),
)
register_stats("cmd_accel", F, "a_cmd (m/s^2)", lambda b: b.a_cmd, ("std", "absmax"))


@feature("cmd_speed_tf_speed_corr", F, "Pearson(|v_lag|, TF speed)")
def speed_corr(b: Batch) -> np.ndarray:
    return pearson(np.abs(b.v_lag), b.tf_speed)


@feature("gyro_tf_dyaw_corr", F, "Pearson(IMU gyro z, TF yaw rate)")
def gyro_corr(b: Batch) -> np.ndarray:
    return pearson(b["imu_gyro_z"], b.tf_dyaw)


@feature("cmd_w_lag_corr_lag2", F, "Pearson(w_lag[:-2], TF yaw rate[2:]): a delayed response")
def lag2_corr(b: Batch) -> np.ndarray:
    return pearson(b.w_lag[:, :-2], b.tf_dyaw[:, 2:])


for _name, _what, _sig in (
    ("tf_amcl_dist_autocorr", "d = ||TF - AMCL||", lambda b: b.dist),
    ("tf_speed_autocorr", "the TF speed", lambda b: b.tf_speed),
    ("lidar_scan_mean_autocorr", "the per-scan mean range", lambda b: b.scan_mean),
    ("particle_uncertainty_autocorr", "u", lambda b: b.uncertainty),
    ("amcl_cov_trace_autocorr", "amcl_cov_trace", lambda b: b["amcl_cov_trace"]),
    (
        "lidar_invalid_frac_autocorr",
        "the per-scan invalid fraction",
        lambda b: b.per_scan("lidar_invalid_frac", lambda _: invalid_frac(b)),
    ),
):
    register(_name, F, f"lag-1 autocorrelation of {_what}", lambda b, s=_sig: autocorr1(s(b)))


@feature("wheel_diff_cmd_corr", F)
def wheel_diff_corr(b: Batch) -> np.ndarray:
    """Pearson(measured right - left wheel rate, commanded right - left wheel speed): turning"""
    measured = b["wheel_rate_right"] - b["wheel_rate_left"]
    return pearson(measured, b["cmd_wheel_right"] - b["cmd_wheel_left"])


@feature("imu_acc_x_cmd_accel_corr", F, "Pearson(IMU acceleration x, a_cmd)")
def imu_cmd_corr(b: Batch) -> np.ndarray:
    return pearson(b["imu_acc_x"], b.a_cmd)


for _name, _what, _sig in (
    ("cmd_v_autocorr", "v_lag", lambda b: b.v_lag),
    ("cmd_w_autocorr", "w_lag", lambda b: b.w_lag),
    ("gyro_autocorr", "the IMU gyro z", lambda b: b["imu_gyro_z"]),
    ("tf_dyaw_autocorr", "the TF yaw rate", lambda b: b.tf_dyaw),
):
    register(_name, F, f"lag-1 autocorrelation of {_what}", lambda b, s=_sig: autocorr1(s(b)))
