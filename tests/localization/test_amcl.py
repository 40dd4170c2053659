import math

import mujoco
import numpy as np
import pytest

from fdd.localization.amcl import Amcl
from fdd.sim.lidar import Lidar
from fdd.sim.robot import RobotHandles, place_robot

LASER = (0.004, 0.0, math.pi)


def make_amcl(world, cfg, seed=0, **overrides):
    amcl_cfg = cfg.amcl.model_copy(update=overrides)
    return Amcl.for_map(
        amcl_cfg,
        world.grid,
        LASER,
        Lidar(world, RobotHandles.from_model(world.model), cfg.lidar).angles,
        cfg.lidar.range_min,
        cfg.lidar.range_max,
        np.random.default_rng(seed),
    )


def test_first_scan_updates_then_waits_for_motion(world, cfg):
    amcl = make_amcl(world, cfg)
    amcl.initialize(cfg.room.start_pose)
    scan = np.full(cfg.lidar.n_beams, cfg.lidar.r_inf)
    assert amcl.update((0.0, 0.0, 0.0), scan).updated
    assert not amcl.update((0.2, 0.2, 0.19), scan).updated  # below 0.25 m / 0.2 rad per axis
    assert amcl.update((0.26, 0.0, 0.0), scan).updated
    assert not amcl.update((0.3, 0.0, 0.0), scan).updated
    assert amcl.update((0.3, 0.0, 0.25), scan).updated


def test_use_before_initialize_fails_loudly(world, cfg):
    amcl = make_amcl(world, cfg)
    with pytest.raises(RuntimeError, match="before initialize"):
        amcl.update((0.0, 0.0, 0.0), np.zeros(cfg.lidar.n_beams))


def test_blank_lidar_does_not_crash_and_uncertainty_grows(world, cfg):
    amcl = make_amcl(world, cfg)
    amcl.initialize(cfg.room.start_pose, cov=(0.01, 0.01, 0.001))
    blank = np.full(cfg.lidar.n_beams, cfg.lidar.r_inf)
    traces, counts = [], []
    for k in range(1, 16):  # drive 0.3 m per update along x
        est = amcl.update((0.3 * k, 0.0, 0.0), blank)
        assert est.updated and np.all(np.isfinite(est.pose))
        traces.append(est.cov_trace)
        counts.append(est.particle_count)
    assert traces[-1] > 5 * traces[0]
    assert np.all(np.diff(traces[2:]) > 0)
    assert counts[-1] >= counts[0]
    assert est.n_eff == pytest.approx(est.particle_count, rel=1e-6)  # uniform weights


def test_converges_from_a_wrong_guess_with_a_clean_scan(world, cfg):
    """Start 0.3 m off; a few updates at the true pose pull the estimate in."""
    m, d = world.model, mujoco.MjData(world.model)
    h = RobotHandles.from_model(m)
    lidar = Lidar(world, h, cfg.lidar)
    truth = np.array([0.5, -0.5, 0.4])
    place_robot(m, d, h, truth)
    scan = lidar.scan(d)
    amcl = make_amcl(world, cfg, seed=3)
    amcl.initialize(truth + [0.3, -0.2, 0.0], cov=(0.25, 0.25, 0.0685))
    for k in range(12):  # no real motion: alternate tiny odometry steps past the yaw gate
        est = amcl.update((0.0, 0.0, 0.21 * (k % 2)), scan)
    assert math.dist(est.pose[:2], truth[:2]) < 0.1


def test_same_seed_same_filter(world, cfg):
    from tests.helpers import assert_deterministic

    blank = np.full(cfg.lidar.n_beams, 3.0)

    def run(seed):
        amcl = make_amcl(world, cfg, seed=seed)
        amcl.initialize(cfg.room.start_pose)
        for k in range(5):
            est = amcl.update((0.3 * k, 0.0, 0.0), blank)
        return {"particles": amcl.particles, "pose": est.pose}

    assert_deterministic(run)


def test_recovery_injects_random_particles(world, cfg):
    """With alpha_slow < alpha_fast, a sudden drop in likelihood injects random poses; with
    recovery off (both alphas 0: w_slow = w_fast, w_diff = 0) the same kidnapping injects none.

    The particle count is pinned: pf.c's mean weight is mean(p) / n, so a shrinking set alone
    would raise w_fast above w_slow and mask the drop.
    """
    m, d = world.model, mujoco.MjData(world.model)
    h = RobotHandles.from_model(m)
    lidar = Lidar(world, h, cfg.lidar)
    good = []  # the scans at the two headings the odometry alternates between
    for yaw in (0.0, 0.21):
        place_robot(m, d, h, (0.0, 0.0, yaw))
        good.append(lidar.scan(d))
    place_robot(m, d, h, (-2.0, 3.0, 2.0))
    elsewhere = lidar.scan(d)

    def kidnap(slow: float, fast: float) -> tuple[list[int], float, float]:
        amcl = make_amcl(
            world,
            cfg,
            recovery_alpha_slow=slow,
            recovery_alpha_fast=fast,
            min_particles=1000,
            max_particles=1000,
        )
        injected: list[int] = []  # random poses drawn at each update
        draw = amcl._random_poses
        amcl._random_poses = lambda n: injected.append(n) or draw(n)
        amcl.initialize((0.0, 0.0, 0.0), cov=(0.01, 0.01, 0.001))
        counts = []
        for k in range(12):  # five scans that match, then seven taken elsewhere
            before = sum(injected)
            amcl.update((0.0, 0.0, 0.21 * (k % 2)), good[k % 2] if k < 5 else elsewhere)
            counts.append(sum(injected) - before)
            if k == 4:
                spread_before = amcl.estimate.cov_trace
        return counts, spread_before, amcl.estimate.cov_trace

    on, spread_before, spread_on = kidnap(0.001, 0.1)
    off, _, spread_off = kidnap(0.0, 0.0)
    # pf.c injects a few whenever the short-term mean weight dips below the long-term one
    # (12 and 2 here while the filter settles); the kidnap draws the most, over 5 % of the set.
    assert max(on) == max(on[5:]) >= 50 and sum(on[5:]) > 2 * sum(on[:5])
    assert sum(off) == 0
    assert spread_on > 10 * spread_before
    assert spread_on > 10 * spread_off  # the spread comes from the injected poses
