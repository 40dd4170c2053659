import itertools
import json

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
from sklearn.metrics import accuracy_score, confusion_matrix, f1_score
from typer.testing import CliRunner

from fdd.cli import app
from fdd.config.features import WindowConfig
from fdd.learn import split
from fdd.learn.diagnose import Diagnoser
from fdd.learn.models import load_train_config
from tests.helpers import run_train

runner = CliRunner()


@pytest.fixture(scope="module")
def campaign(demo_raw):
    """The demo runs' folder's parent: features and artifacts go beside the runs."""
    return demo_raw.parent


@pytest.fixture(scope="module")
def experiment(demo_experiment):
    return demo_experiment


def test_pipeline_writes_every_artifact(experiment):
    for name in (
        "metrics.json",
        "predictions.parquet",
        "config.json",
        "selected_features.json",
        "versions.json",
        "model_xgboost.json",
        "model_xgboost.joblib",
        "model_svm.joblib",
        "optuna.journal",
        "dataset.json",
        "shap.json",
        "shap_values.npz",
        "decision.json",
    ):
        assert (experiment / name).exists(), name
    metrics = json.loads((experiment / "metrics.json").read_text())
    assert metrics["protocol"] == "grouped" and metrics["leaky"] is False
    assert set(metrics["test"]) == {"xgboost", "svm"}
    assert len(metrics["folds"]["xgboost"]["per_fold"]) == 3
    # Training is seeded: the fixture's known scores (24 runs of 30 s, 3 folds x 2 trials, the
    # small boosters of tests/helpers.light_config), so a regression in features, selection or
    # tuning shows here.
    assert metrics["test"]["xgboost"]["macro_f1"] == pytest.approx(1.0, abs=0.03)
    assert metrics["test"]["svm"]["macro_f1"] == pytest.approx(0.765, abs=0.03)
    selected = json.loads((experiment / "selected_features.json").read_text())
    assert 0 < len(selected["xgboost"]) <= 50


def test_metrics_equal_sklearns_on_the_stored_predictions(experiment):
    metrics = json.loads((experiment / "metrics.json").read_text())
    preds = pd.read_parquet(experiment / "predictions.parquet")
    test = preds[(preds.split == "test") & (preds.model == "xgboost")]
    m = metrics["test"]["xgboost"]
    classes = metrics["classes"]
    assert m["macro_f1"] == pytest.approx(
        f1_score(test.label, test.predicted, average="macro", zero_division=0)
    )
    assert m["accuracy"] == pytest.approx(accuracy_score(test.label, test.predicted))
    assert m["confusion"] == confusion_matrix(test.label, test.predicted, labels=classes).tolist()


def test_no_run_on_both_sides_of_a_grouped_split(experiment):
    preds = pd.read_parquet(experiment / "predictions.parquet")
    xgb = preds[preds.model == "xgboost"]
    test_runs = set(xgb[xgb.split == "test"].run_id)
    cv_runs = set(xgb[xgb.split == "cv"].run_id)
    assert test_runs and cv_runs and not test_runs & cv_runs
    per_fold = xgb[xgb.split == "cv"].groupby("run_id")["fold"].nunique()
    assert (per_fold == 1).all()  # each run validates in exactly one outer fold


def test_grouped_splits_keep_runs_whole():
    groups = np.repeat([f"r{i}" for i in range(30)], 10)
    scen = np.repeat([f"s{i % 5}" for i in range(30)], 10)
    y = np.repeat(np.arange(30) % 5, 10)
    tr, te = split.test_split("grouped", y, groups, scen, 0.2, 0)
    assert not set(groups[tr]) & set(groups[te])
    assert len(set(groups[te])) == 5  # one run of each scenario
    for a, b in split.folds("grouped", y[tr], groups[tr], 5, 0):
        assert not set(groups[tr][a]) & set(groups[tr][b])
    fit, held = split.holdout("grouped", y, groups, 0.1, 1)
    assert not set(groups[fit]) & set(groups[held])


