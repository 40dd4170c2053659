"""IMU-induced pose drift (paper section III-E), applied to the published odom -> base_link:
the pure function, its parameter model and its ``FaultType`` entry."""

from __future__ import annotations

import math
from typing import Literal

import numpy as np

from fdd.faults.registry import FaultType
from fdd.faults.spec import FaultSpec, Magnitude
from fdd.params import NonNegativeFloat


def drift_distance(t: float, accel: float, warmup: float) -> float:
    """Eq. 6: 0.5 a t^2, t in s from the fault onset; zero during the warm-up (s)."""
    return 0.0 if t < warmup else 0.5 * accel * t * t


def imu_drift(pose: np.ndarray, t: float, accel: float, warmup: float) -> np.ndarray:
    """Eq. 7-8: the pose (x m, y m, yaw rad) shifted by the drift along its current yaw.

    The offset has length d(t) and points along the current heading; it is not integrated
    over the path, so turning swings it (the predecessor's semantics).
    """
    d = drift_distance(t, accel, warmup)
    if d == 0.0:
        return pose
    yaw = float(pose[2])
    return np.array([pose[0] + d * math.cos(yaw), pose[1] + d * math.sin(yaw), pose[2]])


class ImuDrift(FaultSpec):
    type: Literal["imu_drift"]
    accel: Magnitude  # m/s^2, a_x of eq. 6
    warmup: NonNegativeFloat  # s after the onset before the drift starts


FAULT_TYPES = (
    FaultType(
        ImuDrift, "ACC_Fault", "accel", "m/s^2", "odometry",
        lambda pose, t, f, r_inf: imu_drift(pose, t, f.magnitude, f.spec.warmup),
    ),
)  # fmt: skip
