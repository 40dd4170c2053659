"""``fdd train``: nested cross-validation with Optuna-tuned models, then a final test score.

Per outer fold, feature selection and every model's study see only that fold's training
part, and inside it the study's validation runs never inform the selection its candidates
are fitted on; each fold is scored once, by the model its study chose. The final models are
selected, tuned and refitted on all training data and scored once on the test set. Under
``grouped`` (the default) every split is by run; under ``paper`` splits are by window, so
scores leak, and every output says ``leaky: true``.
"""

from __future__ import annotations

from collections.abc import Callable
from fnmatch import fnmatch
from pathlib import Path

import numpy as np
import pandas as pd

from fdd.config.features import WindowConfig
from fdd.config.train import TrainConfig
from fdd.errors import DataContractError
from fdd.faults.base import NORMAL
from fdd.faults.catalog import CLASSES
from fdd.features.pool import pool
from fdd.features.table import FeatureTable
from fdd.learn import explain, magnitude, split
from fdd.learn.alarms import alarms_by_run, driving_runs, fit_from_predictions
from fdd.learn.artifacts import Experiment, study_storage, write_experiment
from fdd.learn.calibration import calibration_summary
from fdd.learn.evaluate import (
    alarm_metrics,
    classification_metrics,
    fault_episodes,
    held_out_metrics,
    stride_seconds,
)
from fdd.learn.models import MODELS, check_models, load_train_config
from fdd.learn.novelty import Novelty, cross_checked
from fdd.learn.studies import Plan, fit_all
from fdd.learn.tune import Part
from fdd.threads import default_workers


def check_windows(df: pd.DataFrame, cfg: TrainConfig) -> list[str]:
    """The classes to learn, in the canonical order; clear errors for unusable data."""
    if df.empty:
        raise DataContractError("no windows to train on; simulate runs and extract features")
    classes = [c for c in CLASSES if c in set(df["label"])]
    if len(classes) < 2:
        raise DataContractError(f"training needs at least two classes; the data has {classes}")
    n_runs = df["run_id"].nunique()
    if cfg.protocol == "grouped" and n_runs < cfg.folds + 1:
        raise DataContractError(
            f"{n_runs} runs are too few for a test set and {cfg.folds} folds by run; "
            "lower --folds or simulate more runs"
        )
    return classes


def experiment_config(cfg: TrainConfig, table: FeatureTable) -> dict:
    """What an experiment was trained with: the train config, the windows of its features
    table, and whether its protocol leaks."""
    return cfg.model_dump(mode="json") | {"window": table.window, "leaky": cfg.protocol == "paper"}


def check_alarm_windows(alarm: FeatureTable, table: FeatureTable, run_ids: list[str]) -> None:
    """Refuse, in one line, Normal driving for the alarm thresholds that is not: runs of a
    fault, or runs the experiment trains on (the final model would have seen them)."""
    if alarm.frame.empty:
        raise DataContractError("--alarm-data: no windows (runs too short?)")
    faulty = sorted(r for r, rec in alarm.runs.items() if rec["class"] != NORMAL)
    if faulty:
        raise DataContractError(
            f"--alarm-data must hold Normal runs only; {len(faulty)} are of a fault "
            f"({', '.join(faulty[:3])})"
        )
    hashes = {table.runs[r]["config_hash"] for r in run_ids}
    seen = sorted(r for r, rec in alarm.runs.items() if rec["config_hash"] in hashes)
    if seen:
        raise DataContractError(
            f"--alarm-data: {len(seen)} runs are training runs too ({', '.join(seen[:3])}); "
            "simulate Normal driving from another campaign seed "
            "(configs/campaigns/normal_calibration.yaml)"
        )


def total_steps(cfg: TrainConfig) -> int:
    """Progress steps of a training: every trial and fitted model, the magnitude regressors
    and the SHAP values."""
    explained = any(MODELS[m].explainable for m in cfg.models)
    return (cfg.folds + 1) * len(cfg.models) * (cfg.trials + 1) + explained + 1


