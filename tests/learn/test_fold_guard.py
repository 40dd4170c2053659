"""Selection and tuning stay inside the fold, at the level of ``train()``: every stage's runs
are recorded, and a feature informative only on one fold's held-out runs is never selected
(so never tuned on) for that fold, while the folds that train on those runs do find it."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from fdd.features.table import read_table
from fdd.learn import split, studies
from fdd.learn import train as train_module
from fdd.learn.models import load_train_config

PLANTED = "lidar_p95"  # its values are replaced by the plant
TRACKER = "lidar_p5"  # its values are replaced by a code of the run, to see who a selector saw


@pytest.fixture(scope="module")
def table(demo_experiment):
    """The demo fixture's windows (written by the training of ``demo_experiment``)."""
    return read_table(demo_experiment.parent.parent / "w.parquet")


def fold_runs(frame: pd.DataFrame, cfg) -> tuple[set, list[tuple[set, set]]]:
    """Test runs and per outer fold (training runs, held-out runs), as ``train`` splits."""
    classes = train_module.check_windows(frame, cfg)  # train's own class order
    y = np.array([classes.index(c) for c in frame["label"]])
    groups = frame["run_id"].to_numpy(dtype=object)
    train_idx, test_idx = split.test_split(
        cfg.protocol,
        y,
        groups,
        frame["scenario"].to_numpy(dtype=object),
        cfg.test_fraction,
        cfg.seed,
    )
    tr_groups = groups[train_idx]
    folds = [
        (set(tr_groups[a]), set(tr_groups[b]))
        for a, b in split.folds(cfg.protocol, y[train_idx], tr_groups, cfg.folds, cfg.seed)
    ]
    return set(groups[test_idx]), folds


def test_selection_and_tuning_never_see_held_out_or_test_runs(table, tmp_path, monkeypatch):
    cfg = load_train_config(overrides={"models": ["xgboost"], "folds": 3, "trials": 2})
    frame = table.frame.copy()
    runs = sorted(frame["run_id"].unique())
    code = {r: float(i) for i, r in enumerate(runs)}
    frame[TRACKER] = frame["run_id"].map(code)
    test_runs, folds = fold_runs(frame, cfg)
    held_out = folds[0][1]
    # The plant: the class on fold 0's held-out runs, a constant everywhere else.
    classes = sorted(set(frame["label"]))
    on = frame["run_id"].isin(held_out).to_numpy()
    frame[PLANTED] = np.where(on, frame["label"].map(classes.index) + 1.0, 0.0)

    events: list[tuple[str, set, list]] = []  # (stage, runs, selected features or [])
    real_selector, real_tune, real_fit = studies.FeatureSelector, studies.tune, studies.fit_model

    class Recording(real_selector):
        def fit(self, X, y):
            fitted = super().fit(X, y)
            seen = {runs[int(c)] for c in np.unique(X[TRACKER])}
            events.append(("select", seen, list(X.columns[fitted.get_support()])))
            return fitted

    validation: list[set] = []  # per study, its validation runs

    def tune(name, fit, val, **kw):
        events.append((f"tune {kw['study_name']}", set(fit.groups) | set(val.groups), []))
        validation.append(set(val.groups))
        return real_tune(name, fit, val, **kw)

    def fit_model(name, params, part, *args):
        events.append(("fit", set(part.groups), []))
        return real_fit(name, params, part, *args)

    monkeypatch.setattr(studies, "FeatureSelector", Recording)
    monkeypatch.setattr(studies, "tune", tune)
    monkeypatch.setattr(studies, "fit_model", fit_model)
    # One worker, so every stage runs in this process, where the recorders are.
    exp = train_module.train(replace(table, frame=frame), cfg, tmp_path / "exp", workers=1)

    # The folds train() used are the ones computed here (its predictions say which).
    cv = exp.predictions[exp.predictions["split"] == "cv"]
    for k, (_, out) in enumerate(folds):
        assert set(cv.loc[cv["fold"] == k, "run_id"]) == out
    # Each tag (fold or final): two selections (inner fitting runs, whole part), a study, a fit.
    stages = [e[0].split()[0] for e in events]
    assert stages == ["select", "select", "tune", "fit"] * (len(folds) + 1), stages
    segments = [events[i : i + 4] for i in range(0, len(events), 4)]
    for k, segment in enumerate(segments):
        allowed = folds[k][0] if k < len(folds) else set().union(*(a | b for a, b in folds))
        tag = f"fold{k}" if k < len(folds) else "final"
        assert segment[2][0].endswith(f".xgboost-{tag}")
        for stage, seen, _ in segment:
            assert seen <= allowed, (tag, stage, sorted(seen - allowed))
            assert not seen & test_runs, (tag, stage)  # the test runs wait for the end
        # The study's validation runs inform neither the selection its trials use ...
        val = validation[k]
        assert val and not segment[0][1] & val, (tag, sorted(segment[0][1] & val))
        assert segment[0][1] | val == segment[2][1]
        # ... while the refit after tuning selects on the whole part.
        assert segment[1][1] == segment[3][1] == segment[2][1]
    inner0, whole0 = segments[0][0][2], segments[0][1][2]
    assert PLANTED not in inner0 and PLANTED not in whole0  # fold 0: a constant, dropped
    others = [name for seg in segments[1:] for _, _, chosen in seg[:2] for name in chosen]
    assert PLANTED in others  # where its runs are training runs, the plant is found