def test_same_seed_same_experiment_on_any_number_of_workers(campaign, experiment):
    # The fixture ran its studies in a pool of two processes; this run runs them in order here.
    result = run_train(campaign, "--exp", "e2", "--models", "xgboost,svm", "--workers", "1")
    assert result.exit_code == 0
    a = json.loads((experiment / "metrics.json").read_text())
    b = json.loads((campaign / "artifacts" / "e2" / "metrics.json").read_text())
    assert a == b
    pa = pd.read_parquet(experiment / "predictions.parquet")
    pb = pd.read_parquet(campaign / "artifacts" / "e2" / "predictions.parquet")
    pd.testing.assert_frame_equal(pa, pb)


def diag_window(experiment) -> dict:
    return json.loads((experiment / "config.json").read_text())["window"]


def test_diagnoser_streams_the_batch_predictions(campaign, experiment):
    from fdd.dataset.store import read_metadata
    from fdd.features.extract import run_windows, scan_map_of

    path = next((campaign / "raw").glob("scenario=beam_loss_medium/*.parquet"))
    meta = read_metadata(path)
    diag = Diagnoser.load(
        experiment, start_pose=meta.start_pose, range_max=meta.range_max, scan_map=scan_map_of(meta)
    )
    table = pq.read_table(path)
    rows = table.to_pylist()
    streamed = [p.cls for p in (diag.push(r) for r in rows) if p is not None]
    window = WindowConfig.model_validate(diag_window(experiment) | {"policy": "last"})
    batch, _ = run_windows(path, window)
    x = np.column_stack([batch[f] for f in diag.features])
    expected = [diag.classes[i] for i in diag.model.predict(x)]
    assert streamed == expected and len(streamed) == len(batch["run_id"])
    # The robot's alarms are fdd evaluate's: the same layer over the batch's windows.
    from fdd.learn.alarms import run_alarms
    from fdd.learn.artifacts import read_experiment

    layer = read_experiment(experiment).decision("xgboost")
    assert layer.unknown_at is not None and diag.novelty is not None
    novelty = diag.novelty.score(np.column_stack([batch[f] for f in diag.novelty.features]))
    _, _, alarms = run_alarms(layer, np.asarray(batch["t_end"]), diag.model.scores(x),
                              novelty=novelty)  # fmt: skip

    def when(a):
        return a.cls, a.raised_at, a.cleared_at, round(a.probability, 12)

    assert [when(a) for a in diag.alarms] == [when(a) for a in alarms]

    # Blocks of uneven sizes give the same verdicts as single samples, probabilities included.
    def fresh():
        return Diagnoser.load(
            experiment,
            start_pose=meta.start_pose,
            range_max=meta.range_max,
            scan_map=scan_map_of(meta),
        )

    single, blocks = fresh(), fresh()
    one = [v for v in (single.push(r) for r in rows) if v is not None]
    cols = {name: table.column(name).to_numpy(zero_copy_only=False) for name in table.column_names}
    cols["ranges"] = np.stack(cols["ranges"])
    cuts = [0, 7, 8, 75, 140, len(rows)]
    many = [
        v
        for a, b in itertools.pairwise(cuts)
        for v in blocks.push_many({k: c[a:b] for k, c in cols.items()})
    ]
    assert many == one and len(one) == len(streamed)


@pytest.mark.parametrize(
    "extra,needle",
    [
        (["--models", "xgboost,forest"], "models"),
        (["--protocol", "random"], "protocol"),
        (["--exclude", "tf_speed_max,no_such_*"], "exclude"),
    ],
)
def test_bad_inputs_exit_2(campaign, extra, needle):
    result = run_train(campaign, *extra)
    assert result.exit_code == 2 and needle in result.output


def test_fewer_runs_than_folds_exits_2(tmp_path):
    raw = tmp_path / "raw"
    args = ["--fault", "dropout_high", "--runs", "3", "--duration", "25", "--out", str(raw)]
    assert runner.invoke(app, ["simulate", *args]).exit_code == 0
    result = runner.invoke(app, ["train", "--data", str(raw), "--folds", "5"])
    assert result.exit_code == 2 and "too few" in result.output


def test_no_data_exits_2(tmp_path):
    result = runner.invoke(app, ["train", "--data", str(tmp_path / "none")])
    assert result.exit_code == 2 and "no run files" in result.output


