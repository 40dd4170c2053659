"""The physical fault variants against their equations: dead-reckoned biases, an encoder
scale, a fixed occluded sector; and in closed loop, the published pose's speed."""

import math

import numpy as np
import pytest

from fdd.config.scenario import load_scenario
from fdd.config.sim import load_sim_config
from fdd.episode import run_episode
from fdd.faults.catalog import CLASSES
from fdd.faults.injector import ScenarioFaults
from fdd.faults.lidar import sector_occlusion
from fdd.faults.odometry import DeadReckoning, accel_bias, reintegrate
from fdd.faults.registry import FaultContext
from fdd.sim.world import make_world

B = 0.3153  # m, the MJCF's wheelbase
DT = 0.05


def straight(v: float, seconds: float, yaw: float = 0.0) -> np.ndarray:
    t = np.arange(0.0, seconds, DT)
    return np.stack([v * t * math.cos(yaw), v * t * math.sin(yaw), np.full_like(t, yaw)], 1)


def test_the_paper_keeps_its_six_classes_first():
    assert CLASSES[:6] == ("Normal", "G_Noise", "Lidar_Offset", "Dropout", "Beam_Loss",
                           "ACC_Fault")  # fmt: skip
    assert set(CLASSES[6:]) == {"Lidar_Occlusion", "Accel_Bias", "Gyro_Bias", "Encoder_Scale"}


