"""MiniRocket: the transform's definition on hand-made series, and the baseline under an
experiment's own grouped protocol."""

from __future__ import annotations

import numpy as np
import pytest

from fdd.errors import DataContractError
from fdd.features.table import META, read_table
from fdd.learn.artifacts import read_experiment
from fdd.learn.baseline import SECTORS, SIGNALS, dataset_windows, run_baseline
from fdd.learn.minirocket import KERNELS, MiniRocket, dilations


def test_84_kernels_with_three_weights_of_two():
    assert KERNELS.shape == (84, 3) and len({tuple(k) for k in KERNELS}) == 84


def test_dilations_cover_the_window_and_share_the_features():
    values, share = dilations(60, 9996 // 84)
    assert values[0] == 1 and values[-1] == 7  # floor(2 ** log2(59 / 8))
    assert share.sum() == 9996 // 84


def test_one_kernels_output_by_hand():
    """Kernel (0, 1, 2) at dilation 1 on a ramp x_t = t without padding: the output is
    -sum(x_t..x_t+8) + 3 (x_t + x_t+1 + x_t+2) = -9 t - 36 + 9 t + 9 = -27 everywhere."""
    rocket = MiniRocket(seed=0).fit(np.arange(20.0)[None, None, :])
    i, k = 0, 0
    taps = rocket._taps(np.arange(20.0, dtype=np.float32)[None, None, :], i, pad=False)
    out = rocket._combine(taps, k, np.array([0]))
    assert np.allclose(out, -27.0)


def test_features_are_deterministic_and_separate_easy_classes():
    from sklearn.linear_model import RidgeClassifier

    rng = np.random.default_rng(0)
    t = np.arange(60) * 0.1
    y = rng.integers(0, 2, 300)
    f = rng.uniform(0.5, 1.5, (300, 1))
    base = np.where(y[:, None] == 0, np.sin(2 * np.pi * f * t), np.sign(np.sin(2 * np.pi * f * t)))
    X = (base[:, None, :] + 0.3 * rng.standard_normal((300, 3, 60))).astype(np.float32)
    a = MiniRocket(seed=3).fit(X[:200])
    b = MiniRocket(seed=3).fit(X[:200])
    fa = a.transform(X)
    assert fa.shape == (300, 9996) and np.array_equal(fa, b.transform(X))
    assert ((fa >= 0) & (fa <= 1)).all()
    clf = RidgeClassifier(alpha=10.0).fit(fa[:200], y[:200])
    assert (clf.predict(fa[200:]) == y[200:]).mean() > 0.9


def test_baseline_follows_the_experiments_split(demo_experiment, demo_raw):
    exp = read_experiment(demo_experiment)
    frame = read_table(demo_raw.parent / "w.parquet").frame[list(META)]
    x = dataset_windows(frame.head(5), demo_raw, exp.window["size"])
    assert x.shape == (5, SECTORS + 1 + 9 + len(SIGNALS), exp.window["size"])
    result = run_baseline(exp, frame, demo_raw)
    assert len(result["folds"]["per_fold"]) == exp.config["folds"]
    p = exp.predictions
    cv = p[(p["split"] == "cv") & (p["model"] == "xgboost")]
    for k, fold in enumerate(result["folds"]["per_fold"]):  # the experiment's own outer folds
        assert fold["runs"] == sorted(set(cv.loc[cv["fold"] == k, "run_id"]))
    test = result["test"]
    assert 0.0 <= test["macro_f1"] <= 1.0 and len(test["intervals"]["macro_f1"]) == 2
    test_runs = set(exp.test_predictions(exp.primary)["run_id"])
    assert (
        sum(c["support"] for c in test["per_class"].values())
        == frame["run_id"].isin(test_runs).sum()
    )


def test_baseline_refuses_windows_that_are_not_the_experiments(demo_experiment, demo_raw):
    exp = read_experiment(demo_experiment)
    frame = read_table(demo_raw.parent / "w.parquet").frame[list(META)]
    shuffled = frame.assign(scenario=frame["scenario"].sample(frac=1, random_state=1).values)
    with pytest.raises(DataContractError, match="test runs"):
        run_baseline(exp, shuffled, demo_raw)
