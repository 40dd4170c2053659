"""A study ends at a perfect validation score, with the parameters all its trials would have
chosen; short of one it runs every trial."""

from __future__ import annotations

import numpy as np
import optuna
import pytest

from fdd.learn import tune as tune_module
from fdd.learn.models import load_train_config
from fdd.learn.tune import Part, tune

TRIALS = 6


def _parts(separation: float) -> tuple[Part, Part]:
    """Two classes of 4 runs each, apart by ``separation`` standard deviations in one
    feature; fitting and validation parts by run."""
    rng = np.random.default_rng(0)
    groups = np.repeat([f"r{i}" for i in range(8)], 30)
    y = np.repeat(np.arange(8) % 2, 30)
    X = rng.normal(size=(len(y), 3))
    X[:, 0] += separation * y
    labels = np.where(y == 1, "Dropout", "Normal").astype(object)
    part = Part(X, y, labels, groups)
    val = np.isin(groups, ["r6", "r7"])
    return part.take(np.flatnonzero(~val)), part.take(np.flatnonzero(val))


def _tune(separation: float, tmp_path, name: str):
    cfg = load_train_config(overrides={"trials": TRIALS, "models": ["svm"]})
    storage = optuna.storages.InMemoryStorage()
    fit, val = _parts(separation)
    result = tune(
        "svm", fit, val, cfg=cfg, protocol="grouped", seed=0, storage=storage,
        study_name=name, n_classes=2,
    )  # fmt: skip
    return result, optuna.load_study(study_name=name, storage=storage)


def test_a_perfect_score_ends_the_study_with_the_same_parameters(tmp_path, monkeypatch):
    result, study = _tune(50.0, tmp_path, "easy")
    values = [t.value for t in study.trials]
    assert values[-1] == 1.0 and all(v < 1.0 for v in values[:-1])
    assert result.n_trials == len(values) < TRIALS
    monkeypatch.setattr(tune_module, "PERFECT", 2.0)  # never reached: every trial runs
    full, full_study = _tune(50.0, tmp_path, "easy-full")
    assert full.n_trials == len(full_study.trials) == TRIALS
    assert full.params == result.params and full.value == result.value == 1.0


@pytest.mark.parametrize("separation", [0.5])
def test_short_of_a_perfect_score_every_trial_runs(tmp_path, separation):
    result, study = _tune(separation, tmp_path, "hard")
    assert result.n_trials == len(study.trials) == TRIALS
    assert result.value < 1.0
