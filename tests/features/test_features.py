import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fdd.config.features import load_features_config
from fdd.faults.schedule import active, on_phases
from fdd.features.base import Batch
from fdd.features.extract import extract_features, run_windows
from fdd.features.pool import compute, pool
from fdd.features.scan_map import ScanMap
from fdd.features.select import CorrelationFilter, FeatureSelector
from fdd.features.windows import make_windows, scheduled_labels
from fdd.learn.models import load_train_config
from fdd.paths import REPO_ROOT
from fdd.sim.lidar import beam_angles, logged_indices
from fdd.sim.occupancy import OCCUPIED, OccupancyGrid

WINDOW = load_features_config().window
RANKER = load_train_config().selection.ranker.model_dump()

T, B, W = 60, 350, 3


def _square_room() -> ScanMap:
    """A 6 m x 6 m room (faces at +-3 m) around the synthetic robot, grid at 5 cm."""
    centres = (np.arange(124) + 0.5) * 0.05 - 3.1
    x, y = np.meshgrid(centres, centres)
    grid = OccupancyGrid(
        np.where((np.abs(x) > 3) | (np.abs(y) > 3), OCCUPIED, 0).astype(np.uint8),
        (-3.1, -3.1),
        0.05,
    )
    return ScanMap.from_grid(grid, (0.0, 0.0, 0.0), beam_angles(2000)[logged_indices(2000, B)])


SQUARE_ROOM = _square_room()


def synthetic(**overrides):
    """A run of n rows: robot still at the origin, flat 3 m scans, AMCL on the TF."""
    n = T + (W - 1) * 30
    t = np.arange(n) * 0.1
    zeros = np.zeros(n)
    cols = {
        name: zeros.copy()
        for name in (
            "tf_x tf_y tf_yaw amcl_x amcl_y amcl_yaw amcl_cov_xy map_x map_y particle_mean_x "
            "particle_mean_y particle_mean_yaw cmd_v cmd_w cmd_wheel_left cmd_wheel_right "
            "wheel_rate_left wheel_rate_right imu_acc_x imu_acc_y imu_gyro_z nav_recovery "
            "amcl_updated n_clusters amcl_cov_xx amcl_cov_yy map_yaw"
        ).split()
    }
    cols.update(
        t=t,
        amcl_cov_trace=zeros + 0.1,
        particle_count=zeros + 500,
        particle_std_x=zeros + 0.1,
        particle_std_y=zeros + 0.1,
        particle_std_yaw=zeros + 0.05,
        n_eff=zeros + 400,
        imu_acc_z=zeros + 9.81,
    )
    scans = np.full((n, B), 3.0, dtype=np.float32)
    for k, v in overrides.items():
        if k == "ranges":
            scans = v.astype(np.float32)
        else:
            cols[k] = v
    rows = np.arange(0, n - T + 1, 30)[:, None] + np.arange(T)
    return Batch(cols, scans, rows, (0.0, 0.0, 0.0), 12.0, SQUARE_ROOM), n, t


def test_pool_size_and_predecessor_names():
    features = pool()
    assert len(features) >= 240
    assert sum(f.predecessor for f in features.values()) == 49
    families = {f.family for f in features.values()}
    assert families == {"lidar", "pose", "residual", "temporal", "map", "redundancy"}


def test_features_doc_matches_the_registry():
    from fdd.features.pool import markdown

    assert markdown() in (REPO_ROOT / "docs" / "features.md").read_text()


def test_windows_are_60_by_30_inside_a_run():
    t = np.arange(150) * 0.1
    labels = np.array(["Normal"] * 150, dtype=object)
    ws = make_windows(t, labels, np.zeros(150, bool))
    np.testing.assert_array_equal(ws.start, [0, 30, 60, 90])
    assert ws.rows(60)[-1, -1] == 149
    labels[70:] = "Dropout"
    pure = make_windows(t, labels, labels != "Normal")
    np.testing.assert_array_equal(pure.start, [0, 90])  # windows 30 and 60 mix labels
    assert pure.dropped_mixed == 2 and list(pure.label) == ["Normal", "Dropout"]
    last = make_windows(t, labels, labels != "Normal", policy="last")
    np.testing.assert_array_equal(last.start, [0, 30, 60, 90])
    np.testing.assert_allclose(last.fault_fraction, [0, 20 / 60, 50 / 60, 1])
    assert list(last.label) == ["Normal", "Dropout", "Dropout", "Dropout"]
    # Window 30 (rows 30-89) holds 40 Normal samples and 20 Dropout ones.
    majority = make_windows(t, labels, labels != "Normal", policy="majority")
    np.testing.assert_array_equal(majority.start, last.start)
    assert list(majority.label) == ["Normal", "Normal", "Dropout", "Dropout"]
    assert len(make_windows(t[:59], labels[:59], np.zeros(59, bool)).start) == 0