def train(
    table: FeatureTable,
    cfg: TrainConfig,
    exp_dir: Path,
    *,
    storage_url: str | None = None,
    workers: int | None = None,
    data_dir: Path | None = None,
    run_ids: list[str] | None = None,
    left_out: list[str] | None = None,
    alarm_table: FeatureTable | None = None,
    on_step: Callable[[str], None] | None = None,
) -> Experiment:
    """Train and evaluate every model of ``cfg`` on the windows of ``table``; write the
    experiment.

    ``run_ids`` (default: every run of the table) are the runs the experiment uses,
    including any that gave no window; ``left_out`` names the classes whose runs were left
    out of them, recorded; ``data_dir`` is recorded as where they came from;
    ``alarm_table`` holds windows of Normal runs the experiment never trains on, the hours
    its alarm thresholds are set on (``fdd.learn.alarms.fit_layer``; default: the folds'
    held-out Normal runs);
    ``storage_url`` is Optuna's RDB (default: a journal in the experiment); ``workers``
    processes run the studies (default: one per core; the models do not depend on it).
    """
    import optuna

    from fdd.provenance import provenance

    code = provenance()  # the commit that starts the training is the code that runs it
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    check_models(cfg, "train config")
    df = table.frame
    if run_ids is not None:
        absent = sorted(set(run_ids) - set(table.runs))
        if absent:
            raise DataContractError(
                f"{len(absent)} runs to train on are not in the features table "
                f"({', '.join(absent[:5])}); extract features of their folder again"
            )
        df = df[df["run_id"].isin(set(run_ids))]
    df = df.reset_index(drop=True)
    classes = check_windows(df, cfg)
    if alarm_table is not None:
        check_alarm_windows(alarm_table, table, sorted(set(df["run_id"])))
    known = pool()
    unknown = [f for f in table.features if f not in known]
    if unknown:
        raise DataContractError(
            f"the features table has {len(unknown)} features this fdd does not compute "
            f"({', '.join(unknown[:3])}); extract features again"
        )
    features = [
        f
        for f in table.features
        if known[f].family in cfg.families and not any(fnmatch(f, p) for p in cfg.exclude)
    ]
    X = df[features].to_numpy(dtype=float)
    labels = df["label"].to_numpy(dtype=object)
    y = np.array([classes.index(c) for c in labels])
    groups = df["run_id"].to_numpy(dtype=object)
    protocol, seed = cfg.protocol, cfg.seed
    study_storage(Path(exp_dir), storage_url)  # a bad URL fails before any work
    step = on_step or (lambda _: None)

    train_idx, test_idx = split.test_split(
        protocol, y, groups, df["scenario"].to_numpy(dtype=object), cfg.test_fraction, seed
    )
    if len(np.unique(y[train_idx])) < 2:
        raise DataContractError("the training split holds a single class")
    whole = Part(X, y, labels, groups)
    train_part = whole.take(train_idx)
    predictions = []
    fold_metrics: dict[str, list[dict]] = {m: [] for m in cfg.models}
    outer = split.folds(protocol, train_part.y, train_part.groups, cfg.folds, seed)
    parts = {f"fold{k}": train_part.take(tr) for k, (tr, _) in enumerate(outer)}
    parts["final"] = train_part
    plan = Plan(features, classes, cfg, Path(exp_dir), storage_url)
    fitted = fit_all(parts, plan, workers or default_workers(), step)
    for k, (tr, va) in enumerate(outer):
        rows, fold = train_idx[va], train_idx[tr]
        scored: dict[tuple[int, ...], np.ndarray] = {}  # novelty by its columns: fitted once
        for name in cfg.models:
            model, keep, result = fitted[f"fold{k}"][name]
            cols = _novelty_columns(cfg, keep, features)
            if cols not in scored:
                fold_novelty = _fit_novelty(X[fold], y[fold], groups[fold], features, cols, seed)
                scored[cols] = fold_novelty.score(X[rows][:, cols])
            s = model.scores(X[rows][:, keep])
            pred = s.argmax(axis=1)
            m = classification_metrics(
                [classes[i] for i in y[rows]], [classes[i] for i in pred], s, classes
            )
            m["best_params"], m["validation_macro_f1"] = result.params, result.value
            m["trials"], m["pruned_trials"] = result.n_trials, result.pruned
            fold_metrics[name].append(m)
            frame = _prediction_frame(df, rows, name, "cv", k, pred, s, classes)
            frame["novelty"] = scored[cols]
            predictions.append(frame)

    window = WindowConfig.model_validate(table.window)
    t_start, t_end = df["t_start"].to_numpy(), df["t_end"].to_numpy()
    stride_s = stride_seconds(t_start, t_end, window.size, window.stride)
    window_s = stride_s * window.size / window.stride
    test_runs = groups[test_idx]
    episodes = fault_episodes(table.runs, test_runs, t_end[test_idx])
    test_scenario = df["scenario"].to_numpy(dtype=object)[test_idx]
    cv_frame = pd.concat(predictions)  # every fold's held-out windows
    test_metrics, selected, finals, decisions, novelties = {}, {}, {}, {}, {}
    by_columns: dict[tuple[int, ...], Novelty] = {}  # one novelty model per set of columns
    for name, (model, keep, result) in fitted["final"].items():
        s = model.scores(X[test_idx][:, keep])
        cols = _novelty_columns(cfg, keep, features)
        if cols not in by_columns:
            part = (X[train_idx], y[train_idx], groups[train_idx])
            by_columns[cols] = _fit_novelty(*part, features, cols, seed)
        novelties[name] = by_columns[cols]
        novel, evidence = novelties[name].assess(X[test_idx][:, cols], s)
        pred = s.argmax(axis=1)
        predicted = np.array([classes[i] for i in pred], dtype=object)
        m = held_out_metrics(
            [classes[i] for i in y[test_idx]], predicted, s, classes, run_id=test_runs,
            t_start=t_start[test_idx], t_end=t_end[test_idx], scenario=test_scenario,
            episodes=episodes, stride_s=stride_s, seed=seed,
        )  # fmt: skip
        m["best_params"], m["trials"] = result.params, result.n_trials
        m["pruned_trials"] = result.pruned
        frame = _prediction_frame(df, test_idx, name, "test", -1, pred, s, classes)
        layer = fit_from_predictions(
            cv_frame[cv_frame["model"] == name], table.runs, classes, stride_s=stride_s,
            window_s=window_s,
            normal_weight=cfg.normal_weight, budget_per_hour=cfg.alarms.false_alarms_per_hour,
            clear_at=cfg.alarms.clear_at, unknown_share=cfg.alarms.unknown_share,
            driving=_driving(alarm_table, features, keep, model, novelties[name]),
            summable=cross_checked(list(novelties[name].features)),
        )  # fmt: skip
        decisions[name] = layer
        decision, fault, raised = alarms_by_run(
            layer, s, test_runs, t_end[test_idx], novel, evidence
        )
        m["alarms"] = alarm_metrics(
            raised, decision, run_id=test_runs, t_end=t_end[test_idx],
            scenario=test_scenario, episodes=episodes, stride_s=stride_s,
            window_s=window_s, seed=seed,
        )  # fmt: skip
        m["calibration"] = calibration_summary(s, y[test_idx], layer.temperature)
        frame["alarm"], frame["p_fault"], frame["novelty"] = decision, fault, novel
        test_metrics[name] = m
        selected[name] = [f for f, kept in zip(features, keep, strict=True) if kept]
        finals[name] = model
        predictions.append(frame)

    mags, units = magnitude.window_magnitudes(df, table.runs)
    fit_mags, fit_labels = mags[train_idx], labels[train_idx]
    regressors = magnitude.fit_regressors(
        X[train_idx], fit_labels, fit_mags, cfg.magnitude.model_dump(), seed
    )
    trained_on = {
        c: magnitude.span(fit_mags[(fit_labels == c) & np.isfinite(fit_mags)]) for c in regressors
    }
    ages = magnitude.window_ages(df, table.runs)
    onsets = df["t_end"].to_numpy(dtype=float) - ages
    age_regressors = magnitude.fit_regressors(
        X[train_idx], fit_labels, ages[train_idx], cfg.magnitude.model_dump(), seed,
        levels=onsets[train_idx], min_levels=magnitude.ONSETS,
    )  # fmt: skip
    aged_on = {
        c: magnitude.span(ages[train_idx][(fit_labels == c) & np.isfinite(ages[train_idx])])
        for c in age_regressors
    }
    step("magnitude done")
    metrics = {
        "protocol": protocol,
        "leaky": protocol == "paper",
        "classes": classes,
        "n_windows": len(df),
        "n_runs": int(df["run_id"].nunique()),
        "n_test_windows": len(test_idx),
        "n_test_runs": int(pd.unique(test_runs).size),
        "stride_s": stride_s,
        "folds": {
            name: {
                "per_fold": ms,
                "macro_f1_mean": float(np.mean([x["macro_f1"] for x in ms])),
                "macro_f1_std": float(np.std([x["macro_f1"] for x in ms])),
            }
            for name, ms in fold_metrics.items()
        },
        "test": test_metrics,
        "magnitude": magnitude.magnitude_metrics(
            regressors, X[test_idx], labels[test_idx], mags[test_idx], groups[test_idx],
            units=units, trained_on=trained_on,
        ),
        "age": magnitude.magnitude_metrics(
            age_regressors, X[test_idx], labels[test_idx], ages[test_idx], groups[test_idx],
            units=dict.fromkeys(age_regressors, magnitude.AGE), trained_on=aged_on,
            relative=False,
        ),
    }  # fmt: skip
    explanation = None
    explained = next((m for m in cfg.models if MODELS[m].explainable), None)
    if explained:
        keep = np.isin(features, selected[explained])
        ex = explain.explain(
            finals[explained],
            selected[explained],
            classes,
            X[test_idx][:, keep],
            labels[test_idx],
            seed,
            cfg.shap_windows,
        )
        explanation = (explained, ex)
        step(f"{explained} SHAP done")
    return write_experiment(
        Path(exp_dir),
        config=experiment_config(cfg, table)
        | {"left_out": left_out or [], "alarm_data": _source(alarm_table)},
        metrics=metrics,
        dataset=_dataset_record(df, table, data_dir, run_ids),
        versions=code | _library_versions(),
        selected=selected,
        finals=finals,
        magnitudes={
            "features": features,
            "regressors": regressors,
            "units": units,
            "ages": age_regressors,
        }
        if regressors or age_regressors
        else None,
        decisions=decisions,
        novelties=novelties,
        predictions=pd.concat(predictions),
        explanation=explanation,
        seed=seed,
    )


