"""LiDAR odometry against known motions in an analytic room."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fdd.features.scan_match import base_motion, scan_motion
from fdd.sim.lidar import beam_angles, logged_indices
from tests.analytic import room_scan

ANGLES = beam_angles(2000)[logged_indices(2000, 350)]
RANGE_MAX = 12.0


def scan(pose) -> np.ndarray:
    return room_scan(pose, ANGLES, RANGE_MAX)


def relative(a, b) -> np.ndarray:
    """Pose b in the frame of pose a."""
    c, s = np.cos(a[2]), np.sin(a[2])
    d = np.asarray(b[:2]) - a[:2]
    return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1], b[2] - a[2]])


@settings(max_examples=25, deadline=None)
@given(
    st.floats(2.5, 3.5), st.floats(3.0, 4.5), st.floats(-np.pi, np.pi),
    st.floats(-0.04, 0.04), st.floats(-0.01, 0.01), st.floats(-0.08, 0.08),
)  # fmt: skip
def test_recovers_a_known_motion(x, y, yaw, forward, side, turn):
    start = np.array([x, y, yaw])
    c, s = np.cos(yaw), np.sin(yaw)
    end = start + np.array([forward * c - side * s, forward * s + side * c, turn])
    m = scan_motion(scan(start)[None], scan(end)[None], ANGLES, RANGE_MAX)
    truth = relative(start, end)
    assert m.valid[0]
    # Straight walls sampled every 1 deg: the estimate is exact to the point sampling.
    np.testing.assert_allclose([m.x[0], m.y[0]], truth[:2], atol=2e-3)
    assert abs(m.yaw[0] - truth[2]) < 1e-3


def spin_up():
    """Scans of a base turning faster and faster, to 0.3 rad a scan (3 rad/s at 10 Hz), while
    it creeps 1 cm a scan: its poses and scans."""
    turns = np.r_[np.linspace(0.0, 0.3, 16), np.full(8, 0.3)]
    poses = [np.array([3.0, 4.0, 0.3])]
    for turn in turns:
        p = poses[-1]
        poses.append(p + np.array([0.01 * np.cos(p[2]), 0.01 * np.sin(p[2]), turn]))
    return poses, np.stack([scan(p) for p in poses])


def test_each_pair_starts_from_the_last_trusted_one():
    poses, scans = spin_up()
    m = scan_motion(scans[:-1], scans[1:], ANGLES, RANGE_MAX)
    truth = np.array([relative(a, b) for a, b in itertools.pairwise(poses)])
    assert m.valid.all()
    np.testing.assert_allclose(m.yaw, truth[:, 2], atol=1e-3)
    # Matched from rest, the fast pairs fall outside the first gate's reach and are lost.
    alone = [
        scan_motion(scans[i : i + 1], scans[i + 1 : i + 2], ANGLES, RANGE_MAX) for i in (15, 20)
    ]
    assert not any(a.valid[0] for a in alone)


def test_a_guess_continues_the_pairs_across_calls():
    _, scans = spin_up()
    whole = scan_motion(scans[:-1], scans[1:], ANGLES, RANGE_MAX)
    first = scan_motion(scans[:18], scans[1:19], ANGLES, RANGE_MAX)
    guess = (first.x[-1], first.y[-1], first.yaw[-1])
    rest = scan_motion(scans[18:-1], scans[19:], ANGLES, RANGE_MAX, guess)
    for key in ("x", "y", "yaw", "valid"):
        joined = np.concatenate([getattr(first, key), getattr(rest, key)])
        np.testing.assert_array_equal(joined, getattr(whole, key), err_msg=key)


def test_noisy_scans_stay_within_their_noise():
    rng = np.random.default_rng(0)
    start, end = np.array([3.0, 4.0, 0.5]), np.array([3.03, 4.01, 0.55])
    prev = scan(start) + rng.normal(0, 0.003, (200, len(ANGLES)))
    curr = scan(end) + rng.normal(0, 0.003, (200, len(ANGLES)))
    m = scan_motion(prev, curr, ANGLES, RANGE_MAX)
    truth = relative(start, end)
    assert m.valid.all()
    assert abs(np.mean(m.yaw) - truth[2]) < 2e-4 and np.std(m.yaw) < 2e-3
    assert abs(np.mean(m.x) - truth[0]) < 1e-3 and np.std(m.x) < 3e-3


def test_a_corridor_is_not_trusted():
    """Two parallel walls only: nothing fixes the motion along them."""
    a = ANGLES
    dirs = np.stack([np.cos(a), np.sin(a)], axis=1)
    with np.errstate(divide="ignore"):
        r = np.where(dirs[:, 1] > 0, 1.0 / dirs[:, 1], -1.0 / dirs[:, 1])
    r = np.where(np.abs(dirs[:, 1]) > 0, np.minimum(r, RANGE_MAX), RANGE_MAX)
    m = scan_motion(r[None], r[None], ANGLES, RANGE_MAX)
    assert not m.valid[0]


def test_too_few_returns_are_not_trusted():
    empty = np.full((1, len(ANGLES)), RANGE_MAX)
    assert not scan_motion(empty, empty, ANGLES, RANGE_MAX).valid[0]


@pytest.mark.parametrize("mount", [(0.0, 0.0, 0.0), (-0.05, 0.1, np.pi / 2), (0.2, 0.0, -2.0)])
def test_base_motion_undoes_the_mount(mount):
    base_start, base_end = np.array([3.0, 4.0, 0.2]), np.array([3.02, 4.01, 0.26])

    def laser(b):
        c, s = np.cos(b[2]), np.sin(b[2])
        return np.array([b[0] + c * mount[0] - s * mount[1], b[1] + s * mount[0] + c * mount[1],
                         b[2] + mount[2]])  # fmt: skip

    m = scan_motion(scan(laser(base_start))[None], scan(laser(base_end))[None], ANGLES, RANGE_MAX)
    b = base_motion(m, mount)
    truth = relative(base_start, base_end)
    np.testing.assert_allclose([b.x[0], b.y[0], b.yaw[0]], truth, atol=2e-3)


@settings(max_examples=50, deadline=None)
@given(
    st.lists(st.floats(-3, 3), min_size=9, max_size=9),
    st.lists(st.floats(-1, 1), min_size=3, max_size=3),
)
def test_the_closed_forms_agree_with_lapack(entries, rhs):
    from fdd.features.scan_match import _smallest_eigenvalue, _solve3

    m = np.array(entries).reshape(3, 3)
    a = m @ m.T + 0.1 * np.eye(3)  # symmetric positive definite, as a normal matrix is
    np.testing.assert_allclose(
        _solve3(a, np.array(rhs)), np.linalg.solve(a + 1e-9 * np.eye(3), rhs), rtol=1e-6, atol=1e-9
    )
    assert _smallest_eigenvalue(a) == pytest.approx(np.linalg.eigvalsh(a)[0], rel=1e-6, abs=1e-9)