def test_the_majority_policy_breaks_a_tie_for_the_later_label():
    t = np.arange(60) * 0.1
    labels = np.array(["Dropout"] * 30 + ["Normal"] * 30, dtype=object)
    assert list(make_windows(t, labels, labels != "Normal", policy="majority").label) == ["Normal"]
    labels = np.array(["Normal"] * 20 + ["G_Noise"] * 20 + ["Normal"] * 10 + ["G_Noise"] * 10)
    assert list(make_windows(t, labels, labels != "Normal", policy="majority").label) == ["G_Noise"]


def test_a_fault_counts_over_its_scheduled_span_under_fault_active():
    # dropout_high's schedule: OFF 9 s, ON 10 s from the onset at 0, to the end of the run.
    t = np.arange(600) * 0.1
    on = np.array([active(x, interval=9.0, on_time=10.0) for x in t])
    labels = np.where(on, "Dropout", "Normal").astype(object)
    phases = on_phases(60.0, interval=9.0, on_time=10.0)
    faults = [{"class": "Dropout", "phases": [list(p) for p in phases]}]
    spec = {"duration": None}
    span = scheduled_labels(t, labels, faults, [spec])
    assert set(span[t < 9.0]) == {"Normal"} and set(span[t >= 9.0]) == {"Dropout"}
    # A fault configured for a while only ends with its last ON phase.
    bounded = scheduled_labels(t, labels, faults, [{"duration": 40.0}])
    assert set(bounded[(t >= 9.0) & (t < phases[-1][1])]) == {"Dropout"}
    assert set(bounded[t >= phases[-1][1]]) == {"Normal"}
    # The first-listed fault wins where spans overlap, as for the samples' own labels.
    noise = {"class": "G_Noise", "phases": [[30.0, 60.0]]}
    both = scheduled_labels(t, labels, [noise, *faults], [spec, spec])
    assert set(both[t >= 30.0]) == {"G_Noise"} and set(both[(t >= 9.0) & (t < 30.0)]) == {"Dropout"}
    windows = make_windows(t, span, on, policy="fault_active")
    assert set(windows.label[windows.start >= 90]) == {"Dropout"}  # OFF phases included


def test_constant_scan_has_no_roughness_or_noise():
    b, _, _ = synthetic()
    f = compute(
        b,
        [
            "lidar_roughness",
            "lidar_noise_sigma_mean",
            "lidar_scan_std_mean",
            "lidar_beam_std_mean",
            "lidar_pca_var_exp_pc2",
            "lidar_mean",
        ],
    )
    for name in (
        "lidar_roughness",
        "lidar_noise_sigma_mean",
        "lidar_scan_std_mean",
        "lidar_beam_std_mean",
        "lidar_pca_var_exp_pc2",
    ):
        np.testing.assert_allclose(f[name], 0.0, atol=1e-9, err_msg=name)
    np.testing.assert_allclose(f["lidar_mean"], 3.0, rtol=1e-6)


def test_noise_estimate_recovers_sigma():
    rng = np.random.default_rng(0)
    b, _, _ = synthetic(ranges=3.0 + rng.normal(0, 0.056, (T + 60, B)))
    np.testing.assert_allclose(
        compute(b, ["lidar_noise_sigma_mean"])["lidar_noise_sigma_mean"], 0.056, rtol=0.05
    )


def test_roughness_of_a_ramp():
    ramp = np.tile(np.arange(B) * 0.01, (T + 60, 1))
    b, _, _ = synthetic(ranges=ramp)
    # (B - 1) steps of 0.01 m per scan: sum of squares 349e-4.
    np.testing.assert_allclose(
        compute(b, ["lidar_roughness"])["lidar_roughness"], 349e-4, rtol=1e-4
    )


def test_invalid_runs_of_hand_made_scans():
    ranges = np.full((T + 60, B), 3.0)
    ranges[:, 10:20] = 13.0  # beyond range_max 12: a block of 10 in every scan
    ranges[::2, 100:130] = 13.0  # and one of 30 in every second scan
    ranges[:, -3:] = 13.0  # a block at the end of the scan counts too
    b, _, _ = synthetic(ranges=ranges)
    got = compute(
        b, ["lidar_invalid_run_max", "lidar_invalid_run_mean", "lidar_invalid_adjacent_frac"]
    )
    np.testing.assert_allclose(got["lidar_invalid_run_max"], 30 / B)
    np.testing.assert_allclose(got["lidar_invalid_run_mean"], (30 + 10) / 2 / B)
    # adjacent invalid pairs / invalid beams but the last: (29 + 9 + 2) / 42 and (9 + 2) / 12
    np.testing.assert_allclose(got["lidar_invalid_adjacent_frac"], (40 + 11) / (42 + 12))