def test_single_class_exits_2(tmp_path):
    raw = tmp_path / "raw"
    assert (
        runner.invoke(
            app,
            ["simulate", "--fault", "normal", "--runs", "7", "--duration", "8", "--out", str(raw)],
        ).exit_code
        == 0
    )
    result = runner.invoke(app, ["train", "--data", str(raw), "--folds", "2"])
    assert result.exit_code == 2 and "two classes" in result.output


def test_default_train_config_is_the_papers():
    cfg = load_train_config()
    assert cfg.folds == 5 and cfg.trials == 40 and cfg.normal_weight == 2.0
    assert cfg.spaces["xgboost"]["n_estimators"] == (400, 1400, 100)


def test_experiment_records_its_runs_and_shap_ranking(experiment, demo_raw):
    from fdd.dataset.store import RunIndex

    dataset = json.loads((experiment / "dataset.json").read_text())
    metrics = json.loads((experiment / "metrics.json").read_text())
    index = RunIndex(demo_raw).rows
    assert len(dataset["runs"]) == sum(r["status"] == "ok" for r in index.values())
    assert all(r["rows"] == index[r["run_id"]]["rows"] for r in dataset["runs"])
    assert sum(w["windows"] for w in dataset["windows"]) == metrics["n_windows"]
    shap = json.loads((experiment / "shap.json").read_text())
    assert shap["n_windows"] == min(1000, metrics["n_test_windows"])
    ranked = [f["mean_abs_shap"] for f in shap["global"]]
    assert ranked == sorted(ranked, reverse=True) and ranked[0] > 0
    assert set(shap["per_class"]) == set(metrics["classes"])


def test_campaign_option_trains_on_its_runs_only(campaign, tmp_path):
    small = tmp_path / "two.yaml"
    small.write_text(
        "description: two classes\nseed: 0\nlayout: fixed\nduration: 30\nscenarios:\n"
        + "".join(f"  - {{scenario: {s}, runs: 4}}\n" for s in ("normal", "gaussian_noise"))
    )
    result = run_train(campaign, "--campaign", str(small), "--models", "xgboost", "--exp", "two")
    assert result.exit_code == 0, result.output
    metrics = json.loads((campaign / "artifacts" / "two" / "metrics.json").read_text())
    assert metrics["classes"] == ["Normal", "G_Noise"] and metrics["n_runs"] == 8


def test_campaign_with_unsimulated_runs_exits_2(campaign, tmp_path):
    more = tmp_path / "more.yaml"
    more.write_text(
        "description: d\nseed: 0\nlayout: fixed\nduration: 30\n"
        "scenarios:\n  - {scenario: normal, runs: 9}\n"
    )
    result = run_train(campaign, "--campaign", str(more))
    assert result.exit_code == 2
    assert "5 are not finished" in result.output and "normal-0004" in result.output


@pytest.mark.parametrize("change", ["duration: 31", "duration: 30\nseed: 1"])
def test_campaign_of_runs_simulated_otherwise_exits_2(campaign, tmp_path, change):
    """Same run ids, but another run length or seed: the stored runs are not the campaign's."""
    other = tmp_path / "other.yaml"
    seed = "" if "seed" in change else "seed: 0\n"
    other.write_text(
        f"description: d\n{seed}layout: fixed\n{change}\n"
        "scenarios:\n  - {scenario: normal, runs: 2}\n"
    )
    result = run_train(campaign, "--campaign", str(other))
    assert result.exit_code == 2, result.output
    assert "normal-0000, normal-0001" in result.output and "--overwrite" in result.output


def test_paper_split_of_a_class_with_one_window_does_not_fail():
    y = np.array([0] * 20 + [1] * 20 + [2])
    fit, held = split.holdout("paper", y, np.arange(len(y)).astype(str), 0.2, 0)
    assert sorted(np.concatenate([fit, held]).tolist()) == list(range(len(y)))


def blas_threads() -> list[int]:
    from threadpoolctl import threadpool_info

    return [lib["num_threads"] for lib in threadpool_info()]


def test_training_workers_run_one_blas_thread():
    # Two BLAS threads per process on a core each made an MLP trial 10x slower (fdd.threads).
    import multiprocessing as mp

    from fdd.learn import studies

    pool = studies.worker_pool(1, mp.get_context("spawn").Queue())
    try:
        threads = pool.submit(_threads_after_a_fit).result()
    finally:
        pool.shutdown()
    assert threads and set(threads) == {1}


