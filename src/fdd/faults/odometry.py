"""Faults of the published odom -> base_link: the paper's IMU drift (section III-E) and three
physical ones (an accelerometer bias and a gyro bias fused by dead reckoning, one wheel's
encoder scale); each a pure function, its parameter model and its ``FaultType`` entry.

The paper's drift puts 0.5 a t^2 along the *current* heading, so it swings sideways when the
robot turns (docs/faults.md). The physical faults integrate their error along the path: the
published pose never jumps, and its speed stays the robot's plus the error's growth rate.
Each ON phase starts from zero error, as a filter reset at the fault's onset would.

An IMU bias reaches the published pose only where a filter fuses the IMU into it
(``fused: true``, the default and these faults' first model). Stretch's driver publishes the
wheels' odometry alone (stretch_core's stretch_driver, from stretch_body's base), so with
``fused: false`` the bias is in the IMU's readings only, and only a cross-check against the
other sensors finds it (``fdd.features.redundancy``). Magnitudes are also recorded as
multiples of the profile's specification for them (``FaultType.spec``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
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


_GAP = 0.5  # s without a call: a new ON phase, integration restarts from zero error


@dataclass
class DeadReckoning:
    """The faulty estimate carried from sample to sample: the last true pose and time, the
    published pose, and the velocity error (m/s, odom frame) an accelerometer bias builds."""

    t: float = -np.inf
    last: np.ndarray = field(default_factory=lambda: np.zeros(3))
    out: np.ndarray = field(default_factory=lambda: np.zeros(3))
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(2))


def _restart(pose: np.ndarray, t: float, state: DeadReckoning) -> bool:
    """Start a phase at ``pose`` when the last call is more than ``_GAP`` s old."""
    if t - state.t <= _GAP:
        return False
    state.t, state.last, state.out = t, pose.copy(), pose.copy()
    state.velocity = np.zeros(2)
    return True


def accel_bias(pose: np.ndarray, t: float, bias: float, state: DeadReckoning) -> np.ndarray:
    """A body-x accelerometer bias ``bias`` (m/s^2) double-integrated into the pose.

    The bias is rotated into the odom frame by the published heading at each step and
    integrated twice (semi-implicit Euler): the error grows as about 0.5 b t^2 while driving
    straight and bends with the heading, never jumping at a turn.
    """
    if _restart(pose, t, state):
        return pose
    dt = t - state.t
    yaw = float(state.out[2])
    state.velocity = state.velocity + bias * dt * np.array([math.cos(yaw), math.sin(yaw)])
    error = state.out[:2] - state.last[:2] + state.velocity * dt
    state.t, state.last = t, pose.copy()
    state.out = np.array([pose[0] + error[0], pose[1] + error[1], pose[2]])
    return state.out


def reintegrate(
    pose: np.ndarray, t: float, state: DeadReckoning, *, yaw_rate: float = 0.0,
    right_scale: float = 0.0, wheelbase: float = 1.0,
) -> np.ndarray:  # fmt: skip
    """The pose dead-reckoned again from the true increments, with a heading-rate error
    ``yaw_rate`` (rad/s, a gyro bias) or the right wheel's distance scaled by
    ``1 + right_scale`` (an encoder fault: ``wheelbase`` m turns it into a heading error)."""
    if _restart(pose, t, state):
        return pose
    dt = t - state.t
    th = float(state.last[2])
    dx, dy = pose[0] - state.last[0], pose[1] - state.last[1]
    forward = math.cos(th) * dx + math.sin(th) * dy
    side = -math.sin(th) * dx + math.cos(th) * dy
    dth = float(pose[2] - state.last[2])
    if right_scale:
        extra = right_scale * (forward + dth * wheelbase / 2)
        forward, dth = forward + extra / 2, dth + extra / wheelbase
    dth += yaw_rate * dt
    heading = float(state.out[2])
    c, s = math.cos(heading), math.sin(heading)
    state.out = state.out + np.array([c * forward - s * side, s * forward + c * side, dth])
    state.t, state.last = t, pose.copy()
    return state.out


class AccelBias(FaultSpec):
    type: Literal["accel_bias"]
    bias: Magnitude  # m/s^2 along base_link x
    fused: bool = True  # the published odometry dead-reckons it; False: the IMU's reading only


class GyroBias(FaultSpec):
    type: Literal["gyro_bias"]
    bias: Magnitude  # rad/s about base_link z
    fused: bool = True  # the published heading integrates it; False: the IMU's reading only


class EncoderScale(FaultSpec):
    type: Literal["encoder_scale"]
    scale: Magnitude  # the right wheel's distance is (1 + scale) times the true one


PAPER_TYPES = (
    FaultType(
        ImuDrift, "ACC_Fault", "accel", "m/s^2", "odometry",
        lambda pose, t, f, c: imu_drift(pose, t, f.magnitude, f.spec.warmup),
    ),
)  # fmt: skip

PHYSICAL_TYPES = (
    FaultType(
        AccelBias, "Accel_Bias", "bias", "m/s^2", "odometry",
        lambda pose, t, f, c: accel_bias(pose, t, f.magnitude, f.state) if f.spec.fused else pose,
        new_state=DeadReckoning,
        imu=lambda acc, gyro, f: (acc + np.array([f.magnitude, 0.0, 0.0]), gyro),
        spec="imu.acc_bias_std",
    ),
    FaultType(
        GyroBias, "Gyro_Bias", "bias", "rad/s", "odometry",
        lambda pose, t, f, c: (
            reintegrate(pose, t, f.state, yaw_rate=f.magnitude) if f.spec.fused else pose
        ),
        new_state=DeadReckoning,
        imu=lambda acc, gyro, f: (acc, gyro + np.array([0.0, 0.0, f.magnitude])),
        spec="imu.gyro_bias_std",
    ),
    FaultType(
        EncoderScale, "Encoder_Scale", "scale", "", "odometry",
        lambda pose, t, f, c: reintegrate(pose, t, f.state, right_scale=f.magnitude,
                                          wheelbase=c.wheelbase),
        new_state=DeadReckoning,
        spec="odometry.wheel_ratio_std",
    ),
)  # fmt: skip