def test_dead_beams_and_new_gaps_of_hand_made_scans():
    n = T + 60  # windows from rows 0, 30 and 60
    ranges = np.full((n, B), 3.0)
    ranges[:, 10:20] = 13.0  # a sector blocked in every scan: dead, and never newly lost
    ranges[:70, 200] = 13.0  # one beam without a return until row 70: dead in the first window
    ranges[50::2, 100:105] = 13.0  # a block of 5 beams (5.1 deg) lost in every second scan
    ranges[50::2, 300:304] = 13.0  # and one of 4 (4.1 deg), narrower than a lost block
    b, _, _ = synthetic(ranges=ranges)
    got = compute(b, ["lidar_dead_beams", "lidar_new_gaps"])
    np.testing.assert_allclose(got["lidar_dead_beams"], np.array([11, 10, 10]) / B)
    # The block opens at rows 50, 52, ...; a window's 59 pairs end at its rows but the first:
    # at 50-58 of the first, 50-88 of the second, 62-118 of the third.
    opened = np.array([5, 20, 29]) / (T - 1)
    np.testing.assert_allclose(got["lidar_new_gaps"], opened * 5 / B)


def test_scan_entropy_of_hand_made_scans():
    """20 bins over [min, max]: a scan whose beams fill every bin equally has entropy ln 20,
    one of two ranges ln 2, a flat one (every beam in the first bin) 0."""
    n = T + 60
    ranges = np.full((n, B), 3.0)
    ranges[0::3] = 1.0 + np.repeat(np.arange(20), 18)[:B] * 0.1 + 0.05  # 18 beams a bin
    ranges[1::3, : B // 2] = 5.0
    b, _, _ = synthetic(ranges=ranges)
    counts = np.bincount(np.repeat(np.arange(20), 18)[:B], minlength=20) / B
    per_scan = np.tile([-(counts * np.log(counts)).sum(), np.log(2), 0.0], n)[:n]
    got = compute(b, ["lidar_entropy_mean"])["lidar_entropy_mean"]
    np.testing.assert_allclose(got, per_scan[b.rows].mean(axis=1), rtol=1e-12)


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(0.0, 0.5))
def test_per_scan_statistics_in_one_pass_equal_numpy_s(seed, lost):
    """The compiled table of per-scan statistics against numpy's formulas, on scans with
    returns near and far and a share ``lost`` of beams beyond range_max."""
    from fdd.features.kernels import scan_statistics

    rng = np.random.default_rng(seed)
    r = rng.uniform(0.2, 11.9, (50, B))
    r[rng.random(r.shape) < lost] = 20.0
    got = scan_statistics(r, 12.0, 10.0, 2.0)
    d = np.diff(r, axis=1)
    want = [r.mean(1), r.std(1), r.min(1), np.where(r < 12.0, r, 0.0).max(1),
            np.abs(d).mean(1), (d * d).sum(1), (r >= 10.0).mean(1), (r < 2.0).mean(1)]  # fmt: skip
    np.testing.assert_allclose(got, np.stack(want, axis=1), rtol=1e-12, atol=1e-12)


def test_pc1_score_is_the_leading_principal_component():
    """Scans moving along one spatial pattern with a known time course (plus small noise):
    the PC1 score follows that course (up to its arbitrary sign) with the eigenvalue's scale,
    and a window without variance has a zero score, not NaN."""
    rng = np.random.default_rng(3)
    n = T + 60
    course = np.sin(np.arange(n) * 0.3)
    pattern = np.cos(np.arange(B) * 0.05)
    ranges = 3.0 + 0.2 * course[:, None] * pattern + rng.normal(0.0, 1e-3, (n, B))
    ranges[-T:] = 3.0  # the last window is flat
    b, _, _ = synthetic(ranges=ranges)
    variances, score = b.pca
    gram = b.gram[:-1]
    vals, vecs = np.linalg.eigh(gram)
    want = vecs[:, :, -1] * np.sqrt(np.clip(vals[:, -1:], 0.0, None))
    sign = np.sign((score[:-1] * want).sum(axis=1, keepdims=True))
    np.testing.assert_allclose(score[:-1], sign * want, atol=1e-9 * np.abs(want).max())
    np.testing.assert_allclose(variances[:-1], vals[:, ::-1] / (T - 1), rtol=1e-9, atol=1e-15)
    centred = course[b.rows[0]] - course[b.rows[0]].mean()  # the first window's, noise aside
    cos = abs(score[0] @ centred) / np.linalg.norm(score[0]) / np.linalg.norm(centred)
    assert cos > 0.999
    assert not score[-1].any() and not variances[-1].any()