def _dataset_record(
    df: pd.DataFrame, table: FeatureTable, data_dir: Path | None, run_ids: list[str] | None
) -> dict:
    """The runs (with their records) and windows an experiment used, for its report."""
    windows = df.groupby(["scenario", "label"]).size().rename("windows").reset_index()
    used = sorted(run_ids if run_ids is not None else table.runs)
    return {
        "data": str(Path(data_dir).resolve()) if data_dir else None,
        "runs": [table.runs[r] for r in used],
        "windows": windows.to_dict(orient="records"),
    }


def _novelty_columns(cfg: TrainConfig, keep: np.ndarray, features: list[str]) -> tuple[int, ...]:
    """The candidate features' columns a model's novelty score reads: the model's selection
    and the cross-checks, the selection alone, or every one (``alarms.novelty_features``)."""
    which = cfg.alarms.novelty_features
    if which == "all":
        return tuple(range(len(features)))
    read = set(np.flatnonzero(keep).tolist())
    if which == "selected_and_cross_checks":
        read |= set(np.flatnonzero(cross_checked(features)).tolist())
    return tuple(sorted(read))


def _fit_novelty(X, y, groups, features: list[str], cols: tuple[int, ...], seed: int) -> Novelty:
    return Novelty.fit(X[:, cols], y, groups, [features[i] for i in cols], seed)


