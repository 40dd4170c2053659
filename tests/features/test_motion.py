"""The sensors' motion estimates and their residuals, on a hand-made drive in an analytic room."""

from __future__ import annotations

import numpy as np
import pytest

from fdd.features.base import Batch
from fdd.features.motion import (
    RESIDUALS,
    STEADY,
    MotionState,
    baseline_columns,
    column,
    motion_signals,
)
from fdd.features.pool import compute, pool
from fdd.sim.lidar import beam_angles, logged_indices
from tests.analytic import room_scan

ANGLES = beam_angles(2000)[logged_indices(2000, 350)]
RANGE_MAX = 12.0
LASER = (0.05, -0.02, 0.1)  # m, m, rad in base_link
DT = 0.1
V, W = 0.2, 0.3  # m/s, rad/s: an arc of radius 0.67 m about (3, 4.67)


def drive(n=300, gyro_bias=0.0, acc_bias=0.0, gyro_step_at=None, step=0.0, noise=0.0):
    """A base on a circular arc at 10 Hz from (3, 4, 0): its TF (the odom frame is the start
    pose), IMU readings with the given biases (and gyro ``noise``, rad/s), and the scans its
    laser sees."""
    t = np.arange(n) * DT
    yaw = W * t
    x, y = 3.0 + V / W * np.sin(yaw), 4.0 + V / W * (1 - np.cos(yaw))
    gyro = W + gyro_bias + np.random.default_rng(0).normal(0.0, noise, n)
    if gyro_step_at is not None:
        gyro[gyro_step_at:] += step
    signals = {
        "t": t, "tf_x": x - 3.0, "tf_y": y - 4.0, "tf_yaw": yaw,
        "imu_gyro_z": gyro, "imu_acc_x": np.full(n, acc_bias),
    }  # fmt: skip
    c, s = np.cos(yaw), np.sin(yaw)
    laser = np.stack([x + c * LASER[0] - s * LASER[1], y + s * LASER[0] + c * LASER[1],
                      yaw + LASER[2]], axis=1)  # fmt: skip
    scans = np.stack([room_scan(p, ANGLES, RANGE_MAX) for p in laser]).astype(np.float32)
    return signals, scans


def straight(acc_bias=0.0, shake=0.0, n=200):
    """A base driving up the room along x = 3 m at 10 Hz: 0.1 m/s^2 to 0.25 m/s (2.5 s), steady
    to 15 s, 0.1 m/s^2 down to rest at 17.5 s, at rest after; its accelerometer reads the
    acceleration plus ``acc_bias`` and, while the speed changes, a shaking of +-``shake``
    alternating row by row (what a stepped drive does to a 10 Hz sample)."""
    t = np.arange(n) * DT
    v = np.clip(np.minimum(0.1 * t, 0.1 * (17.5 - t)), 0.0, 0.25)
    a = np.where(t < 2.5, 0.1, np.where((t >= 15.0) & (t < 17.5), -0.1, 0.0))
    y = 1.0 + np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * DT)])
    ramp = a != 0
    acc = a + acc_bias + np.where(ramp, shake * (-1.0) ** np.arange(n), 0.0)
    yaw = np.full(n, np.pi / 2)
    signals = {
        "t": t, "tf_x": np.zeros(n), "tf_y": y - 1.0, "tf_yaw": yaw,
        "imu_gyro_z": np.zeros(n), "imu_acc_x": acc,
    }  # fmt: skip
    laser = np.stack([3.0 - LASER[1] * np.ones(n), y + LASER[0], yaw + LASER[2]], axis=1)
    scans = np.stack([room_scan(p, ANGLES, RANGE_MAX) for p in laser]).astype(np.float32)
    return signals, scans


def run(signals, scans):
    return motion_signals(signals, scans, ANGLES, LASER, RANGE_MAX, MotionState())[0]


@pytest.fixture(scope="module")
def biased():
    return run(*drive(gyro_bias=0.004, acc_bias=0.03))


def test_each_residual_sees_its_sensor_error(biased):
    mean = {k: np.nanmean(biased[column(k)][2:]) for k in RESIDUALS if k not in STEADY}
    assert mean["yaw_gyro_lidar"] == pytest.approx(0.004, abs=1e-3)
    assert mean["yaw_odom_gyro"] == pytest.approx(-0.004, abs=1e-9)
    assert mean["yaw_odom_lidar"] == pytest.approx(0.0, abs=1e-3)
    assert mean["speed_odom_lidar"] == pytest.approx(0.0, abs=2e-3)
    assert mean["accel_imu_odom"] == pytest.approx(0.03, abs=1e-6)
    assert mean["accel_imu_lidar"] == pytest.approx(0.03, abs=1e-2)
    valid = biased[column("valid")]
    assert valid[1:].all() and not valid[0]