def test_linear_motion_has_known_speed_and_slope():
    """Driving at 0.2 m/s towards what the scan sees: every range shrinks by 2 cm a sample, so
    the per-scan mean range has a slope of -0.02 m per sample index."""
    n = T + 60
    t = np.arange(n) * 0.1
    ranges = np.repeat((3.0 - 0.02 * np.arange(n))[:, None], B, axis=1)
    b, _, _ = synthetic(tf_x=0.2 * t, amcl_x=0.2 * t, cmd_v=np.full(n, 0.2), ranges=ranges)
    f = compute(
        b,
        [
            "tf_speed_mean_expert",
            "tf_speed_std_expert",
            "tf_amcl_dist_mean",
            "tf_cmd_speed_residual_mean",
            "lidar_mean_slope_expert",
        ],
    )
    np.testing.assert_allclose(f["tf_speed_mean_expert"], 0.2)
    np.testing.assert_allclose(f["tf_speed_std_expert"], 0.0, atol=1e-12)
    np.testing.assert_allclose(f["tf_amcl_dist_mean"], 0.0, atol=1e-12)
    np.testing.assert_allclose(f["tf_cmd_speed_residual_mean"], 0.0, atol=1e-12)
    np.testing.assert_allclose(f["lidar_mean_slope_expert"], -0.02, rtol=1e-5)


def test_known_rotation_gives_zero_yaw_residual():
    n = T + 60
    t = np.arange(n) * 0.1
    b, _, _ = synthetic(tf_yaw=0.5 * t, amcl_yaw=0.5 * t, cmd_w=np.full(n, 0.5))
    f = compute(
        b, ["tf_cmd_yaw_residual_mean", "tf_cmd_yaw_ratio", "tf_dyaw_mean", "tf_amcl_yaw_diff_mean"]
    )
    np.testing.assert_allclose(f["tf_cmd_yaw_residual_mean"], 0.0, atol=1e-12)
    np.testing.assert_allclose(f["tf_cmd_yaw_ratio"], 1.0)
    np.testing.assert_allclose(f["tf_dyaw_mean"], 0.5)
    np.testing.assert_allclose(f["tf_amcl_yaw_diff_mean"], 0.0, atol=1e-12)
    # A commanded turn of 0 does not explode the ratio.
    b, _, _ = synthetic(tf_yaw=0.001 * t)
    assert compute(b, ["tf_cmd_yaw_ratio"])["tf_cmd_yaw_ratio"].max() < 0.2


def test_known_tf_amcl_offset_gives_its_distance():
    n = T + 60
    b, _, _ = synthetic(amcl_x=np.full(n, -0.3), amcl_y=np.full(n, -0.4))
    f = compute(b, ["tf_amcl_dist_mean", "tf_amcl_x_mag_mean", "tf_amcl_y_mag_mean"])
    np.testing.assert_allclose(f["tf_amcl_dist_mean"], 0.5)
    np.testing.assert_allclose(f["tf_amcl_x_mag_mean"], 0.3)
    np.testing.assert_allclose(f["tf_amcl_y_mag_mean"], 0.4)


def test_tf_is_compared_in_the_map_frame():
    """With the odom frame at (1, 2, pi/2) in the map, TF (0.5, 0) is map (1, 2.5)."""
    n = T + 60
    b, _, _ = synthetic(tf_x=np.full(n, 0.5), amcl_x=np.full(n, 1.0), amcl_y=np.full(n, 2.5))
    b.start_pose = (1.0, 2.0, np.pi / 2)
    np.testing.assert_allclose(
        compute(b, ["tf_amcl_dist_mean"])["tf_amcl_dist_mean"], 0.0, atol=1e-12
    )


@pytest.fixture(scope="module")
def demo_runs(demo_raw):
    return demo_raw


def test_every_feature_is_finite_on_every_class(demo_runs, tmp_path):
    table = extract_features(demo_runs, tmp_path / "w.parquet", WINDOW, workers=1).to_pandas()
    assert set(table["label"]) >= {"Normal", "G_Noise", "Lidar_Offset", "Beam_Loss", "ACC_Fault"}
    values = table[list(pool())].to_numpy()
    assert np.all(np.isfinite(values))
    # Runs never mix: every window's rows come from one run.
    assert table.groupby("run_id")["window_start"].apply(lambda s: s.is_monotonic_increasing).all()


