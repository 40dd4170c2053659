"""LiDAR odometry (``fdd.features.scan_match``) against the simulator's truth and against a
point-to-line ICP on scipy's cKDTree, on a stretch Normal run; and the other estimates' error.

The cKDTree variant is this benchmark's own comparison: nearest neighbours in the older scan's
points, the line through the nearest two, the same gates, Gauss-Newton steps and validity
rule, one scan pair at a time (a tree per scan), from rest (fdd's starts each pair from the
last trusted one). Where the ``kiss-icp`` package is installed (it is not one of fdd's
dependencies), KISS-ICP (scan to local map, its defaults but the ranges, one thread) runs over
the same scans as 3D points at z = 0.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.spatial import cKDTree

from fdd.config.scenario import load_scenario
from fdd.config.sim import load_sim_config
from fdd.episode import run_episode
from fdd.features import scan_match
from fdd.features.scan_match import base_motion, scan_motion
from fdd.se2 import wrap_angle
from fdd.sim.lidar import beam_angles, logged_indices
from fdd.sim.robot import mounted_laser
from fdd.sim.world import make_world

SECONDS = 120.0
KD_PAIRS = 200  # the tree variant is timed and scored on the first pairs only


def _truth(c: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The base's motion between consecutive rows in the older row's frame (x, y, yaw)."""
    x, y, yaw = c["gt_x"], c["gt_y"], c["gt_yaw"]
    cos, sin = np.cos(yaw[:-1]), np.sin(yaw[:-1])
    dx, dy = np.diff(x), np.diff(y)
    return cos * dx + sin * dy, -sin * dx + cos * dy, wrap_angle(np.diff(yaw))


def _kdtree_pair(prev, curr, angles, range_max):
    """Point-to-line ICP of one pair with nearest-neighbour association (cKDTree)."""
    p_ok = (prev > 0) & (prev < range_max)
    c_ok = (curr > 0) & (curr < range_max)
    p = np.stack([prev * np.cos(angles), prev * np.sin(angles)], 1)[p_ok]
    q = np.stack([curr * np.cos(angles), curr * np.sin(angles)], 1)[c_ok]
    if len(p) < scan_match.MIN_PAIRS or len(q) < scan_match.MIN_PAIRS:
        return np.zeros(3), False
    tree = cKDTree(p)
    est = np.zeros(3)
    a = np.zeros((3, 3))
    for it in range(scan_match.ITERATIONS):
        c, s = np.cos(est[2]), np.sin(est[2])
        moved = q @ np.array([[c, s], [-s, c]]) + est[:2]
        _, idx = tree.query(moved, k=2)
        a0, a1 = p[idx[:, 0]], p[idx[:, 1]]
        seg = a1 - a0
        length = np.hypot(seg[:, 0], seg[:, 1])
        n = np.stack([-seg[:, 1], seg[:, 0]], 1) / np.maximum(length, 1e-12)[:, None]
        e = ((moved - a0) * n).sum(1)
        gate = scan_match.GATES[min(it, len(scan_match.GATES) - 1)]
        w = (length < scan_match.SEGMENT_MAX) & (length > 0) & (np.abs(e) < gate)
        rel = moved - est[:2]
        j = np.stack([n[:, 0], n[:, 1], -n[:, 0] * rel[:, 1] + n[:, 1] * rel[:, 0]], 1)[w]
        if len(j) < scan_match.MIN_PAIRS:
            return est, False
        a = j.T @ j
        step = np.linalg.solve(a + 1e-9 * np.eye(3), j.T @ e[w])
        est = est - step
        if it >= len(scan_match.GATES) and np.abs(step).max() < scan_match.CONVERGED:
            break
    return est, np.linalg.eigvalsh(a)[0] / len(j) > scan_match.MIN_EIGEN


def _kiss_icp(scans, angles, range_max, voxel: float):
    """Per pair (x, y, yaw) of the laser from KISS-ICP's consecutive poses, and seconds per
    scan; None when the package is absent."""
    try:
        from kiss_icp.config import KISSConfig
        from kiss_icp.kiss_icp import KissICP
    except ImportError:
        return None
    cfg = KISSConfig()
    cfg.data.max_range, cfg.data.min_range, cfg.data.deskew = range_max, 0.15, False
    cfg.mapping.voxel_size = voxel
    cfg.registration.max_num_threads = 1
    odo, poses = KissICP(cfg), []
    t0 = time.perf_counter()
    for s in scans:
        ok = (s > 0) & (s < range_max)
        r, a = s[ok], angles[ok]
        odo.register_frame(np.stack([r * np.cos(a), r * np.sin(a), 0 * r], 1), np.zeros(len(r)))
        poses.append(odo.last_pose.copy())
    seconds = (time.perf_counter() - t0) / len(scans)
    p = np.array(poses)
    rot = np.einsum("kji,kjl->kil", p[:-1, :3, :3], p[1:, :3, :3])
    step = np.einsum("kji,kj->ki", p[:-1, :3, :3], p[1:, :3, 3] - p[:-1, :3, 3])
    yaw = np.arctan2(rot[:, 1, 0], rot[:, 0, 0])
    return scan_match.Motion(step[:, 0], step[:, 1], yaw, np.ones(len(yaw), bool)), seconds


