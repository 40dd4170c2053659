"""The fault's size beside its class: one gradient-boosted regressor per fault class, trained on
that class's windows of the training runs, target the run's magnitude (offset m, noise sigma m,
dropout probability, beam-loss percent, drift m/s^2; the fault type's own unit).

A class gets a regressor only when its training runs hold at least MIN_LEVELS distinct
magnitudes: with one value (the paper's 20 cm offset) there is nothing to learn, and a
regressor would only repeat it. The regressor reads every candidate feature (the pool's,
of the families the train config allows: a size is not what the classifier's selection
looked for) with fixed parameters (``configs/train.yaml``,
``magnitude``), and is scored on the held-out runs' windows of its class: the error given the
true class, so it measures the size estimate and not the classifier again.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from fdd.faults.catalog import fault_type

MIN_LEVELS = 3  # distinct training magnitudes a class needs for a regressor


def window_magnitudes(df: pd.DataFrame, runs: dict[str, dict]) -> tuple[np.ndarray, dict]:
    """Per window, its run's first fault's magnitude where the window carries that fault's
    class (NaN elsewhere), and each class's unit."""
    mag = np.full(len(df), np.nan)
    units: dict[str, str] = {}
    for run, idx in df.groupby("run_id", sort=False).indices.items():
        faults = runs[run]["faults"]
        if not faults:
            continue
        first = faults[0]
        units[first["class"]] = fault_type(first["type"]).unit
        own = idx[df["label"].to_numpy()[idx] == first["class"]]
        mag[own] = first["magnitude"]
    return mag, units


def fit_regressors(
    X: np.ndarray, labels: np.ndarray, mags: np.ndarray, params: dict, seed: int
) -> dict[str, object]:
    """Per fault class with MIN_LEVELS distinct magnitudes among ``X``'s windows: its fitted
    XGBoost regressor."""
    import xgboost as xgb

    out = {}
    for cls in sorted(set(labels[np.isfinite(mags)])):
        rows = (labels == cls) & np.isfinite(mags)
        if len(np.unique(np.round(mags[rows], 12))) < MIN_LEVELS:
            continue
        model = xgb.XGBRegressor(**params, random_state=seed, n_jobs=1)
        out[cls] = model.fit(X[rows], mags[rows])
    return out


def magnitude_metrics(
    regressors: dict, X: np.ndarray, labels: np.ndarray, mags: np.ndarray, groups: np.ndarray,
    *, units: dict[str, str], trained_on: dict[str, list[float]],
) -> dict[str, dict]:  # fmt: skip
    """Per class with a regressor: errors on ``X``'s windows of that class (given the true
    class): mean and median absolute error, the mean absolute error relative to the true size,
    and the sizes trained on and scored."""
    out = {}
    for cls, model in regressors.items():
        rows = (labels == cls) & np.isfinite(mags)
        entry = {"unit": units.get(cls, ""), "trained_on": trained_on[cls]}
        if rows.any():
            est, true = model.predict(X[rows]), mags[rows]
            err = np.abs(est - true)
            entry |= {
                "mae": float(err.mean()),
                "median_abs_error": float(np.median(err)),
                "relative_mae": float((err / np.maximum(np.abs(true), 1e-12)).mean()),
                "windows": int(rows.sum()),
                "runs": int(pd.unique(groups[rows]).size),
                "scored_on": span(true),
            }
        out[cls] = entry
    return out


def span(values: np.ndarray) -> list[float]:
    """[min, max] of the sizes a regressor saw or was scored on."""
    return [float(np.min(values)), float(np.max(values))]