def test_time_shift_and_run_order_do_not_change_features(demo_runs, tmp_path):
    path = next(demo_runs.glob("scenario=gaussian_noise/*.parquet"))
    base, _ = run_windows(path, WINDOW)
    table = pq.read_table(path)
    shifted = table.set_column(
        table.schema.get_field_index("t"), "t", pa_array(table.column("t").to_numpy() + 1000.0)
    )
    moved = tmp_path / "scenario=gaussian_noise" / path.name
    moved.parent.mkdir()
    pq.write_table(shifted, moved)
    again, _ = run_windows(moved, WINDOW)
    for name in pool():
        np.testing.assert_allclose(again[name], base[name], rtol=1e-6, atol=1e-9, err_msg=name)
    one = extract_features(demo_runs, tmp_path / "a.parquet", WINDOW, workers=1).to_pandas()
    two = extract_features(demo_runs, tmp_path / "b.parquet", WINDOW, workers=2).to_pandas()
    key = ["run_id", "window_start"]
    pd.testing.assert_frame_equal(
        one.sort_values(key).reset_index(drop=True), two.sort_values(key).reset_index(drop=True)
    )


def pa_array(values):
    import pyarrow as pa

    return pa.array(values)


def test_correlation_filter_rule():
    rng = np.random.default_rng(0)
    a = rng.normal(size=200)
    X = np.column_stack([a, 2 * a + 1e-3 * rng.normal(size=200), rng.normal(size=200)])
    f = CorrelationFilter(0.95, ["b_feature", "a_feature", "c_feature"]).fit(X)
    np.testing.assert_array_equal(f.get_support(), [True, False, True])  # drops "a_feature"


def test_selection_learns_only_from_its_fit_data():
    rng = np.random.default_rng(1)
    y = np.repeat(["Normal", "Dropout"], 100)
    informative = (y == "Dropout") + rng.normal(0, 0.3, 200)
    X = pd.DataFrame(
        {
            "signal": informative,
            "copy": informative * 3,
            "const": np.ones(200),
            **{f"noise_{i}": rng.normal(size=200) for i in range(8)},
        }
    )
    sel = FeatureSelector(0.95, 3, RANKER).fit(X, y)
    kept = list(sel.get_feature_names_out())
    assert "const" not in kept and "signal" in kept and "copy" not in kept and len(kept) == 3
    # Transforming other data neither refits nor looks at it.
    other = pd.DataFrame(rng.normal(size=X.shape), columns=X.columns)
    assert sel.transform(other).shape == (200, 3)
    assert list(sel.get_feature_names_out()) == kept
    assert list(FeatureSelector(0.95, 3, RANKER).fit(X, y).get_feature_names_out()) == kept


def test_sectors_too_narrow_for_a_second_difference_have_no_noise_estimate():
    ranges = np.full((T + 60, 6), 3.0)  # sectors of 1, 1, 1 and 3 beams
    b = Batch(synthetic()[0]._signals, ranges, synthetic()[0].rows, (0.0, 0.0, 0.0), 12.0)
    got = compute(b, [f"sector_{k}_noise_sigma" for k in range(4)], strict=False)
    assert [bool(np.isnan(got[f"sector_{k}_noise_sigma"]).all()) for k in range(4)] == [
        True,
        True,
        True,
        False,
    ]
    np.testing.assert_array_equal(got["sector_3_noise_sigma"], 0.0)


def test_an_intermittent_dropout_run_is_dropout_in_its_off_phases_under_fault_active():
    from fdd.config.features import WindowConfig
    from fdd.features.extract import run_windows
    from tests.guards import REFERENCE_RUNS

    run = REFERENCE_RUNS / "ideal-dropout_high-0000.parquet"  # ON 9-19 s and from 28 s
    labels = {
        policy: run_windows(run, WindowConfig(size=60, stride=30, policy=policy))[0]
        for policy in ("last", "fault_active")
    }
    end = labels["last"]["t_end"]
    np.testing.assert_array_equal(end, labels["fault_active"]["t_end"])
    off = (end >= 19.0) & (end < 28.0)
    assert off.any() and set(labels["last"]["label"][off]) == {"Normal"}
    assert set(labels["fault_active"]["label"][end >= 9.0]) == {"Dropout"}
    assert set(labels["fault_active"]["label"][end < 9.0]) == {"Normal"}