def _errors(est: tuple[np.ndarray, ...], truth, valid) -> str:
    out = []
    for e, t in zip(est, truth, strict=True):
        d = (e - t)[valid]
        out.append(f"{np.sqrt((d * d).mean()) * 1e3:.2f} ({d.mean() * 1e3:+.2f})")
    return " | ".join(out)


def run(machine: str) -> str:
    cfg = load_sim_config(profile="stretch")
    world = make_world(cfg)
    result = run_episode(world, SECONDS, seed=1, scenario=load_scenario("normal"))
    c = {k: np.asarray(v) for k, v in result.columns.items()}
    scans = np.asarray(c["ranges"], dtype=np.float64)
    n = cfg.lidar.n_beams
    angles = beam_angles(n)[logged_indices(n, cfg.lidar.n_logged)]
    laser = mounted_laser(cfg.robot.mjcf)
    truth = _truth(c)
    scan_motion(scans[:2], scans[1:3], angles, cfg.lidar.range_max)  # compile or load the cache
    t0 = time.perf_counter()
    m = scan_motion(scans[:-1], scans[1:], angles, cfg.lidar.range_max)
    ours_s = time.perf_counter() - t0
    b = base_motion(m, laser)
    pairs = len(scans) - 1
    t0 = time.perf_counter()
    kd = [_kdtree_pair(scans[k], scans[k + 1], angles, cfg.lidar.range_max)
          for k in range(KD_PAIRS)]  # fmt: skip
    kd_s = time.perf_counter() - t0
    kd_est = np.array([e for e, _ in kd])
    kd_ok = np.array([ok for _, ok in kd])
    kd_base = base_motion(scan_match.Motion(*kd_est.T, kd_ok), laser)
    first = tuple(v[:KD_PAIRS] for v in truth)
    dt = np.diff(c["t"])
    odom_yaw = np.diff(c["tf_yaw"]) / dt
    gyro = 0.5 * (c["imu_gyro_z"][1:] + c["imu_gyro_z"][:-1])
    true_yaw = truth[2] / dt

    ours = _errors((b.x, b.y, b.yaw), truth, m.valid)
    tree = _errors((kd_base.x, kd_base.y, kd_base.yaw), first, kd_ok)
    same = _errors(tuple(v[:KD_PAIRS] for v in (b.x, b.y, b.yaw)), first, m.valid[:KD_PAIRS])
    rows = [
        f"| fdd's (projective association, compiled, all pairs at once) | {ours} | "
        f"{m.valid.mean():.1%} | {ours_s / pairs * 1e6:.0f} us |",
        f"| cKDTree nearest neighbours, numpy per pair (first {KD_PAIRS} pairs) | {tree} | "
        f"{kd_ok.mean():.1%} | {kd_s / KD_PAIRS * 1e6:.0f} us |",
        f"| fdd's on the same {KD_PAIRS} pairs | {same} | {m.valid[:KD_PAIRS].mean():.1%} | |",
    ]
    for voxel in (0.05, 0.1):
        kiss = _kiss_icp(scans, angles, cfg.lidar.range_max, voxel)
        if kiss is None:
            rows.append("| KISS-ICP | not installed: `pip install kiss-icp` adds it | | | | |")
            break
        k = base_motion(kiss[0], laser)
        rows.append(f"| KISS-ICP {voxel:g} m voxels, scan to map | "
                    f"{_errors((k.x, k.y, k.yaw), truth, k.valid)} | (none marked) | "
                    f"{kiss[1] * 1e6:.0f} us |")  # fmt: skip
    table = "\n".join(rows)

    def rms(x):
        return f"{np.sqrt(np.mean(x * x)):.4f}"

    def per_second(x):
        return rms(np.convolve(x, np.ones(10) / 10, mode="valid"))

    return f"""## LiDAR odometry (`python benchmarks/run.py scan_match`)

One {SECONDS:g} s Normal run under the `stretch` profile (seed 1, {pairs} scan pairs of
{len(angles)} beams at 10 Hz); each method's base motion between consecutive scans against the
simulator's truth: RMS (mean) in mm, mm and mrad per pair, over the pairs it marks valid;
{machine}.

| method | x | y | yaw | valid | time per pair |
|---|---|---|---|---|---|
{table}

The other estimates of the yaw rate against the truth, RMS in rad/s per 0.1 s row and over
1 s (a running mean of ten rows): the published (wheel) odometry {rms(odom_yaw - true_yaw)},
{per_second(odom_yaw - true_yaw)}; the gyro (mean of a row's two samples)
{rms(gyro - true_yaw)}, {per_second(gyro - true_yaw)}; LiDAR odometry
{rms((b.yaw / dt - true_yaw)[m.valid])} per row. The wheels' second-scale error (the
simulator's contact slip) is the floor under the encoder's cross-checks.
"""
