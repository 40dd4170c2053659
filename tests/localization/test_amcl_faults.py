"""AMCL under each LiDAR fault, in closed loop (simulator, faults, filter and navigator as a
run makes them), against bounds that follow from the fault's parameters. Runs share a seed
with their Normal twin, so the start, the odometry errors and the sensor noise are the same
and only the fault differs."""

from __future__ import annotations

import numpy as np
import pytest

from fdd.config.scenario import load_scenario
from fdd.episode import run_episode
from fdd.se2 import wrap_angle

SEED = 3
SETTLE = 20.0  # s: the filter's start-up, left out of the pose statistics


@pytest.fixture(scope="module")
def runs(world):
    names = (
        "normal",
        "dropout_full",
        "radial_offset_20cm",
        "radial_offset_5cm",
        "dropout_high",
        "beam_loss_high",
        "dropout_low",
        "beam_loss_low",
        "gaussian_noise",
    )
    out = {}
    for name in names:
        scenario = None if name == "normal" else load_scenario(name)
        out[name] = run_episode(world, 90.0, SEED, scenario).columns
    return out


def pose_error(c) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The navigator's pose (map -> odom (+) TF) minus the truth, in the robot's frame (along,
    across), and the yaw error, after the start-up."""
    keep = c["t"] >= SETTLE
    dx, dy = c["map_x"] - c["gt_x"], c["map_y"] - c["gt_y"]
    cos, sin = np.cos(c["gt_yaw"]), np.sin(c["gt_yaw"])
    along, across = cos * dx + sin * dy, -sin * dx + cos * dy
    yaw = wrap_angle(c["map_yaw"] - c["gt_yaw"])
    return along[keep], across[keep], yaw[keep]


def test_full_dropout_leaves_the_weights_uniform_and_the_set_spreading(runs):
    """p = 1: no beam reaches the filter while ON, so every weight stays equal and n_eff is
    the size of the set it was computed on (the previous update's), exactly; the spread grows
    with the motion noise alone over each 5 s phase. While OFF the scans inform the weights."""
    c = runs["dropout_full"]
    up = np.flatnonzero(c["amcl_updated"])
    on = c["fault_active"][up]
    prev_count = c["particle_count"][up[:-1]]
    n_eff = c["n_eff"][up[1:]]
    during = on[1:]
    assert during.sum() >= 8
    np.testing.assert_allclose(n_eff[during], prev_count[during], rtol=1e-9)
    assert (n_eff[~during] < 0.99 * prev_count[~during]).mean() > 0.8
    t, active = c["t"], c["fault_active"]
    starts = np.flatnonzero(np.diff(active.astype(int)) == 1) + 1
    for a in starts:
        b = a + np.argmax(~active[a:]) - 1  # the phase's last row
        assert c["particle_std_x"][b] > c["particle_std_x"][a], t[a]


def test_a_radial_offset_shifts_the_pose_along_the_robot(runs):
    """Eq. 5 adds d0 cos(theta) in the laser frame (theta = 0 looks behind: the laser is yawed
    180 deg), which is what moving the laser forward by d0 does to beams that meet walls head
    on: AMCL absorbs part of it as a forward shift of the pose, between d0 / 4 and d0 beyond
    its Normal twin's (0.08-0.12 m over seeds 1-5), larger than any shift across (which
    wanders by up to 6 cm in 70 s). At 5 cm the shift stays within d0 of Normal's."""
    along0, across0, _ = pose_error(runs["normal"])
    along, across, _ = pose_error(runs["radial_offset_20cm"])
    shift = along.mean() - along0.mean()
    assert 0.20 / 4 <= shift <= 0.20, shift
    assert abs(across.mean() - across0.mean()) < shift  # along the robot, not across
    small, _, _ = pose_error(runs["radial_offset_5cm"])
    assert abs(small.mean() - along0.mean()) <= 0.05
    assert small.mean() - along0.mean() < shift


@pytest.mark.parametrize("name", ["dropout_high", "beam_loss_high"])
def test_heavy_beam_faults_keep_the_robot_localised(runs, name):
    """Losing 10 % of the beams at random or a 6 % block still leaves the filter hundreds of
    beams per scan (it uses max_beams of them): the pose error stays within Normal's bound
    (test_episode: 0.10 m mean) and within 2 cm of the Normal twin's."""
    along0, across0, _ = pose_error(runs["normal"])
    along, across, yaw = pose_error(runs[name])
    err, err0 = np.hypot(along, across).mean(), np.hypot(along0, across0).mean()
    assert err <= 0.10 and abs(err - err0) <= 0.02, (err, err0)
    assert np.abs(yaw).mean() <= 0.05


@pytest.mark.parametrize("name", ["dropout_low", "beam_loss_low", "gaussian_noise"])
def test_mild_faults_let_the_navigator_reach_its_goals(runs, name):
    """p = 0.07 dropout, a 2 % block, sigma = 5.6 cm noise (the filter's sigma_hit is 0.2 m):
    the robot stays localised and reaches goals as its Normal twin does, without a collision."""
    c, c0 = runs[name], runs["normal"]
    along, across, _ = pose_error(c)
    assert np.hypot(along, across).mean() <= 0.10
    assert c["goals_reached"][-1] >= max(1, c0["goals_reached"][-1] - 1)
    assert not c["collision"].any()
