"""What the closed loop asks of a fault model, and the Normal class."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

NORMAL = "Normal"
UNKNOWN = "Unknown"  # no sample's label: the class of an alarm for a fault unlike every trained one


@dataclass(frozen=True)
class SampleLabel:
    label: str  # the class of the sample
    labels: tuple[str, ...]  # every class active at the sample (empty when Normal)
    magnitude: float  # the labelled fault's magnitude in its own unit; 0 when Normal


NORMAL_LABEL = SampleLabel(NORMAL, (), 0.0)


class FaultModel(Protocol):
    """Transforms the raw scan, the published odometry and the IMU's readings, and labels
    each sample."""

    def scan(self, ranges: np.ndarray, angles: np.ndarray, t: float) -> np.ndarray: ...

    def odometry(self, pose: np.ndarray, t: float) -> np.ndarray: ...

    def imu(self, acc: np.ndarray, gyro: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]: ...

    def label(self, t: float) -> SampleLabel: ...

    def episodes(self, end: float) -> list[dict]: ...


class NoFault:
    """The Normal class: sensors and odometry pass through unchanged."""

    def scan(self, ranges: np.ndarray, angles: np.ndarray, t: float) -> np.ndarray:
        return ranges

    def odometry(self, pose: np.ndarray, t: float) -> np.ndarray:
        return pose

    def imu(self, acc: np.ndarray, gyro: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
        return acc, gyro

    def label(self, t: float) -> SampleLabel:
        return NORMAL_LABEL

    def episodes(self, end: float) -> list[dict]:
        return []
