"""Planar poses (x m, y m, yaw rad) and angles: one set of rules for every frame change."""

from __future__ import annotations

import math

import numpy as np


def wrap_angle(a: np.ndarray | float) -> np.ndarray | float:
    """Angles (rad) wrapped to [-pi, pi)."""
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def compose(a, b) -> np.ndarray:
    """The pose ``b`` (given in frame ``a``) expressed in ``a``'s parent frame: a (+) b."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return np.array([a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], a[2] + b[2]])


def inverse(a) -> np.ndarray:
    """The pose whose composition with ``a`` is the identity."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return np.array([-c * a[0] - s * a[1], s * a[0] - c * a[1], -a[2]])


def compose_many(a, b: np.ndarray) -> np.ndarray:
    """``a (+) b_i`` for every row of ``b`` (N, 3)."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return np.column_stack(
        [a[0] + c * b[:, 0] - s * b[:, 1], a[1] + s * b[:, 0] + c * b[:, 1], a[2] + b[:, 2]]
    )


def compose_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a_i (+) b_i`` row by row (both (N, 3))."""
    c, s = np.cos(a[:, 2]), np.sin(a[:, 2])
    return np.column_stack(
        [
            a[:, 0] + c * b[:, 0] - s * b[:, 1],
            a[:, 1] + s * b[:, 0] + c * b[:, 1],
            a[:, 2] + b[:, 2],
        ]
    )


def inverse_rows(a: np.ndarray) -> np.ndarray:
    """``inverse`` of every row of ``a`` (N, 3)."""
    c, s = np.cos(a[:, 2]), np.sin(a[:, 2])
    return np.column_stack([-c * a[:, 0] - s * a[:, 1], s * a[:, 0] - c * a[:, 1], -a[:, 2]])


def quaternion_yaw(w, x, y, z):
    """Yaw (rad, in (-pi, pi]) of rotations given as quaternions (arrays or numbers), their
    roll and pitch ignored (REP 103)."""
    return np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
