import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fdd.learn import explain
from fdd.learn.artifacts import read_explanation, write_explanation
from fdd.learn.models import MODELS, AllClasses


def booster(params: dict):
    return MODELS["xgboost"].build(params, 0, None)


@settings(max_examples=60, deadline=None)
@given(
    labels=st.lists(st.sampled_from("abcde"), min_size=1, max_size=300),
    n=st.integers(1, 200),
    seed=st.integers(0, 5),
)
def test_stratified_sample_keeps_each_share(labels, n, seed):
    labels = np.array(labels)
    idx = explain.stratified_sample(labels, n, seed)
    assert len(idx) == min(n, len(labels)) and len(np.unique(idx)) == len(idx)
    for c in np.unique(labels):
        exact = (labels == c).sum() * len(idx) / len(labels)
        assert abs((labels[idx] == c).sum() - exact) < 1.0


def test_shap_values_add_up_to_the_boosters_margin(tmp_path):
    rng = np.random.default_rng(0)
    X = rng.normal(size=(300, 6))
    y = np.where(X[:, 0] > 0.5, 2, np.where(X[:, 1] > 0, 1, 3))  # class 0 absent
    model = AllClasses(booster({"n_estimators": 30, "max_depth": 3}), "xgboost", 4)
    model.fit(X, y, np.ones(len(y)))
    features = [f"f{i}" for i in range(6)]
    labels = np.array(["A", "B", "C", "D"], dtype=object)[y]
    ex = explain.explain(model, features, ["A", "B", "C", "D"], X, labels, seed=0, n_windows=1000)
    margin = model.model.predict(X, output_margin=True)  # all 300 windows are explained
    total = ex.values.sum(axis=1) + ex.base_values
    np.testing.assert_allclose(total[:, model.present_], margin, atol=1e-4)
    assert not ex.values[:, :, 0].any()  # the absent class explains nothing
    assert ex.global_ranking().index[0] in ("f0", "f1")

    write_explanation(tmp_path, "xgboost", ex, seed=0)
    back = read_explanation(tmp_path)
    np.testing.assert_array_equal(back.values, ex.values)
    assert back.features == features and list(back.labels) == list(labels)


def test_load_without_shap_names_the_file(tmp_path):
    with pytest.raises(Exception, match=r"shap_values\.npz"):
        read_explanation(tmp_path)


def test_two_classes_get_opposite_shap_values():
    rng = np.random.default_rng(1)
    X = rng.normal(size=(200, 4))
    y = np.where(X[:, 0] > 0, 1, 3)
    model = AllClasses(booster({"n_estimators": 20, "max_depth": 2}), "xgboost", 4)
    model.fit(X, y, np.ones(len(y)))
    labels = np.array(["A", "B", "C", "D"], dtype=object)[y]
    ex = explain.explain(
        model, [f"f{i}" for i in range(4)], ["A", "B", "C", "D"], X, labels, 0, n_windows=1000
    )
    margin = model.model.predict(X, output_margin=True)  # log-odds of class code 3 (D)
    np.testing.assert_allclose(
        ex.values[:, :, 3].sum(axis=1) + ex.base_values[3], margin, atol=1e-4
    )
    np.testing.assert_array_equal(ex.values[:, :, 1], -ex.values[:, :, 3])


def test_two_classes_stop_early_on_their_logistic_loss():
    """With two classes XGBoost has one logistic output: early stopping must use logloss."""
    rng = np.random.default_rng(2)
    X = rng.normal(size=(300, 3))
    y = np.where(X[:, 0] > 0, 1, 4)
    model = AllClasses(MODELS["xgboost"].build({"n_estimators": 200}, 0, 5), "xgboost", 5)
    model.fit(X[:200], y[:200], np.ones(200), eval_set=(X[200:], y[200:]))
    assert model.model.best_iteration < 199  # it stopped on the held-out loss
    assert (model.predict(X[200:]) == y[200:]).mean() > 0.9
