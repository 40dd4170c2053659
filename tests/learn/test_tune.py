"""A study ends at a perfect validation score, with the parameters all its trials would have
chosen; short of one it runs every trial; the median rule prunes trials that count as run."""

from __future__ import annotations

import numpy as np
import optuna
import pytest

from fdd.errors import ConfigError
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


def _tune(separation: float, tmp_path, name: str, model: str = "svm", storage=None, **over):
    cfg = load_train_config(overrides={"trials": TRIALS, "models": [model]} | over)
    storage = storage or optuna.storages.InMemoryStorage()
    fit, val = _parts(separation)
    result = tune(
        model, fit, val, cfg=cfg, protocol="grouped", seed=0, storage=storage,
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


EVERY_ROUND = {"startup_trials": 1, "models": {"xgboost": {"warmup": 0, "interval": 1}}}
HALF = 0.5  # early stopping on half the fitting runs: both classes held out, so a loss to report


def test_pruned_trials_count_as_run_and_a_resumed_study_runs_no_more():
    storage = optuna.storages.InMemoryStorage()
    result, study = _tune(
        0.5, None, "pruned", "xgboost", storage, pruning=EVERY_ROUND, early_stopping_fraction=HALF
    )
    pruned = [t for t in study.trials if t.state == optuna.trial.TrialState.PRUNED]
    assert pruned and result.pruned == len(pruned)
    assert result.n_trials == len(study.trials) == TRIALS
    assert all(t.intermediate_values for t in pruned)  # each stopped at a reported round
    best = max(
        (t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE),
        key=lambda t: (t.value, -t.number),
    )
    assert result.params == best.params
    again, study = _tune(
        0.5, None, "pruned", "xgboost", storage, pruning=EVERY_ROUND, early_stopping_fraction=HALF
    )
    assert len(study.trials) == TRIALS and again.params == result.params


def test_without_pruning_no_trial_is_pruned(tmp_path):
    import yaml

    from fdd.paths import CONFIG_DIR

    data = yaml.safe_load((CONFIG_DIR / "train.yaml").read_text())
    data["pruning"] = EVERY_ROUND | {"models": {}}  # as a config file turns it off
    data |= {"trials": TRIALS, "models": ["xgboost"], "early_stopping_fraction": HALF}
    path = tmp_path / "train.yaml"
    path.write_text(yaml.safe_dump(data))
    fit, val = _parts(0.5)
    storage = optuna.storages.InMemoryStorage()
    result = tune(
        "xgboost", fit, val, cfg=load_train_config(path), protocol="grouped", seed=0,
        storage=storage, study_name="unpruned", n_classes=2,
    )  # fmt: skip
    study = optuna.load_study(study_name="unpruned", storage=storage)
    assert result.pruned == 0 and result.n_trials == TRIALS
    assert all(t.state == optuna.trial.TrialState.COMPLETE for t in study.trials)


def test_pruning_names_the_models_that_report_a_loss():
    from fdd.errors import ConfigError

    with pytest.raises(ConfigError, match=r"pruning\.models: keys must be among mlp, xgboost"):
        load_train_config(
            None,
            {"pruning": {"startup_trials": 1, "models": {"svm": EVERY_ROUND["models"]["xgboost"]}}},
        )


def test_a_study_resumes_on_its_own_inputs_only(tmp_path, monkeypatch):
    """More trials continue a study; its trials are not taken for a study of other windows
    (features extracted again) or of another objective, nor when they carry no record."""
    storage = optuna.storages.JournalStorage(
        optuna.storages.journal.JournalFileBackend(str(tmp_path / "optuna.journal"))
    )
    first, _ = _tune(0.5, tmp_path, "resumed", storage=storage, trials=2)
    more, study = _tune(0.5, tmp_path, "resumed", storage=storage)
    assert first.n_trials == 2 and more.n_trials == len(study.trials) == TRIALS
    with pytest.raises(ConfigError, match="'resumed' holds 6 trials run on other inputs"):
        _tune(0.6, tmp_path, "resumed", storage=storage)
    with pytest.raises(ConfigError, match="other inputs"):
        _tune(0.5, tmp_path, "resumed", storage=storage, normal_weight=3.0)
    monkeypatch.setattr(tune_module, "_check_inputs", lambda study, digest: None)
    _tune(0.5, tmp_path, "unrecorded", storage=storage, trials=1)  # as an older fdd wrote it
    monkeypatch.undo()
    with pytest.raises(ConfigError, match="1 trials run on inputs it did not record"):
        _tune(0.5, tmp_path, "unrecorded", storage=storage)