def _threads_after_a_fit() -> list[int]:
    from sklearn.neural_network import MLPClassifier

    MLPClassifier((4,), max_iter=2).fit(np.eye(4), [0, 1, 0, 1])
    return blas_threads()


def test_tuning_selection_never_sees_the_validation_runs(monkeypatch):
    from fdd.learn import studies
    from fdd.learn.tune import Part

    groups = np.repeat([f"r{i}" for i in range(20)], 5)
    y = np.repeat(np.arange(20) % 2, 5)
    X = np.random.default_rng(0).normal(size=(100, 4))
    seen = []

    def select(part, plan):
        seen.append(set(part.groups))
        return np.array([True, False, True, True])

    monkeypatch.setattr(studies, "select", select)
    plan = studies.Plan(["a", "b", "c", "d"], ["x", "y"], load_train_config(), None, None)
    chosen = studies.selections(Part(X, y, y.astype(str), groups), plan)
    fit, val = set(groups[chosen.fit_idx]), set(groups[chosen.val_idx])
    assert seen == [fit, set(groups)] and not fit & val and fit | val == set(groups)
    assert chosen.inner.sum() == 3


def test_unknown_models_and_spaces_name_the_file(tmp_path):
    import yaml

    from fdd.errors import ConfigError
    from fdd.paths import CONFIG_DIR

    data = yaml.safe_load((CONFIG_DIR / "train.yaml").read_text())
    data["spaces"]["forest"] = {"n_estimators": [10, 100]}
    path = tmp_path / "train.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match=r"train\.yaml: spaces: keys must be among"):
        load_train_config(path)
    with pytest.raises(ConfigError, match=r"models: must be among xgboost, adaboost"):
        load_train_config(None, {"models": ["forest"]})


def test_experiment_carries_its_windows_and_fault_episodes(experiment):
    from fdd.learn.artifacts import read_experiment

    exp = read_experiment(experiment)
    assert exp.window == {"size": 60, "stride": 30, "policy": "fault_active"}
    assert exp.metrics["stride_s"] == pytest.approx(3.0)  # 30 samples at the data's 10 Hz
    drift = [r for r in exp.dataset["runs"] if r["scenario"] == "imu_drift"]
    assert drift and all(r["faults"][0]["class"] == "ACC_Fault" for r in drift)
    assert all(r["faults"] == [] for r in exp.dataset["runs"] if r["scenario"] == "normal")
    assert exp.offset_cm() == 20.0


def test_training_reads_no_scenario_or_sim_config(campaign, monkeypatch):
    """Fault episodes and run facts come with the data: editing configs/ after simulating
    changes no trained number (here: no scenario or sim config can even be loaded)."""
    import fdd.config.scenario as scenario
    import fdd.config.sim as sim

    def refuse(*args, **kwargs):
        raise AssertionError("training read a config the data already knows")

    monkeypatch.setattr(scenario, "load_scenario", refuse)
    monkeypatch.setattr(sim, "load_sim_config", refuse)
    result = run_train(campaign, "--exp", "no-config", "--models", "xgboost", "--trials", "1")
    assert result.exit_code == 0, result.output
    delays = json.loads((campaign / "artifacts" / "no-config" / "metrics.json").read_text())
    assert delays["test"]["xgboost"]["detection_delay_s"]  # episodes from the runs' records


def test_a_model_missing_its_fixed_parameters_is_named(tmp_path):
    import yaml

    from fdd.errors import ConfigError
    from fdd.paths import CONFIG_DIR

    data = yaml.safe_load((CONFIG_DIR / "train.yaml").read_text()) | {"fixed": {}}
    path = tmp_path / "train.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(
        ConfigError, match=r"fixed\.mlp: mlp needs \['max_iter', 'n_iter_no_change'\]"
    ):
        load_train_config(path, {"models": ["mlp"]})


def test_the_default_name_changes_with_the_windows():
    from fdd.learn.artifacts import default_name

    cfg = load_train_config().model_dump(mode="json")
    a = default_name(cfg | {"window": {"size": 60, "stride": 30, "policy": "pure"}}, ["r1"])
    b = default_name(cfg | {"window": {"size": 60, "stride": 20, "policy": "pure"}}, ["r1"])
    assert a != b and a.startswith("grouped-")