def test_the_first_row_has_no_interval(biased):
    for k in RESIDUALS:
        assert np.isnan(biased[column(k)][0])


def test_baselines_are_the_earlier_rows(biased):
    for k in RESIDUALS:
        n, mean = (biased[c] for c in baseline_columns(k)[:2])
        r = biased[column(k)]
        for i in (0, 1, 2, 57, 299):
            earlier = r[:i][np.isfinite(r[:i])]
            assert n[i] == len(earlier)
            if len(earlier):
                assert mean[i] == pytest.approx(earlier.mean(), rel=1e-9, abs=1e-12)


def test_blocks_give_the_same_bytes_as_one_pass():
    signals, scans = drive(n=120, gyro_bias=0.002)
    whole = run(signals, scans)
    state, parts = MotionState(), []
    for lo, hi in ((0, 1), (1, 2), (2, 37), (37, 38), (38, 120)):
        block = {k: v[lo:hi] for k, v in signals.items()}
        out, state = motion_signals(block, scans[lo:hi], ANGLES, LASER, RANGE_MAX, state)
        parts.append(out)
    for k, v in whole.items():
        np.testing.assert_array_equal(np.concatenate([p[k] for p in parts]), v, err_msg=k)


def test_steady_rows_see_the_accelerometer_bias_alone():
    bias, shake = 0.15, 1.5  # m/s^2: 3x the stretch specification; the stepped drive's shaking
    out = run(*straight(acc_bias=bias, shake=shake))
    steady, every = out[column("accel_imu_odom_steady")], out[column("accel_imu_odom")]
    rows = np.arange(len(steady))
    # Row i reads the IMU at row i - 1 against the speed change over rows i - 2 to i; it is
    # steady once that change and the previous row's are 0: three rows after a ramp ends
    # (rows 25 and 175), and no longer from the row whose IMU sample starts one (150).
    cruising = ((rows >= 28) & (rows <= 150)) | (rows >= 178)
    np.testing.assert_array_equal(np.isfinite(steady), cruising)
    np.testing.assert_allclose(steady[cruising], bias, atol=1e-9)
    np.testing.assert_array_equal(every[cruising], steady[cruising])
    shaken = ((rows >= 2) & (rows <= 25)) | (
        (rows >= 151) & (rows <= 175)
    )  # row 1: no speed before
    assert np.abs(every[shaken] - bias).min() > 1.0  # every row of the shaking is in it


def test_a_turn_is_not_steady(biased):
    assert np.isnan(biased[column("accel_imu_odom_steady")]).all()  # 0.3 rad/s all along


def test_steady_rows_continue_across_blocks():
    signals, scans = straight(acc_bias=0.05, shake=1.0)
    whole = run(signals, scans)
    state, parts = MotionState(), []
    for lo, hi in ((0, 26), (26, 27), (27, 151), (151, 200)):  # cuts at and after a ramp
        block = {k: v[lo:hi] for k, v in signals.items()}
        out, state = motion_signals(block, scans[lo:hi], ANGLES, LASER, RANGE_MAX, state)
        parts.append(out)
    for k, v in whole.items():
        np.testing.assert_array_equal(np.concatenate([p[k] for p in parts]), v, err_msg=k)


def _features(signals, scans, names):
    cols = signals | run(signals, scans)
    rows = np.arange(0, len(scans) - 59, 30)[:, None] + np.arange(60)
    return compute(Batch(cols, scans, rows, (3.0, 4.0, 0.0), RANGE_MAX), names)


def test_a_change_stands_out_and_a_constant_offset_does_not():
    names = ["yaw_gyro_lidar_shift", "yaw_odom_gyro_shift", "yaw_odom_lidar_shift"]
    noise = 0.0035  # rad/s, the stretch profile's gyro
    healthy = _features(*drive(noise=noise), names)
    constant = _features(*drive(gyro_bias=0.02, noise=noise), names)
    stepped = _features(*drive(gyro_step_at=180, step=0.02, noise=noise), names)
    for name in names:  # a bias there from the start moves window and baseline alike
        np.testing.assert_allclose(constant[name], healthy[name], atol=1e-6, err_msg=name)
    # Windows 6-8 start at rows 180-240: after the step, against a baseline mostly before it.
    np.testing.assert_array_equal(stepped["yaw_odom_lidar_shift"], healthy["yaw_odom_lidar_shift"])
    assert np.abs(stepped["yaw_odom_gyro_shift"][:5]).max() < 4  # window 5 straddles the step
    assert (stepped["yaw_odom_gyro_shift"][6:] < -10).all()
    assert (stepped["yaw_gyro_lidar_shift"][6:] > 4).all()