def _driving(alarm: FeatureTable | None, features: list[str], keep, model, novelty: Novelty):
    """The alarm table's runs as the final model and its novelty model score them."""
    if alarm is None:
        return None
    a = alarm.frame
    runs, t_end = a["run_id"].to_numpy(dtype=object), a["t_end"].to_numpy(dtype=float)
    scores = model.scores(a[features].to_numpy(dtype=float)[:, keep])
    values = a[list(novelty.features)].to_numpy(dtype=float)
    novel, evidence = novelty.assess(values, scores)
    return driving_runs(scores, runs, t_end, novel, evidence, values)


def _source(alarm: FeatureTable | None) -> dict | None:
    """What the alarm thresholds were set on, for the experiment's config."""
    if alarm is None:
        return None
    return {"runs": sorted(alarm.runs), "windows": len(alarm.frame)}


def _prediction_frame(df, rows, model, split_name, fold, pred, s, classes) -> pd.DataFrame:
    out = df.loc[rows, ["run_id", "scenario", "label", "t_start", "t_end", "window_start"]].copy()
    out["model"], out["split"], out["fold"] = model, split_name, fold
    out["predicted"] = [classes[i] for i in pred]
    for i, c in enumerate(classes):
        out[f"score_{c}"] = s[:, i]
    return out