def test_an_accelerometer_bias_grows_as_half_b_t_squared_when_driving_straight():
    state, b = DeadReckoning(), 0.01
    truth = straight(0.2, 20.0)
    out = np.array([accel_bias(p, k * DT, b, state) for k, p in enumerate(truth)])
    t = np.arange(len(truth)) * DT
    err = out[:, 0] - truth[:, 0]
    # Semi-implicit Euler of x'' = b: 0.5 b t (t + dt) exactly.
    np.testing.assert_allclose(err, 0.5 * b * t * (t + DT), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(out[:, 1], 0.0, atol=1e-12)


def test_an_accelerometer_bias_bends_with_the_heading_and_never_jumps():
    state, b = DeadReckoning(), 0.01
    # Drive straight 10 s, then turn in place by 90 deg in 2 s, then straight on.
    a = straight(0.2, 10.0)
    turn = np.array([[a[-1, 0], 0.0, math.pi / 2 * k / 40] for k in range(1, 41)])
    c = straight(0.2, 10.0, math.pi / 2) + [a[-1, 0], 0.0, 0.0]
    truth = np.concatenate([a, turn, c])
    out = np.array([accel_bias(p, k * DT, b, state) for k, p in enumerate(truth)])
    t = np.arange(len(truth)) * DT
    err = out[:, :2] - truth[:, :2]
    step = np.hypot(*np.diff(err, axis=0).T) / DT  # the error's own speed
    assert (step <= b * t[1:] + 1e-9).all()  # never faster than b t: no jump at the turn
    # The error keeps its x velocity and gains y after the turn: it bends, it does not swing.
    assert err[-1, 0] > err[len(a) - 1, 0] and err[-1, 1] > 0


def test_a_gyro_bias_turns_the_heading_linearly():
    state, b = DeadReckoning(), 0.004
    truth = straight(0.2, 30.0)
    out = np.array([reintegrate(p, k * DT, state, yaw_rate=b) for k, p in enumerate(truth)])
    t = np.arange(len(truth)) * DT
    np.testing.assert_allclose(out[:, 2] - truth[:, 2], b * t, atol=1e-12)
    # The position follows the wrong heading: a circle's arc, as dead reckoning draws it.
    heading = b * t[:-1]
    expected_y = np.concatenate([[0.0], np.cumsum(0.2 * DT * np.sin(heading))])
    np.testing.assert_allclose(out[:, 1], expected_y, atol=1e-9)


def test_an_encoder_scale_turns_a_straight_line_by_scale_over_wheelbase():
    state, s = DeadReckoning(), 0.04
    truth = straight(0.25, 20.0)
    out = np.array([reintegrate(p, k * DT, state, right_scale=s, wheelbase=B)
                    for k, p in enumerate(truth)])  # fmt: skip
    metres = truth[-1, 0]
    assert out[-1, 2] == pytest.approx(s * metres / B, rel=1e-9)  # rad
    path = np.hypot(*np.diff(out[:, :2], axis=0).T).sum()
    assert path == pytest.approx(metres * (1 + s / 2), rel=1e-9)


def test_each_on_phase_starts_from_zero_error():
    state, b = DeadReckoning(), 0.01
    first = [accel_bias(p, k * DT, b, state) for k, p in enumerate(straight(0.2, 5.0))]
    assert first[-1][0] > 0.2 * 5.0 - 0.2
    again = accel_bias(np.array([3.0, 1.0, 0.5]), 10.0, b, state)  # 5 s later: a new phase
    np.testing.assert_array_equal(again, [3.0, 1.0, 0.5])


def test_the_occluded_sector_is_fixed_and_wraps_around_pi():
    angles = np.linspace(-np.pi, np.pi, 360, endpoint=False)
    r = np.full(360, 3.0)
    out = sector_occlusion(r, angles, math.pi - 0.1, 0.4, 20.0)
    lost = np.abs(np.angle(np.exp(1j * (angles - (math.pi - 0.1))))) < 0.2
    assert (out[lost] == 20.0).all() and (out[~lost] == 3.0).all()
    assert lost[0] and lost[-1]  # across the +-pi seam


def test_a_run_keeps_its_drawn_sector_scan_after_scan():
    faults = ScenarioFaults(load_scenario("sector_occlusion").faults, np.random.default_rng(0),
                            FaultContext(20.0, B))  # fmt: skip
    angles = np.linspace(-np.pi, np.pi, 2000, endpoint=False)
    scans = [faults.scan(np.full(2000, 3.0), angles, t) for t in (1.0, 50.0, 200.0)]
    lost = [s == 20.0 for s in scans]
    assert lost[0].any() and all((m == lost[0]).all() for m in lost)
    width = faults.faults[0].magnitude
    assert lost[0].mean() == pytest.approx(width / (2 * np.pi), abs=2 / 2000)


def test_biases_show_in_the_imu_readings():
    accel = ScenarioFaults(load_scenario("accel_bias").faults, np.random.default_rng(0),
                           FaultContext(20.0, B))  # fmt: skip
    gyro = ScenarioFaults(load_scenario("gyro_bias").faults, np.random.default_rng(0),
                          FaultContext(20.0, B))  # fmt: skip
    acc, rate = accel.imu(np.zeros(3), np.zeros(3), 10.0)
    assert acc[0] == accel.faults[0].magnitude and (acc[1:] == 0).all() and (rate == 0).all()
    acc, rate = gyro.imu(np.zeros(3), np.zeros(3), 10.0)
    assert rate[2] == gyro.faults[0].magnitude and (acc == 0).all()


def test_in_closed_loop_the_published_pose_moves_at_most_robot_speed_plus_drift_rate(tmp_path):
    scenario = tmp_path / "accel.yaml"
    scenario.write_text(
        "description: a large accelerometer bias\nclass: Accel_Bias\nruns: 1\nduration: 40\n"
        "faults:\n  - type: accel_bias\n    bias: 0.01\n"
    )
    cfg = load_sim_config()
    result = run_episode(make_world(cfg), 40.0, 3, load_scenario(scenario))
    c = result.columns
    t = c["t"]
    speed = np.hypot(np.diff(c["tf_x"]), np.diff(c["tf_y"])) / np.diff(t)
    limit = cfg.robot.max_wheel_speed + 0.01 * t[1:] + 0.01  # m/s; 0.01 for MuJoCo's jitter
    assert (speed <= limit).all()
    drift = np.hypot(c["tf_x"] - c["odom_x"], c["tf_y"] - c["odom_y"])
    # The double integral of a bias that turns with the robot: at most 0.5 b t^2 (straight on).
    bound = 0.5 * 0.01 * t[-1] * (t[-1] + 0.05)
    assert 0.2 * bound < drift[-1] <= bound + 1e-9


def test_sizes_are_recorded_in_the_sensors_specs():
    from fdd.faults.catalog import fault_specs

    stretch = fault_specs(load_sim_config(profile="stretch"))
    assert stretch == {"imu.gyro_bias_std": 0.0054, "imu.acc_bias_std": 0.05,
                       "odometry.wheel_ratio_std": 0.002}  # fmt: skip
    ctx = FaultContext(12.0, B, stretch)
    faults = load_scenario("gyro_bias_3x_onset").faults
    (episode,) = ScenarioFaults(faults, np.random.default_rng(0), ctx).episodes(250.0)
    assert episode["spec"] == "imu.gyro_bias_std"
    assert episode["spec_multiple"] == pytest.approx(3.0)
    assert episode["phases"] == [[100.0, 250.0]]
    # The ideal profile's IMU has no turn-on spread: no multiple to state.
    ideal = FaultContext(12.0, B, fault_specs(load_sim_config()))
    (plain,) = ScenarioFaults(faults, np.random.default_rng(0), ideal).episodes(250.0)
    assert "spec_multiple" not in plain


@pytest.mark.parametrize("scenario", ["gyro_bias_3x", "accel_bias_3x"])
def test_an_unfused_imu_bias_is_in_the_readings_only(scenario):
    faults = ScenarioFaults(load_scenario(scenario).faults, np.random.default_rng(0),
                            FaultContext(12.0, B))  # fmt: skip
    pose = np.array([1.0, 2.0, 0.3])
    for k in range(40):
        np.testing.assert_array_equal(faults.odometry(pose + k * 0.01, k * DT), pose + k * 0.01)
    acc, gyro = faults.imu(np.zeros(3), np.zeros(3), 1.0)
    accel = scenario == "accel_bias_3x"
    assert (acc[0], gyro[2]) == pytest.approx((0.15, 0.0) if accel else (0.0, 0.0162))
