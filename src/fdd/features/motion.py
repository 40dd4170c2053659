"""The base's motion as each sensor sees it, row by row, and what the sensors disagree on.

Independent estimates of one motion (reference/redundancy.md): the published odometry (the
wheel encoders: Stretch's driver publishes odom -> base_link from the base's wheel odometry,
stretch_core's stretch_driver), the gyro, the accelerometer, and LiDAR odometry (consecutive
scans matched, ``scan_match``). Row i's values describe the interval from row i - 1 to row i:

    yaw rate      odometry  (tf_yaw_i - tf_yaw_(i-1)) / dt
                  gyro      (g_(i-1) + g_i) / 2, the interval's mean of two samples
                  LiDAR     the matched rotation / dt
    speed         odometry  TF displacement along the interval's mid heading / dt
                  LiDAR     the matched base translation along x / dt
    acceleration  IMU       a_x at row i - 1, the middle of two speed intervals
                  others    (v_i - v_(i-1)) / dt

The residuals are the differences of ``RESIDUALS``. Those of ``STEADY`` are kept on *steady*
rows only: rows whose wheel odometry shows neither a forward acceleration (``STEADY_ACCEL``)
nor a turn (``STEADY_YAW``) over the row and the one before. While the speed changes, the
drive's steps shake the chassis, and an accelerometer sampled at 10 Hz reads that shaking at
the moment of its sample, tens of times the specification's bias (in the simulated base,
-1.78 m/s^2 while it accelerates at 0.3 m/s^2: docs/realism.md). At a steady speed it reads
its bias and its noise alone (a constant-velocity update, as IMU calibration uses). The
same rows keep odometry - gyro yaw rate: in turns and speed changes the wheels slip on their
contacts and two 10 Hz samples straddle a changing rate, while driving straight at a steady
speed that residual is the gyro's noise and bias and a wheel's scale error alone (a row
spread of about 9 mrad/s against 22 on every row in the stretch profile's Normal runs, `python
scripts/residual_noise.py`), so a wheel's 0.6 % scale error (5 mrad/s at cruising speed)
stands out of it.

Each residual also carries its *run baseline*: the
mean of its values over all rows before row i (a recursive estimate, running sums from the
start of the run). A window's residual against its run baseline sees a
change against the unit's own calibration; a run-constant offset (a unit's turn-on bias, its
wheel-diameter mismatch) moves window and baseline alike and cancels.

Rows are processed in blocks with the state carried between them (``MotionState``), so a
``Diagnoser`` pushed one sample at a time computes the same values as extraction over the run
file: every sum is a sequential running sum, continued across blocks.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from fdd.se2 import wrap_angle

RESIDUALS = {  # name: (estimate, estimate) of one quantity, first minus second
    "yaw_gyro_lidar": ("gyro", "lidar"),
    "yaw_odom_lidar": ("odom", "lidar"),
    "yaw_odom_gyro": ("odom", "gyro"),
    "yaw_odom_gyro_steady": ("odom", "gyro"),
    "speed_odom_lidar": ("odom", "lidar"),
    "accel_imu_lidar": ("imu", "lidar"),
    "accel_imu_odom": ("imu", "odom"),
    "accel_imu_odom_steady": ("imu", "odom"),
}
STEADY = frozenset({"yaw_odom_gyro_steady", "accel_imu_odom_steady"})  # kept on steady rows only
STEADY_ACCEL = 0.02  # m/s^2 of the odometry's forward acceleration: 1/15 of Stretch's limit
STEADY_YAW = 0.05  # rad/s of the odometry's yaw rate: a turn of 3 deg/s
INPUTS = ("t", "tf_x", "tf_y", "tf_yaw", "imu_gyro_z", "imu_acc_x")


MIN_HISTORY = 100  # valid rows (10 s) before a baseline's CUSUM starts
# A CUSUM's slack per row, in the residual's row noise: half the shift it is tuned to find
# (Page's k = delta / 2), so a drift below it is ignored. By default a shift of one row noise;
# on steady rows the yaw residual's target is a wheel's scale error at 3x UMBmark's (5 mrad/s
# at cruising speed) in about 9 mrad/s of row noise (`python scripts/residual_noise.py
# data/physical/raw`, the Normal runs): half a row noise.
CUSUM_SLACK = {"yaw_odom_gyro_steady": 0.25}
DEFAULT_SLACK = 0.5


def slack(name: str) -> float:
    """The CUSUM slack of residual ``name``."""
    return CUSUM_SLACK.get(name, DEFAULT_SLACK)


PREFIX = "motion:"  # of every column computed here: no run file has one


def column(name: str) -> str:
    """The per-row column of residual ``name`` (or ``valid``)."""
    return PREFIX + name


def is_motion_column(name: str) -> bool:
    return name.startswith(PREFIX)


def baseline_columns(name: str) -> tuple[str, str, str, str]:
    """The run-baseline columns of residual ``name``: count and mean of the earlier rows, and
    the CUSUMs up and down of the rows against them."""
    return tuple(column(f"{name}:{part}") for part in ("base_n", "base_mean", "up", "down"))


@dataclass
class MotionState:
    """What the next block needs of the rows before it: the last row's inputs, scan and
    speeds, whether it was calm, LiDAR odometry's last trusted motion (where the next pair
    starts), and each residual's history (``run_baseline.baseline_pass``): running count and
    sum (taken about its first value, so a long run's sum of a steady residual loses no
    digits), the running mean of its first differences (its noise), its last value and its
    two CUSUMs."""

    last: dict[str, float] | None = None
    scan: np.ndarray | None = None
    speeds: tuple[float, float] = (np.nan, np.nan)  # odometry, LiDAR (m/s) of the last row
    calm: bool = False  # the last row's odometry neither accelerated nor turned
    guess: tuple[float, float, float] | None = None  # the last pair's laser motion, if trusted
    history: np.ndarray = field(default_factory=lambda: np.zeros((len(RESIDUALS), 8)))


def motion_signals(
    signals, scans: np.ndarray, angles: np.ndarray, laser, range_max: float, state: MotionState
) -> tuple[dict[str, np.ndarray], MotionState]:
    """Per-row residuals, LiDAR odometry's validity and run baselines of a block of
    consecutive rows (``signals``: the run columns, ``scans`` (n, B) m), continuing ``state``."""
    cols = {k: np.asarray(signals[k], dtype=np.float64) for k in INPUTS}
    if not len(cols["t"]):
        raise ValueError("motion_signals needs at least one row")
    if state.last is not None:  # the row before the block, so row 0 has its interval too
        cols = {k: np.concatenate([[state.last[k]], v]) for k, v in cols.items()}
        scans = np.concatenate([state.scan[None], scans])
    m = len(cols["t"]) - 1  # intervals
    dt = np.diff(cols["t"])
    # The compiled kernels are imported here, not with the module: numba takes 0.4 s to import,
    # which every process reading the feature pool (training workers, reports) would pay.
    from fdd.features.run_baseline import baseline_pass
    from fdd.features.scan_match import base_motion, scan_motion

    laser_motion = scan_motion(scans[:-1], scans[1:], angles, range_max, state.guess)
    lidar = base_motion(laser_motion, laser)
    heading = cols["tf_yaw"][:-1] + 0.5 * np.diff(cols["tf_yaw"])
    forward = np.cos(heading) * np.diff(cols["tf_x"]) + np.sin(heading) * np.diff(cols["tf_y"])
    ok = lidar.valid
    yaw = {
        "odom": np.diff(cols["tf_yaw"]) / dt,
        "gyro": 0.5 * (cols["imu_gyro_z"][1:] + cols["imu_gyro_z"][:-1]),
        "lidar": np.where(ok, wrap_angle(lidar.yaw) / dt, np.nan),
    }
    speed = {"odom": forward / dt, "lidar": np.where(ok, lidar.x / dt, np.nan)}
    # Each interval's predecessor's speeds: the carried last row's for the block's first.
    prev_odom = np.concatenate([[state.speeds[0]], speed["odom"][:-1]])
    prev_lidar = np.concatenate([[state.speeds[1]], speed["lidar"][:-1]])
    accel = {
        "imu": cols["imu_acc_x"][:-1],
        "odom": (speed["odom"] - prev_odom) / dt,
        "lidar": (speed["lidar"] - prev_lidar) / dt,
    }
    quantity = {"yaw": yaw, "speed": speed, "accel": accel}
    calm = (np.abs(accel["odom"]) < STEADY_ACCEL) & (np.abs(yaw["odom"]) < STEADY_YAW)
    steady = calm & np.concatenate([[state.calm], calm[:-1]])
    residuals = {}
    for name, (a, b) in RESIDUALS.items():
        q = quantity[name.split("_", 1)[0]]
        r = q[a] - q[b]
        residuals[name] = np.where(steady, r, np.nan) if name in STEADY else r
    if state.last is None:  # the run's first row has no interval
        residuals = {k: np.concatenate([[np.nan], v]) for k, v in residuals.items()}
        ok = np.concatenate([[False], ok])
    out: dict[str, np.ndarray] = {column("valid"): ok.astype(np.float64)}
    history = state.history.copy()
    for k, (name, r) in enumerate(residuals.items()):
        per_row = np.zeros((len(r), 4))
        baseline_pass(np.ascontiguousarray(r), history[k], MIN_HISTORY, slack(name), per_row)
        out[column(name)] = r
        for col, values in zip(baseline_columns(name), per_row.T, strict=True):
            out[col] = values
    last = {k: float(v[-1]) for k, v in cols.items()}
    speeds = (float(speed["odom"][-1]), float(speed["lidar"][-1])) if m else state.speeds
    last_calm = bool(calm[-1]) if m else state.calm
    guess = state.guess
    if m:
        trusted = bool(laser_motion.valid[-1])
        guess = (laser_motion.x[-1], laser_motion.y[-1], laser_motion.yaw[-1]) if trusted else None
    state = MotionState(last, np.array(scans[-1]), speeds, last_calm, guess, history)
    return out, state


def with_motion(signals: dict, scans: np.ndarray, scan_map, range_max: float, state: MotionState):
    """``signals`` with the block's motion columns added, and the state after it; unchanged
    without a ``scan_map`` (the laser's angles and mount), which LiDAR odometry needs."""
    if scan_map is None or not len(scans):
        return signals, state
    cols, state = motion_signals(signals, scans, scan_map.angles, scan_map.laser, range_max, state)
    return signals | cols, state