def test_a_diagnoser_trained_without_a_fault_on_pure_windows_scores_it_as_unknown(
    campaign, tmp_path
):
    """One small training for three options: --policy (recorded, its own table), --without
    (leave one fault out: G_Noise's runs are then scored as a class it never saw) and
    --alarm-data (Normal driving from another seed sets the alarm thresholds)."""
    from fdd.learn.artifacts import evaluations, read_experiment

    drive = tmp_path / "drive" / "raw"
    simulated = runner.invoke(app, ["simulate", "--fault", "normal", "--runs", "2", "--duration",
                                    "30", "--seed", "7000", "--out", str(drive)])  # fmt: skip
    assert simulated.exit_code == 0, simulated.output
    for data, needle in ((campaign / "raw", "Normal runs only"), (tmp_path, "no run files")):
        refused = run_train(campaign, "--alarm-data", str(data))
        assert refused.exit_code == 2 and needle in refused.output
    table = tmp_path / "w.parquet"
    result = run_train(campaign, "--features", str(table), "--policy", "pure", "--without",
                       "G_Noise", "--models", "xgboost", "--trials", "1", "--folds", "2",
                       "--alarm-data", str(drive), "--artifacts", str(tmp_path / "a"),
                       "--exp", "lofo")  # fmt: skip
    assert result.exit_code == 0, result.output
    exp = read_experiment(tmp_path / "a" / "lofo")
    assert exp.window["policy"] == "pure" and exp.config["left_out"] == ["G_Noise"]
    assert len(exp.config["alarm_data"]["runs"]) == 2
    fitted = exp.decision("xgboost").fitted
    assert fitted["normal_source"] == "alarm data" and fitted["normal_runs"] == 2
    assert fitted["normal_hours"] == pytest.approx(exp.config["alarm_data"]["windows"] * 3.0 / 3600)
    assert "G_Noise" not in exp.metrics["classes"]
    assert all(r["class"] != "G_Noise" for r in exp.dataset["runs"])
    evaluate = ["evaluate", "--exp", str(exp.path), "--data", str(campaign / "raw"),
                "--features", str(table), "--name", "all"]  # fmt: skip
    refused = runner.invoke(app, evaluate)
    assert refused.exit_code == 2 and "--unknown-classes" in refused.output
    scored = runner.invoke(app, [*evaluate, "--unknown-classes"])
    assert scored.exit_code == 0, scored.output
    (ev,) = evaluations(read_experiment(exp.path))
    assert ev.dataset["unknown_classes"] == ["G_Noise"]
    noise = ev.metrics["models"]["xgboost"]["alarms"]["per_class"]["G_Noise"]
    assert noise["episodes"] == 4 and 0 <= noise["unknown"] <= noise["raised"] <= 4
    assert "G_Noise" not in ev.metrics["models"]["xgboost"]["per_class"]  # the known classes
    bad = run_train(campaign, "--policy", "moon")
    assert bad.exit_code == 2 and "--policy" in bad.output and "fault_active" in bad.output


def test_the_novelty_score_reads_the_selection_and_the_cross_checks():
    from fdd.learn.train import _novelty_columns

    cfg = load_train_config()
    features = ["lidar_p50", "map_offset_mean", "lidar_noise_sigma_mean",
                "gyro_tf_yaw_residual_mean", "tf_speed_max", "yaw_odom_gyro_shift",
                "lidar_dead_beams", "lidar_invalid_frac_mean"]  # fmt: skip
    keep = np.array([True, False, False, False, True, False, False, False])
    # The selection, and the map and redundancy families, noise estimates, residuals and the
    # LiDAR's health; not the room's ranges, nor the speed, nor its gaps, unless selected.
    assert cfg.alarms.novelty_features == "selected_and_cross_checks"
    assert _novelty_columns(cfg, keep, features) == (0, 1, 2, 3, 4, 5, 6)
    assert _novelty_columns(cfg, ~keep, features) == (1, 2, 3, 5, 6, 7)
    for which, cols in (("all", (0, 1, 2, 3, 4, 5, 6, 7)), ("selected", (0, 4))):
        alarms = cfg.alarms.model_copy(update={"novelty_features": which})
        assert _novelty_columns(cfg.model_copy(update={"alarms": alarms}), keep, features) == cols
