import numpy as np
import pyarrow as pa
import pytest

from fdd.episode import run_episode
from fdd.faults.base import NORMAL
from fdd.se2 import wrap_angle
from fdd.sim.world import make_world
from tests.helpers import assert_deterministic

DESIGN_COLUMNS = (
    "t label fault_active fault_magnitude ranges gt_x gt_y gt_yaw odom_x odom_y odom_yaw "
    "tf_x tf_y tf_yaw amcl_x amcl_y amcl_yaw amcl_cov_trace particle_count particle_mean_x "
    "particle_mean_y particle_mean_yaw particle_std_x particle_std_y particle_std_yaw n_eff "
    "n_clusters amcl_updated cmd_v cmd_w cmd_wheel_left cmd_wheel_right wheel_rate_left "
    "wheel_rate_right imu_acc_x imu_acc_y imu_acc_z imu_gyro_z nav_state"
).split()


@pytest.mark.parametrize("seed", range(5))
def test_amcl_tracks_a_navigated_run(world, seed):
    result = run_episode(world, 120.0, seed)
    c = result.columns
    # The pose the navigator drives on: map -> odom composed with odom -> base_link.
    err = np.hypot(c["map_x"] - c["gt_x"], c["map_y"] - c["gt_y"])
    yaw = np.abs(wrap_angle(c["map_yaw"] - c["gt_yaw"]))
    assert err.mean() <= 0.10
    assert yaw.mean() <= 0.05
    # The published amcl_pose itself, at the scans where the filter ran.
    up = c["amcl_updated"]
    assert np.hypot(c["amcl_x"][up] - c["gt_x"][up], c["amcl_y"][up] - c["gt_y"][up]).mean() <= 0.10
    assert up.sum() > 40  # about one update per 0.25 m driven


# Twenty rooms in four parts of five, which the suite's workers share.
@pytest.mark.parametrize("first", range(0, 20, 5), ids=lambda k: f"rooms{k}-{k + 4}")
def test_navigator_reaches_goals_without_collision(cfg, first):
    reached = abandoned = 0
    for seed in range(first, first + 5):
        result = run_episode(make_world(cfg, layout_seed=seed), 250.0, seed)
        assert not result.columns["collision"].any(), f"seed {seed} collided"
        assert result.end_reason == "time_limit"
        reached += result.goals_reached
        abandoned += result.goals_abandoned
    assert reached / (reached + abandoned) >= 0.9
    assert reached >= 5 * 5  # every run keeps cycling through its goals


def test_columns_follow_the_data_contract(world, cfg):
    result = run_episode(world, 10.0, 0)
    c = result.columns
    assert result.n_rows == 101  # 10 Hz including t = 0
    for name in DESIGN_COLUMNS:
        assert name in c, name
        assert len(c[name]) == result.n_rows
    assert c["ranges"].shape == (101, cfg.lidar.n_logged) and c["ranges"].dtype == np.float32
    np.testing.assert_allclose(np.diff(c["t"]), 0.1)
    assert set(c["label"]) == {NORMAL} and not c["fault_active"].any()
    assert all(labels == () for labels in c["labels"]) and result.faults == []
    # Every recorded column is a column of the run-file schema, with the schema's kind.
    from fdd.dataset import schema

    assert set(c) == set(schema.NAMES) - set(schema.CONSTANTS)
    for col in schema.COLUMNS:
        if col.type is not None and col.name in c and pa.types.is_floating(col.type):
            assert c[col.name].dtype == np.float64, col.name
    np.testing.assert_allclose(c["tf_x"], c["odom_x"])  # no fault: TF is the wheel odometry
    for name, values in c.items():
        if values.dtype.kind == "f":
            assert np.all(np.isfinite(values)), name


def test_a_faster_laser_feeds_amcl_every_scan_and_logs_at_the_row_rate():
    # unseen_lidar's UST-10LX at 40 Hz: rows at 10 Hz, the logged beams behind the robot
    # (where a 270 deg laser has none) r_inf and INVALID in every row, AMCL tracking.
    from fdd.config.sim import load_sim_config
    from fdd.rep117 import INVALID

    cfg = load_sim_config(profile="unseen_lidar")
    assert (cfg.rates.lidar_hz, cfg.rates.row_hz, cfg.rates.scans_per_row) == (40.0, 10.0, 4)
    result = run_episode(make_world(cfg), 30.0, 2)
    c = result.columns
    assert result.n_rows == 301
    np.testing.assert_allclose(np.diff(c["t"]), 0.1)
    blind = (c["range_code"] == INVALID).all(axis=0)
    assert 85 <= blind.sum() <= 125  # 87 behind the robot, and the mast's sector
    assert np.all(c["ranges"][:, blind] == cfg.lidar.r_inf)
    assert np.hypot(c["map_x"] - c["gt_x"], c["map_y"] - c["gt_y"]).mean() <= 0.15


def test_same_seed_same_run(world):
    def run(seed):
        c = run_episode(world, 8.0, seed).columns
        return {k: v for k, v in c.items() if v.dtype != object}

    assert_deterministic(run)


def test_faults_in_the_closed_loop(world, cfg):
    from fdd.config.scenario import load_scenario

    # Dropout high: OFF 9 s, ON 10 s; the logged scan of ON samples loses about p of its beams.
    c = run_episode(world, 40.0, 1, load_scenario("dropout_high")).columns
    on = (c["t"] % 19.0 >= 9.0 - 1e-9) & (c["t"] < 40.0)
    np.testing.assert_array_equal(c["fault_active"], on)
    assert set(c["label"][~on]) == {NORMAL} and set(c["label"][on]) == {"Dropout"}
    lost = (c["ranges"] == cfg.lidar.r_inf).mean(axis=1)
    assert lost[~on].max() == 0.0
    assert lost[on].mean() == pytest.approx(0.10, abs=0.01)
    np.testing.assert_array_equal(c["fault_magnitude"][on], 0.10)

    # IMU drift: the published odom -> base_link moves 0.5 a t^2 along the odometry yaw.
    c = run_episode(world, 60.0, 1, load_scenario("imu_drift")).columns
    d = 0.5 * 8.7e-5 * c["t"] ** 2 * (c["t"] >= 0.2)
    np.testing.assert_allclose(c["tf_x"] - c["odom_x"], d * np.cos(c["odom_yaw"]), atol=1e-12)
    np.testing.assert_allclose(c["tf_y"] - c["odom_y"], d * np.sin(c["odom_yaw"]), atol=1e-12)
    assert set(c["label"]) == {"ACC_Fault"}
