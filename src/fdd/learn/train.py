"""``fdd train``: nested cross-validation with Optuna-tuned models, then a final test score.

Per outer fold, feature selection and every model's study see only that fold's training
part; each fold is scored once, by the model its study chose. The final models are selected,
tuned and refitted on all training data and scored once on the test set. Under ``grouped``
(the default) every split is by run; under ``paper`` splits are by window, so scores leak,
and every output says ``leaky: true``.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from fdd.atomic import atomic_path
from fdd.config import CLASSES, TrainConfig
from fdd.errors import DataContractError
from fdd.features.registry import load_all
from fdd.features.select import FeatureSelector
from fdd.learn import explain, split
from fdd.learn.evaluate import (
    classification_metrics,
    detection_delays,
    false_alarms_per_hour,
    fault_episodes,
)
from fdd.learn.tune import Part, fit_model, storage_for, tune


@dataclass(frozen=True)
class Experiment:
    path: Path
    metrics: dict
    leaky: bool


def _write_json(path: Path, data) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(data, indent=2, sort_keys=True, default=float))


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


def train(
    df: pd.DataFrame,
    cfg: TrainConfig,
    exp_dir: Path,
    *,
    storage_url: str | None = None,
    data_dir: Path | None = None,
    run_ids: list[str] | None = None,
    on_step: Callable[[str], None] | None = None,
) -> Experiment:
    """Train and evaluate every model of ``cfg`` on the windows ``df``; write the experiment.

    ``data_dir``, the run folder the windows came from, adds each run's samples, end reason
    and config hash to the experiment's dataset record; ``run_ids`` (default: every finished
    run there) are the runs the windows were taken from, including any that gave no window.
    """
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    classes = check_windows(df, cfg)
    df = df.reset_index(drop=True)
    features = [c for c in load_all() if c in df.columns]
    X = df[features].to_numpy(dtype=float)
    labels = df["label"].to_numpy(dtype=object)
    y = np.array([classes.index(c) for c in labels])
    groups = df["run_id"].to_numpy(dtype=object)
    protocol, seed = cfg.protocol, cfg.seed
    storage = storage_for(Path(exp_dir), storage_url)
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

    def fit_and_score(tr: Part, name: str, study: str):
        selector = FeatureSelector(cfg.selection.threshold, cfg.selection.k, seed).fit(
            pd.DataFrame(tr.X, columns=features), tr.labels
        )
        keep = selector.get_support()
        tr_sel = Part(tr.X[:, keep], tr.y, tr.labels, tr.groups)
        result = tune(
            name,
            tr_sel,
            cfg=cfg,
            protocol=protocol,
            seed=seed,
            storage=storage,
            study_name=study,
            n_classes=len(classes),
            on_trial=lambda: step(f"{study} trial"),
        )
        model = fit_model(name, result.params, tr_sel, cfg, protocol, seed, len(classes))
        return model, keep, result

    outer = split.folds(protocol, train_part.y, train_part.groups, cfg.folds, seed)
    for k, (tr, va) in enumerate(outer):
        for name in cfg.models:
            model, keep, result = fit_and_score(train_part.take(tr), name, f"{name}-fold{k}")
            rows = train_idx[va]
            s = model.scores(X[rows][:, keep])
            pred = s.argmax(axis=1)
            m = classification_metrics(
                [classes[i] for i in y[rows]], [classes[i] for i in pred], s, classes
            )
            m["best_params"], m["validation_macro_f1"] = result.params, result.value
            fold_metrics[name].append(m)
            predictions.append(_prediction_frame(df, rows, name, "cv", k, pred, s, classes))
            step(f"{name} fold {k} done")

    test_metrics, selected, finals, kept = {}, {}, {}, {}
    for name in cfg.models:
        model, keep, result = fit_and_score(train_part, name, f"{name}-final")
        kept[name] = keep
        s = model.scores(X[test_idx][:, keep])
        pred = s.argmax(axis=1)
        true = [classes[i] for i in y[test_idx]]
        m = classification_metrics(true, [classes[i] for i in pred], s, classes)
        m["best_params"] = result.params
        predicted = np.array([classes[i] for i in pred], dtype=object)
        m["false_alarms_per_hour"] = false_alarms_per_hour(
            predicted, df["scenario"].to_numpy(dtype=object)[test_idx], cfg.window.stride / 10.0
        )
        m["detection_delay_s"] = detection_delays(
            groups[test_idx],
            df["t_start"].to_numpy()[test_idx],
            df["t_end"].to_numpy()[test_idx],
            predicted,
            fault_episodes(df.iloc[test_idx]),
        )
        test_metrics[name] = m
        selected[name] = [f for f, kept in zip(features, keep, strict=True) if kept]
        finals[name] = model
        predictions.append(_prediction_frame(df, test_idx, name, "test", -1, pred, s, classes))
        step(f"{name} final done")

    metrics = {
        "protocol": protocol,
        "leaky": protocol == "paper",
        "classes": classes,
        "n_windows": len(df),
        "n_runs": int(df["run_id"].nunique()),
        "n_test_windows": len(test_idx),
        "n_test_runs": int(pd.unique(groups[test_idx]).size),
        "folds": {
            name: {
                "per_fold": ms,
                "macro_f1_mean": float(np.mean([x["macro_f1"] for x in ms])),
                "macro_f1_std": float(np.std([x["macro_f1"] for x in ms])),
            }
            for name, ms in fold_metrics.items()
        },
        "test": test_metrics,
    }
    exp_dir = Path(exp_dir)
    _save(exp_dir, cfg, metrics, selected, finals, pd.concat(predictions), classes)
    _write_json(exp_dir / "dataset.json", _dataset_record(df, data_dir, run_ids))
    if "xgboost" not in finals:  # files an earlier run of this --exp may have left
        for stale in (explain.VALUES_FILE, explain.RANKING_FILE, "model_xgboost.json"):
            (exp_dir / stale).unlink(missing_ok=True)
    if "xgboost" in finals:
        rows = X[test_idx][:, kept["xgboost"]]
        explanation = explain.explain(
            finals["xgboost"],
            selected["xgboost"],
            classes,
            rows,
            labels[test_idx],
            seed,
            cfg.shap_windows,
        )
        explain.save(explanation, exp_dir, seed)
        step("xgboost SHAP done")
    return Experiment(exp_dir, metrics, protocol == "paper")


def _dataset_record(df: pd.DataFrame, data_dir: Path | None, run_ids: list[str] | None) -> dict:
    """The runs and windows an experiment used, per scenario and class, for its report."""
    from fdd.dataset.info import finished_runs

    windows = df.groupby(["scenario", "label"]).size().rename("windows").reset_index()
    with_windows = df[["run_id", "scenario"]].drop_duplicates()
    runs = []
    if data_dir:
        wanted = set(run_ids) if run_ids is not None else None
        runs = finished_runs(data_dir, wanted)
    known = {r["run_id"] for r in runs}
    runs += [
        {"run_id": r, "scenario": s}
        for r, s in with_windows.itertuples(index=False)
        if r not in known
    ]
    return {
        "data": str(Path(data_dir).resolve()) if data_dir else None,
        "runs": sorted(runs, key=lambda r: r["run_id"]),
        "windows": windows.to_dict(orient="records"),
    }


def _prediction_frame(df, rows, model, split_name, fold, pred, s, classes) -> pd.DataFrame:
    out = df.loc[rows, ["run_id", "scenario", "label", "t_start", "t_end", "window_start"]].copy()
    out["model"], out["split"], out["fold"] = model, split_name, fold
    out["predicted"] = [classes[i] for i in pred]
    for i, c in enumerate(classes):
        out[f"score_{c}"] = s[:, i]
    return out


def _save(exp_dir, cfg, metrics, selected, finals, predictions, classes) -> None:
    import joblib

    from fdd.dataset.batch import provenance

    exp_dir.mkdir(parents=True, exist_ok=True)
    _write_json(exp_dir / "metrics.json", metrics)
    _write_json(exp_dir / "selected_features.json", selected)
    _write_json(exp_dir / "config.json", cfg.model_dump(mode="json") | {"leaky": metrics["leaky"]})
    _write_json(exp_dir / "versions.json", provenance() | _library_versions())
    with atomic_path(exp_dir / "predictions.parquet") as tmp:
        predictions.to_parquet(tmp, index=False)
    for name, model in finals.items():
        if name == "xgboost":
            with atomic_path(exp_dir / "model_xgboost.json") as tmp:
                model.model.get_booster().save_model(str(tmp))
        with atomic_path(exp_dir / f"model_{name}.joblib") as tmp:
            joblib.dump({"model": model, "features": selected[name], "classes": classes}, tmp)


def _library_versions() -> dict[str, str]:
    import optuna
    import sklearn
    import xgboost

    return {
        "sklearn": sklearn.__version__,
        "xgboost": xgboost.__version__,
        "optuna": optuna.__version__,
    }


def require_finished(run_ids: list[str], source: str, data: Path) -> None:
    """Every run of ``run_ids`` (a campaign's) must have finished in ``data``; checked before
    any feature extraction. Some may yield no window: a dropout scenario whose ON phases are
    shorter than a window has no pure window."""
    from fdd.dataset.info import finished_runs

    done = {r["run_id"] for r in finished_runs(data, set(run_ids))}
    missing = [r for r in run_ids if r not in done]
    if missing:
        shown = ", ".join(missing[:5]) + (" ..." if len(missing) > 5 else "")
        raise DataContractError(
            f"{source} plans {len(run_ids)} runs; {len(missing)} are not finished in {data} "
            f"({shown}); simulate the campaign into that folder first"
        )


def restrict_to_runs(df: pd.DataFrame, run_ids: list[str]) -> pd.DataFrame:
    """The windows of ``run_ids`` only (a campaign's runs out of a shared dataset folder)."""
    return df[df["run_id"].isin(set(run_ids))].reset_index(drop=True)


def ensure_features(data: Path, features: Path, cfg: TrainConfig, on_run=None) -> pd.DataFrame:
    """The windows file, recomputed when missing or stale (a run file newer than it, a run
    added or removed, a feature of the pool missing, or other window settings)."""
    import pyarrow.parquet as pq

    from fdd.features.extract import extract_features

    runs = sorted(Path(data).glob("scenario=*/*.parquet"))
    if features.exists() and runs:
        meta = pq.read_schema(features).metadata or {}
        settings = json.loads(meta.get(b"fdd.window", b"{}"))
        stored = pd.read_parquet(features, columns=["run_id"])["run_id"].unique()
        names = set(pq.read_schema(features).names)
        fresh = (
            settings == cfg.window.model_dump()
            and max(p.stat().st_mtime for p in runs) <= features.stat().st_mtime
            and set(stored) == {p.stem for p in runs}
            and set(load_all()) <= names
        )
        if fresh:
            return pd.read_parquet(features)
    w = cfg.window
    extract_features(data, features, size=w.size, stride=w.stride, policy=w.policy, on_run=on_run)
    return pd.read_parquet(features)