def test_the_run_cusum_grows_after_a_change_only():
    names = ["yaw_odom_gyro_cusum_down", "yaw_odom_gyro_cusum_up", "yaw_odom_lidar_cusum_down"]
    noise = 0.0035
    healthy = _features(*drive(noise=noise), names)
    constant = _features(*drive(gyro_bias=0.02, noise=noise), names)
    stepped = _features(*drive(gyro_step_at=180, step=0.02, noise=noise), names)
    for name in names:  # an offset from the start moves the baseline with it
        np.testing.assert_allclose(constant[name], healthy[name], atol=1e-6, err_msg=name)
    down = stepped["yaw_odom_gyro_cusum_down"]
    # 0.02 rad/s is about 6 row noises: the CUSUM gains about 5.5 a row after the step.
    assert down[:5].max() < 5 and down[6] > 100 and (np.diff(down[6:]) > 100).all()
    assert stepped["yaw_odom_gyro_cusum_up"].max() < 5
    np.testing.assert_array_equal(stepped["yaw_odom_lidar_cusum_down"],
                                  healthy["yaw_odom_lidar_cusum_down"])  # fmt: skip


def test_too_little_history_gives_no_shift():
    f = _features(*drive(n=200, gyro_step_at=0, step=0.02, noise=0.0035), ["yaw_odom_gyro_shift"])
    assert f["yaw_odom_gyro_shift"][:4].tolist() == [0.0] * 4  # window 3 starts at row 90


def test_every_redundancy_feature_is_finite_on_a_drive():
    names = [n for n, f in pool().items() if f.family == "redundancy"]
    values = _features(*drive(n=200), names)
    assert all(np.isfinite(v).all() for v in values.values())


def weaving(n=800, scale_rate=0.0, onset=400, noise=0.005, slip=0.03):
    """A base at a steady 0.25 m/s, 6 s straight and 4 s turning at 0.3 rad/s in turn: its
    odometry's yaw rate the true one plus ``scale_rate`` rad/s from row ``onset`` (a wheel's
    scale error at that speed), its gyro the true one plus white ``noise`` and, while turning,
    the wheels' contact slip as +-``slip`` row by row. The laser sees one scan throughout:
    LiDAR odometry plays no part here."""
    t = np.arange(n) * DT
    w = np.where(t % 10.0 < 6.0, 0.0, W)
    yaw = np.concatenate([[0.0], np.cumsum(w[1:] * DT)])
    odom_yaw = yaw + np.concatenate([[0.0], np.cumsum(np.where(np.arange(1, n) >= onset,
                                                               scale_rate, 0.0) * DT)])  # fmt: skip
    gyro = w + np.random.default_rng(1).normal(0.0, noise, n)
    gyro += np.where(w > 0, slip * (-1.0) ** np.arange(n), 0.0)
    x = np.concatenate([[0.0], np.cumsum(0.25 * np.cos(yaw[:-1]) * DT)])
    y = np.concatenate([[0.0], np.cumsum(0.25 * np.sin(yaw[:-1]) * DT)])
    signals = {"t": t, "tf_x": x, "tf_y": y, "tf_yaw": odom_yaw, "imu_gyro_z": gyro,
               "imu_acc_x": np.zeros(n)}  # fmt: skip
    scan = room_scan((3.0, 4.0, 0.0), ANGLES, RANGE_MAX).astype(np.float32)
    return signals, np.repeat(scan[None], n, axis=0), w


def test_steady_rows_see_a_wheel_scale_error_through_the_turns():
    rate = 0.004  # rad/s: a 3x UMBmark wheel mismatch at 0.25 m/s is about this
    signals, scans, w = weaving(scale_rate=rate)
    out = run(signals, scans)
    steady, every = out[column("yaw_odom_gyro_steady")], out[column("yaw_odom_gyro")]
    rows = np.arange(len(w))
    # Row i spans rows i - 1 to i; steady when it and the row before turn at no rate (row 2:
    # no speed before row 1's to tell its acceleration).
    straight = (w == 0) & (np.roll(w, 1) == 0) & (rows >= 3)
    np.testing.assert_array_equal(np.isfinite(steady), straight)
    np.testing.assert_array_equal(steady[straight], every[straight])
    expected = np.where(rows >= 400, rate, 0.0) - 0.5 * (
        signals["imu_gyro_z"] + np.roll(signals["imu_gyro_z"], 1)
    )
    np.testing.assert_allclose(steady[straight], expected[straight], atol=1e-9)
    # On steady rows 0.004 rad/s is about a row noise (two gyro samples' mean) and the CUSUM
    # gains on it row by row; the turns' slip swamps the every-row residual's noise.
    up_steady, up_every = (out[baseline_columns(k)[2]] for k in ("yaw_odom_gyro_steady",
                                                                   "yaw_odom_gyro"))  # fmt: skip
    assert up_steady[:400].max() < 15 and up_steady[-1] > 100
    assert up_every[-1] < 30