def _library_versions() -> dict[str, str]:
    import optuna
    import sklearn
    import xgboost

    return {
        "sklearn": sklearn.__version__,
        "xgboost": xgboost.__version__,
        "optuna": optuna.__version__,
    }


def train_dataset(
    data: Path,
    *,
    artifacts: Path,
    features: Path | None = None,
    exp: str | None = None,
    campaign: Path | None = None,
    config: Path | None = None,
    overrides: dict | None = None,
    storage_url: str | None = None,
    workers: int | None = None,
    policy: str | None = None,
    stride: int | None = None,
    without: list[str] | None = None,
    alarm_data: Path | None = None,
    on_features: Callable[[int, int], None] | None = None,
    on_step: Callable[[str], None] | None = None,
) -> Experiment:
    """``fdd train``: the train config (with ``overrides``), the runs of ``campaign`` (each
    checked to be finished with the campaign's config), their features (extracted when
    missing or stale; under a ``policy`` or ``stride`` other than configs/features.yaml's,
    by default into a table named for them, ``features_name``, so the default table stays)
    and the experiment
    ``artifacts/<exp>`` (named from the config and the runs by default). Runs of the classes
    ``without`` are left out: a diagnoser for which they are unknown faults. ``alarm_data``
    (a folder of Normal runs from another campaign seed; features extracted as for ``data``)
    sets the alarm thresholds."""
    from fdd.config.features import load_features_config
    from fdd.dataset.batch import campaign_runs
    from fdd.features.extract import default_features_path, ensure_features, features_name
    from fdd.learn.artifacts import default_name

    cfg = load_train_config(config, overrides)
    if storage_url:
        study_storage(Path(artifacts), storage_url)  # a bad URL fails before any work
    configured = load_features_config().window
    window = WindowConfig.model_validate(
        configured.model_dump()
        | {"policy": policy or configured.policy, "stride": stride or configured.stride}
    )
    run_ids = campaign_runs(campaign, data) if campaign is not None else None
    path = features or default_features_path(data).with_name(features_name(window, configured))
    table = ensure_features(data, path, window, on_run=on_features)
    alarm_table = None
    if alarm_data is not None:
        alarm_path = default_features_path(alarm_data).with_name(path.name)
        alarm_table = ensure_features(alarm_data, alarm_path, window, on_run=on_features)
    if without:
        run_ids = [r for r in (run_ids if run_ids is not None else table.runs)
                   if table.runs[r]["class"] not in without]  # fmt: skip
    used = run_ids if run_ids is not None else list(table.runs)
    name = exp or default_name(experiment_config(cfg, table), used)
    return train(
        table,
        cfg,
        Path(artifacts) / name,
        storage_url=storage_url,
        workers=workers,
        data_dir=data,
        run_ids=run_ids,
        left_out=sorted(without or []),
        alarm_table=alarm_table,
        on_step=on_step,
    )
