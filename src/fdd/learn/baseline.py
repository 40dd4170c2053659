"""MiniRocket on the raw window signals, under an experiment's own grouped protocol: the same
windows, the same held-out test runs and the same outer folds by run as ``fdd train`` drew, so
its row of Table IV compares with the hand-made features on equal terms.

Each window becomes C channels x T samples: the scan in SECTORS angular sectors (mean range,
no-returns counted as range_max) and its share of no-returns; the published TF and AMCL poses
relative to the window's first sample; TF - AMCL in the map frame; the commands, the IMU's
forward acceleration and yaw rate, and AMCL's particle spread, n_eff and covariance trace.
Each channel is standardised (mean and spread of the fitting windows) before the kernels, as
the channels' scales differ by three orders of magnitude. A ridge classifier (balanced class
weights) reads the standardised features; its alpha is chosen on a grouped inner split of
each training part, with the scaling and the transform fitted on the fitting runs only.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd

from fdd.dataset.store import read_metadata, read_run
from fdd.errors import DataContractError
from fdd.features.base import Batch
from fdd.features.extract import signals_of
from fdd.learn import split
from fdd.learn.artifacts import Experiment
from fdd.learn.evaluate import (
    classification_metrics,
    fault_episodes,
    held_out_metrics,
    stride_seconds,
)
from fdd.learn.minirocket import MiniRocket

SECTORS = 35  # of 10 logged beams each (about 10 degrees)
ALPHAS = np.logspace(0, 6, 13)  # ridge penalties tried on the inner split
SIGNALS = ("cmd_v", "cmd_w", "imu_acc_x", "imu_gyro_z", "particle_std_x", "particle_std_y",
           "particle_std_yaw", "n_eff", "amcl_cov_trace")  # fmt: skip


def window_signals(path: Path, starts: np.ndarray, size: int) -> np.ndarray:
    """(W, C, T) float32 channels of the windows of one run file starting at rows ``starts``."""
    table, meta = read_run(path), read_metadata(path)
    cols = signals_of(table)
    scans = table.column("ranges").combine_chunks().values.to_numpy().reshape(len(table), -1)
    rows = np.asarray(starts)[:, None] + np.arange(size)
    b = Batch(cols, scans, rows, meta.start_pose, meta.range_max)
    clipped = np.minimum(scans, meta.range_max)
    per = scans.shape[1] // SECTORS
    sectors = clipped[:, : per * SECTORS].reshape(len(scans), SECTORS, per).mean(axis=2)

    def rel(y: np.ndarray) -> np.ndarray:
        return y - y[:, :1]

    tf_x, tf_y, tf_yaw = b.tf_map
    channels = [
        *sectors[rows].transpose(2, 0, 1),
        (scans >= meta.range_max).mean(axis=1)[rows],
        rel(tf_x), rel(tf_y), rel(np.unwrap(tf_yaw, axis=1)),
        rel(b["amcl_x"]), rel(b["amcl_y"]), rel(np.unwrap(b["amcl_yaw"], axis=1)),
        b.dx, b.dy, b.dyaw,
        *(b[name] for name in SIGNALS),
    ]  # fmt: skip
    return np.stack(channels, axis=1).astype(np.float32)


def dataset_windows(frame: pd.DataFrame, data: Path, size: int) -> np.ndarray:
    """(n, C, T) channels of every window of ``frame`` (run_id, window_start), in its order."""
    files = {p.stem: p for p in Path(data).glob("scenario=*/*.parquet")}
    missing = sorted(set(frame["run_id"]) - set(files))
    if missing:
        raise DataContractError(f"{data}: no run files for {', '.join(missing[:3])}")
    out = None
    for run, idx in frame.groupby("run_id", sort=True).indices.items():
        x = window_signals(files[run], frame["window_start"].to_numpy()[idx], size)
        if out is None:
            out = np.empty((len(frame), *x.shape[1:]), dtype=np.float32)
        out[idx] = x
    return out


class ChannelScaler:
    """Each channel to zero mean and unit spread over the fitting windows: a kernel summing
    channels would otherwise be ruled by the largest (n_eff in the hundreds against commands
    of tenths)."""

    def fit(self, X: np.ndarray) -> ChannelScaler:
        self.mean = X.mean(axis=(0, 2), keepdims=True)
        self.std = np.maximum(X.std(axis=(0, 2), keepdims=True), 1e-9)
        return self

    def transform(self, X: np.ndarray) -> np.ndarray:
        return ((X - self.mean) / self.std).astype(np.float32)


class RocketRidge:
    """Channels standardised -> MiniRocket features -> standardised -> ridge classifier."""

    def __init__(self, seed: int):
        self.seed = seed

    def fit_features(self, X: np.ndarray) -> np.ndarray:
        """Fit the scalings and the transform on ``X``; its standardised features."""
        from sklearn.preprocessing import StandardScaler

        self.channels = ChannelScaler().fit(X)
        self.rocket = MiniRocket(seed=self.seed).fit(self.channels.transform(X))
        f = self.rocket.transform(self.channels.transform(X))
        self.scaler = StandardScaler().fit(f)
        return self.scaler.transform(f)

    def features(self, X: np.ndarray) -> np.ndarray:
        return self.scaler.transform(self.rocket.transform(self.channels.transform(X)))

    def fit_ridge(self, f: np.ndarray, y: np.ndarray, alpha: float) -> RocketRidge:
        from sklearn.linear_model import RidgeClassifier

        self.ridge = RidgeClassifier(alpha=alpha, class_weight="balanced").fit(f, y)
        return self

    def scores(self, X: np.ndarray, n_classes: int) -> np.ndarray:
        """(n, n_classes) softmax of the decision values (for AUC; argmax is the class)."""
        d = self.ridge.decision_function(self.features(X))
        d = d if d.ndim == 2 else np.stack([-d, d], axis=1)
        full = np.full((len(X), n_classes), -np.inf)
        full[:, self.ridge.classes_] = d
        e = np.exp(full - full.max(axis=1, keepdims=True))
        return e / e.sum(axis=1, keepdims=True)


def tuned(X, y, groups, *, fraction: float, seed: int, n_classes: int) -> tuple[RocketRidge, float]:
    """The ridge alpha best on a grouped inner split (macro-F1), refitted on all of X."""
    from sklearn.metrics import f1_score

    fit, val = split.holdout("grouped", y, groups, fraction, seed)
    probe = RocketRidge(seed)
    f_fit, f_val = probe.fit_features(X[fit]), probe.features(X[val])
    best = float(max(
        ALPHAS,
        key=lambda a: f1_score(
            y[val], probe.fit_ridge(f_fit, y[fit], a).ridge.predict(f_val), average="macro"
        ),
    ))  # fmt: skip
    model = RocketRidge(seed)
    return model.fit_ridge(model.fit_features(X), y, best), best


def run_baseline(
    exp: Experiment,
    frame: pd.DataFrame,
    data: Path,
    *,
    on_step: Callable[[str], None] | None = None,
) -> dict:
    """Table IV's MiniRocket row for ``exp``: CV per outer fold, the held-out test (with its
    run-bootstrap intervals, false alarms and delays), fit and inference times.

    ``frame`` is the experiment's features table's window columns (run_id, scenario, label,
    window_start, t_start, t_end); only the experiment's runs are used.
    """
    cfg = exp.config
    if cfg["protocol"] != "grouped":
        raise DataContractError(f"{exp.name}: the baseline follows the grouped protocol only")
    step = on_step or (lambda _: None)
    df = frame[frame["run_id"].isin(set(exp.runs))].reset_index(drop=True)
    classes = exp.metrics["classes"]
    y = np.array([classes.index(c) for c in df["label"]])
    groups = df["run_id"].to_numpy(dtype=object)
    seed = cfg["seed"]
    train_idx, test_idx = split.test_split(
        "grouped", y, groups, df["scenario"].to_numpy(dtype=object), cfg["test_fraction"], seed
    )
    expected = set(exp.test_predictions(exp.primary)["run_id"])
    if set(groups[test_idx]) != expected:
        raise DataContractError(
            f"{exp.name}: these windows do not give the experiment's test runs; use the "
            "features table it was trained on"
        )
    step("windows")
    X = dataset_windows(df, data, exp.window["size"])
    n_classes = len(classes)
    options = {"fraction": cfg["validation_fraction"], "seed": seed, "n_classes": n_classes}
    per_fold = []
    outer = split.folds("grouped", y[train_idx], groups[train_idx], cfg["folds"], seed)
    for k, (tr, va) in enumerate(outer):
        rows_tr, rows_va = train_idx[tr], train_idx[va]
        model, alpha = tuned(X[rows_tr], y[rows_tr], groups[rows_tr], **options)
        s = model.scores(X[rows_va], n_classes)
        truth = [classes[i] for i in y[rows_va]]
        m = classification_metrics(truth, [classes[i] for i in s.argmax(axis=1)], s, classes)
        per_fold.append(m | {"alpha": alpha, "runs": sorted(set(groups[rows_va]))})
        step(f"fold {k} done")
    start = time.perf_counter()
    model, alpha = tuned(X[train_idx], y[train_idx], groups[train_idx], **options)
    fit_s = time.perf_counter() - start
    start = time.perf_counter()
    s = model.scores(X[test_idx], n_classes)
    predict_s = time.perf_counter() - start
    predicted = np.array([classes[i] for i in s.argmax(axis=1)], dtype=object)
    t_start, t_end = df["t_start"].to_numpy(), df["t_end"].to_numpy()
    test = held_out_metrics(
        [classes[i] for i in y[test_idx]], predicted, s, classes, run_id=groups[test_idx],
        t_start=t_start[test_idx], t_end=t_end[test_idx],
        scenario=df["scenario"].to_numpy(dtype=object)[test_idx],
        episodes=fault_episodes(exp.runs, groups[test_idx], t_end[test_idx]),
        stride_s=stride_seconds(t_start, t_end, exp.window["size"], exp.window["stride"]),
        seed=seed,
    )  # fmt: skip
    step("final done")
    return {
        "model": "minirocket",
        "experiment_commit": exp.versions.get("git_commit"),  # the experiment it stands beside
        "test_runs": sorted(expected),
        "channels": int(X.shape[1]),
        "n_features": model.rocket.n_features_out_,
        "folds": {
            "per_fold": per_fold,
            "macro_f1_mean": float(np.mean([m["macro_f1"] for m in per_fold])),
            "macro_f1_std": float(np.std([m["macro_f1"] for m in per_fold])),
        },
        "test": test | {"alpha": alpha},
        "fit_s": fit_s,
        "predict_ms_per_window": 1000.0 * predict_s / max(len(test_idx), 1),
    }
