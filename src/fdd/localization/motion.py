"""Diff-drive odometry motion models (Thrun's sample_motion_model_odometry), by name.

``nav2_diff`` uses the square roots of the alpha-weighted variances as standard deviations
(nav2 DifferentialMotionModel, ROS1 "diff-corrected"); ``ros1_diff`` passes the same
expressions without the square root, as ROS1's default "diff" model does (navigation#20).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fdd.se2 import wrap_angle

_MIN_TRANS = 0.01  # m; below this rot1 is taken as 0 (the heading of a tiny step is noise)


def _backward_symmetric(a: float) -> float:
    """min(|a|, |pi - a|): driving backwards is not a large rotation."""
    a = float(wrap_angle(a))
    return min(abs(a), abs(float(wrap_angle(a - math.pi))))


@dataclass(frozen=True)
class OdometryDelta:
    """One odometry step decomposed into rotate, translate, rotate."""

    rot1: float
    trans: float
    rot2: float

    @classmethod
    def between(cls, old, new) -> OdometryDelta:
        dx, dy = new[0] - old[0], new[1] - old[1]
        trans = math.hypot(dx, dy)
        rot1 = float(wrap_angle(math.atan2(dy, dx) - old[2])) if trans >= _MIN_TRANS else 0.0
        rot2 = float(wrap_angle(new[2] - old[2] - rot1))
        return cls(rot1, trans, rot2)


@dataclass(frozen=True)
class DiffMotionModel:
    alphas: tuple[float, float, float, float]
    sqrt_variances: bool

    def stds(self, delta: OdometryDelta) -> tuple[float, float, float]:
        """Noise std-devs of rot1 (rad), trans (m), rot2 (rad) for this step."""
        a1, a2, a3, a4 = self.alphas
        r1 = _backward_symmetric(delta.rot1)
        r2 = _backward_symmetric(delta.rot2)
        t = delta.trans
        terms = (
            a1 * r1 * r1 + a2 * t * t,
            a3 * t * t + a4 * r1 * r1 + a4 * r2 * r2,
            a1 * r2 * r2 + a2 * t * t,
        )
        if self.sqrt_variances:
            return tuple(math.sqrt(v) for v in terms)
        return terms

    def sample(self, poses: np.ndarray, old, new, rng: np.random.Generator) -> np.ndarray:
        """Move every particle (N, 3) by the odometry step old -> new plus sampled noise."""
        delta = OdometryDelta.between(old, new)
        s1, st, s2 = self.stds(delta)
        n = len(poses)
        rot1 = delta.rot1 - rng.normal(0.0, 1.0, n) * s1
        trans = delta.trans - rng.normal(0.0, 1.0, n) * st
        rot2 = delta.rot2 - rng.normal(0.0, 1.0, n) * s2
        heading = poses[:, 2] + rot1
        out = np.empty_like(poses)
        out[:, 0] = poses[:, 0] + trans * np.cos(heading)
        out[:, 1] = poses[:, 1] + trans * np.sin(heading)
        out[:, 2] = heading + rot2  # particle yaw is never wrapped, as in nav2
        return out


MOTION_MODELS = {
    "nav2_diff": lambda alphas: DiffMotionModel(alphas, sqrt_variances=True),
    "ros1_diff": lambda alphas: DiffMotionModel(alphas, sqrt_variances=False),
}
